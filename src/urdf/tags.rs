//! The tribo extension tags (contract §1): where they may stand, `<tribo:friction>`, and the
//! raw parts of a `<tribo:loop_joint>`.

use super::build::JointParts;
use super::check::{child_count, joint_kind};
use super::source::{Src, TRIBO_NS};
use crate::error::Result;
use crate::model::{FrictionLaw, FrictionSpec, JointKind, Sourced, ValueSource};
use roxmltree::Node;

/// Checks that every element and attribute in the tribo namespace is one we know, in its place,
/// and that the `tribo` prefix is not bound to another namespace (its tags would then be
/// silently ignored).
pub(super) fn check_placement(src: &Src, robot: Node) -> Result<()> {
    for node in robot.descendants().filter(Node::is_element) {
        for attr in node.attributes() {
            if attr.namespace() == Some(TRIBO_NS) {
                let msg = format!(
                    "unknown attribute '{}': tribo defines no attributes on other elements",
                    attr.name()
                );
                return Err(src.err_attr_node(attr, msg));
            }
        }
        let qname = src.qname(node);
        let ns = node.tag_name().namespace();
        if ns != Some(TRIBO_NS) {
            let prefixed = qname.starts_with("tribo:");
            if let Some(ns) = ns.filter(|ns| prefixed || ns.starts_with("urn:tribo:")) {
                let msg = format!(
                    "<{qname}> is in namespace '{ns}'; tribo tags need \
                     xmlns:tribo=\"{TRIBO_NS}\""
                );
                return Err(src.err(node, msg));
            }
            continue;
        }
        let parent = node.parent_element();
        let in_loop = parent.is_some_and(|p| is_loop(p) && p.parent_element() == Some(robot));
        let (placed, rule) = match node.tag_name().name() {
            "loop_joint" => (parent == Some(robot), "must be a direct child of <robot>"),
            "friction" => (
                in_loop || parent.is_some_and(|p| is_tree_joint(src, robot, p)),
                "belongs inside a <joint> or a <tribo:loop_joint>",
            ),
            "child_origin" => (in_loop, "belongs inside a <tribo:loop_joint>"),
            other => {
                let msg = format!(
                    "unknown tribo element '{other}': expected friction, loop_joint or \
                     child_origin"
                );
                return Err(src.err(node, msg));
            }
        };
        if !placed {
            return Err(src.err(node, format!("<{qname}> {rule}")));
        }
        if node.tag_name().name() != "loop_joint" {
            if let Some(inner) = node.children().find(Node::is_element) {
                return Err(src.err(
                    inner,
                    format!("<{qname}> takes attributes only, no elements"),
                ));
            }
        }
    }
    Ok(())
}

/// A standard `<joint>` directly under `<robot>`.
fn is_tree_joint(src: &Src, robot: Node, node: Node) -> bool {
    src.is_std(node) && node.tag_name().name() == "joint" && node.parent_element() == Some(robot)
}

fn is_loop(node: Node) -> bool {
    Src::is_tribo(node) && node.tag_name().name() == "loop_joint"
}

/// The tribo children of `node` called `name`.
fn tribo_children<'a, 'i>(node: Node<'a, 'i>, name: &'a str) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children()
        .filter(move |c| Src::is_tribo(*c) && c.tag_name().name() == name)
}

/// At most one tribo child called `name`.
fn single_tribo_child<'a, 'i>(
    src: &Src,
    node: Node<'a, 'i>,
    name: &'a str,
) -> Result<Option<Node<'a, 'i>>> {
    let mut found = tribo_children(node, name);
    let first = found.next();
    match found.next() {
        Some(second) => Err(src.err(
            second,
            format!("<{}> appears twice in one joint", src.qname(second)),
        )),
        None => Ok(first),
    }
}

/// Which joint kinds a `<tribo:friction>` attribute applies to.
#[derive(Clone, Copy)]
enum Applies {
    All,
    Rotational,
    Prismatic,
    Spherical,
}

/// The attributes of `<tribo:friction>` and the joint kinds they apply to.
const FRICTION_ATTRS: &[(&str, Applies)] = &[
    ("mu", Applies::All),
    ("pin_radius", Applies::Rotational),
    ("model", Applies::Rotational),
    ("thrust_radius", Applies::Rotational),
    ("bending_arm", Applies::Rotational),
    ("reaction_arm", Applies::Prismatic),
    ("preload", Applies::All),
    ("stiction_velocity", Applies::All),
    ("ball_radius", Applies::Spherical),
];

impl Applies {
    fn to(self, kind: JointKind) -> bool {
        match self {
            Applies::All => true,
            Applies::Rotational => kind.is_rotational(),
            Applies::Prismatic => kind == JointKind::Prismatic,
            Applies::Spherical => kind == JointKind::Spherical,
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Applies::All => "all joints",
            Applies::Rotational => "revolute and continuous joints",
            Applies::Prismatic => "prismatic joints",
            Applies::Spherical => "spherical joints",
        }
    }
}

