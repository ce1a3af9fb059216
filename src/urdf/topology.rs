//! Names and the shape of the joint graph: unique names, a tree of tree joints rooted at one
//! link (fixed to the world) that reaches every link, and mimic leaders that exist.

use super::source::{error_at, Src};
use crate::error::Result;
use crate::model::{Joint, Link, LinkId};
use roxmltree::Node;
use std::collections::HashMap;

/// Names must be unique; the error points at the second use and says where the first is.
pub(super) fn unique_names<'a, 'i: 'a>(
    src: &Src,
    what: &str,
    items: impl Iterator<Item = (&'a str, Node<'a, 'i>)>,
) -> Result<HashMap<String, usize>> {
    let mut seen: HashMap<String, (usize, Node)> = HashMap::new();
    for (index, (name, node)) in items.enumerate() {
        if let Some((_, first)) = seen.get(name) {
            let line = src.pos(first.range().start).line;
            return Err(src.err_attr(
                node,
                "name",
                format!("duplicate {what} name '{name}' (first defined at line {line})"),
            ));
        }
        seen.insert(name.to_string(), (index, node));
    }
    Ok(seen.into_iter().map(|(k, (i, _))| (k, i)).collect())
}

/// The root link: the one link that is no tree joint's child. Checks that each link has at most
/// one parent, that tree joints form no cycle, and that every link hangs from the root.
/// `nodes[j]` is the element of `joints[j]`.
pub(super) fn root(
    src: &Src,
    robot: Node,
    links: &[Link],
    joints: &[Joint],
    nodes: &[Node],
) -> Result<LinkId> {
    if links.is_empty() {
        return Err(src.err(
            robot,
            "the robot has no <link>: a mechanism needs at least one link",
        ));
    }
    let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
    for (j, joint) in joints.iter().enumerate().filter(|(_, j)| !j.is_loop) {
        if let Some(first) = parent_joint[joint.child] {
            let at = src.std_child(nodes[j], "child").unwrap_or(nodes[j]);
            let line = src.pos(nodes[first].range().start).line;
            return Err(src.err(
                at,
                format!(
                    "link '{}' has two parents: joint '{}' here and joint '{}' (line {line}); a \
                     link is the child of one tree joint only: close the loop with a \
                     <tribo:loop_joint>",
                    links[joint.child].name, joint.name, joints[first].name
                ),
            ));
        }
        parent_joint[joint.child] = Some(j);
    }
    let parent_of = |l: LinkId| parent_joint[l].map(|j| joints[j].parent);
    // top[l]: the parentless link that l hangs from; walking up a cycle never ends at one.
    let mut top: Vec<Option<LinkId>> = vec![None; links.len()];
    let mut on_chain = vec![false; links.len()];
    for start in 0..links.len() {
        let mut chain = Vec::new();
        let mut at = start;
        let found = loop {
            if let Some(t) = top[at] {
                break t;
            }
            if on_chain[at] {
                return Err(cycle(links, joints, &parent_joint, at));
            }
            on_chain[at] = true;
            chain.push(at);
            match parent_of(at) {
                None => break at,
                Some(p) => at = p,
            }
        };
        for l in chain {
            top[l] = Some(found);
            on_chain[l] = false;
        }
    }
    let mut size = vec![0usize; links.len()];
    for t in top.iter().flatten() {
        size[*t] += 1;
    }
    // Several parentless links: the biggest tree is taken for the mechanism (the first on a tie),
    // and the first other one is reported.
    let tops = || (0..links.len()).filter(|&l| top[l] == Some(l));
    let root = tops()
        .max_by_key(|&l| (size[l], std::cmp::Reverse(l)))
        .expect("no cycle, so a top exists");
    if let Some(stray) = tops().find(|&l| l != root) {
        let with = match size[stray] - 1 {
            0 => String::new(),
            n => format!(" (nor are the {n} link(s) hanging from it)"),
        };
        return Err(error_at(
            &links[stray].pos,
            format!(
                "link '{}' is not connected to the root link '{}'{with}: it is no tree joint's \
                 child, so it would be a second root; connect it with a <joint>, or remove it",
                links[stray].name, links[root].name
            ),
        ));
    }
    Ok(root)
}

/// The error for a cycle of tree joints through link `start`, at the cycle's last joint in file
/// order (the one that closes it).
fn cycle(
    links: &[Link],
    joints: &[Joint],
    parent_joint: &[Option<usize>],
    start: LinkId,
) -> crate::Error {
    // Walk up from `start` until a link repeats: that link is on the cycle.
    let mut seen = vec![false; links.len()];
    let mut at = start;
    while !seen[at] {
        seen[at] = true;
        at = joints[parent_joint[at].expect("every link on a cycle has a parent")].parent;
    }
    let mut members = vec![at];
    let mut cycle_joints = Vec::new();
    loop {
        let j = parent_joint[*members.last().expect("non-empty")].expect("on the cycle");
        cycle_joints.push(j);
        let p = joints[j].parent;
        if p == at {
            break;
        }
        members.push(p);
    }
    // Parent to child, from the cycle's first link in file order.
    members.reverse();
    let first = members
        .iter()
        .enumerate()
        .min_by_key(|(_, l)| **l)
        .map_or(0, |(i, _)| i);
    members.rotate_left(first);
    let names: Vec<&str> = members
        .iter()
        .chain([&members[0]])
        .map(|&l| links[l].name.as_str())
        .collect();
    let last = *cycle_joints.iter().max().expect("a cycle has joints");
    error_at(
        &joints[last].pos,
        format!(
            "tree joints form a cycle {} (joint '{}' closes it); URDF joints must form a tree: \
             make the closing joint a <tribo:loop_joint>",
            names.join(" -> "),
            joints[last].name
        ),
    )
}

/// Every `<mimic joint>` names another existing joint, and mimic joints have one coordinate.
pub(super) fn check_mimics(src: &Src, joints: &[Joint], nodes: &[Node]) -> Result<()> {
    for (j, joint) in joints.iter().enumerate() {
        let Some(mimic) = &joint.mimic else { continue };
        let at = src.std_child(nodes[j], "mimic").unwrap_or(nodes[j]);
        let fail = |msg: String| Err(src.err_attr(at, "joint", msg));
        match joints.iter().position(|l| l.name == mimic.leader) {
            None => {
                return fail(format!(
                    "joint '{}' mimics unknown joint '{}'",
                    joint.name, mimic.leader
                ))
            }
            Some(l) if l == j => return fail(format!("joint '{}' mimics itself", joint.name)),
            Some(l) if joints[l].kind.freedoms() != 1 || joint.kind.freedoms() != 1 => {
                return fail(format!(
                    "mimic needs joints with one coordinate: '{}' is {} and '{}' is {}",
                    joint.name,
                    joint.kind.name(),
                    joints[l].name,
                    joints[l].kind.name()
                ))
            }
            Some(_) => {}
        }
    }
    Ok(())
}