/// The `<tribo:friction>` of a joint, as written; a pin radius or reaction arm left out is
/// resolved from geometry later (`geometry::resolve_friction`).
pub(super) fn friction(
    src: &Src,
    joint: Node,
    kind: JointKind,
    name: &str,
) -> Result<Option<FrictionSpec>> {
    let Some(node) = single_tribo_child(src, joint, "friction")? else {
        return Ok(None);
    };
    let qname = src.qname(node);
    if kind == JointKind::Fixed {
        let msg = format!("<{qname}> on fixed joint '{name}': a fixed joint does not move");
        return Err(src.err(node, msg));
    }
    for attr in node.attributes() {
        let known = FRICTION_ATTRS
            .iter()
            .find(|(a, _)| *a == attr.name() && attr.namespace().is_none());
        let Some(&(_, applies)) = known else {
            let names: Vec<&str> = FRICTION_ATTRS.iter().map(|(a, _)| *a).collect();
            let msg = format!(
                "unknown attribute '{}' of <{qname}>: expected {}",
                attr.name(),
                names.join(", ")
            );
            return Err(src.err_attr_node(attr, msg));
        };
        if !applies.to(kind) {
            let msg = format!(
                "{} applies to {} only, not to {} joint '{name}'",
                attr.name(),
                applies.describe(),
                kind.name()
            );
            return Err(src.err_attr_node(attr, msg));
        }
    }
    // A number with its lower bound: (attribute, strictly positive?).
    let value = |attr: &str, positive: bool| -> Result<Option<f64>> {
        let v = src.number(node, attr)?;
        match v {
            Some(x) if positive && x <= 0.0 => {
                Err(src.err_attr(node, attr, format!("{attr} must be positive, got {x}")))
            }
            Some(x) if x < 0.0 => {
                Err(src.err_attr(node, attr, format!("{attr} must not be negative, got {x}")))
            }
            _ => Ok(v),
        }
    };
    let tagged = |v: Option<f64>| {
        v.map(|value| Sourced {
            value,
            source: ValueSource::Tag,
        })
    };
    let Some(mu) = value("mu", false)? else {
        return Err(src.err(
            node,
            format!("<{qname}> needs mu=\"...\" (the Coulomb coefficient)"),
        ));
    };
    let law = match node.attribute("model") {
        None | Some("friction_circle") => FrictionLaw::FrictionCircle,
        Some("linear") => FrictionLaw::Linear,
        Some(other) => {
            return Err(src.err_attr(
                node,
                "model",
                format!("unknown friction model '{other}': expected friction_circle or linear"),
            ))
        }
    };
    Ok(Some(FrictionSpec {
        mu,
        pin_radius: tagged(value("pin_radius", true)?),
        law,
        law_tagged: node.attribute("model").is_some(),
        thrust_radius: value("thrust_radius", false)?.unwrap_or(0.0),
        bending_arm: value("bending_arm", true)?,
        reaction_arm: tagged(value("reaction_arm", true)?),
        preload: value("preload", false)?.unwrap_or(0.0),
        stiction_velocity: value("stiction_velocity", false)?.unwrap_or(0.0),
        ball_radius: value("ball_radius", true)?,
        pos: Some(src.pos(node.range().start)),
    }))
}

/// Standard children a loop joint may hold, at most once, with how many it needs; `<mimic>` is
/// refused (a loop joint has no coordinate of its own to constrain).
const LOOP_CHILDREN: &[(&str, usize)] = &[
    ("parent", 1),
    ("child", 1),
    ("origin", 0),
    ("axis", 0),
    ("dynamics", 0),
    ("limit", 0),
];

/// The `<tribo:loop_joint>` elements of `<robot>`, in file order, with their parts.
pub(super) fn loop_joints<'a, 'i>(
    src: &Src,
    robot: Node<'a, 'i>,
) -> Result<Vec<(Node<'a, 'i>, JointParts)>> {
    let mut out = Vec::new();
    for node in tribo_children(robot, "loop_joint") {
        let qname = src.qname(node);
        for attr in node.attributes() {
            if attr.namespace().is_some() || !matches!(attr.name(), "name" | "type") {
                let msg = format!(
                    "unknown attribute '{}' of <{qname}>: expected name and type",
                    attr.name()
                );
                return Err(src.err_attr_node(attr, msg));
            }
        }
        let name = src.required(node, "name")?;
        if name.trim().is_empty() {
            return Err(src.err_attr(node, "name", format!("<{qname}> has an empty name")));
        }
        let kind = joint_kind(src, node)?;
        for child in node.children().filter(|c| src.is_std(*c)) {
            let child_name = child.tag_name().name();
            if child_name == "mimic" {
                return Err(src.err(
                    child,
                    "<mimic> is not supported in a loop joint: put it on a tree joint",
                ));
            }
            if !LOOP_CHILDREN.iter().any(|(c, _)| *c == child_name) {
                return Err(src.err(child, format!("unexpected <{child_name}> in <{qname}>")));
            }
        }
        for &(child, min) in LOOP_CHILDREN {
            child_count(src, node, child, min, 1)?;
        }
        let link_of = |which: &str| -> Result<String> {
            let end = src.std_child(node, which).unwrap_or(node);
            Ok(src.required(end, "link")?.to_string())
        };
        let dynamics = |attr| -> Result<f64> {
            Ok(src
                .child_numbers(node, "dynamics", attr)?
                .map_or(0.0, |[x]| x))
        };
        let parts = JointParts {
            name: name.to_string(),
            kind,
            parent: link_of("parent")?,
            child: link_of("child")?,
            origin: src.pose(src.std_child(node, "origin"))?,
            child_origin: src.pose(single_tribo_child(src, node, "child_origin")?)?,
            axis: src
                .child_numbers(node, "axis", "xyz")?
                .unwrap_or([1.0, 0.0, 0.0]),
            coulomb: dynamics("friction")?,
            damping: dynamics("damping")?,
            mimic: None,
            limits: None,
        };
        out.push((node, parts));
    }
    Ok(out)
}
