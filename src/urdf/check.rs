//! Checks of the standard URDF elements, made on the XML tree before urdf-rs reads it, so that a
//! mistake is reported at its `file:line:col` rather than as a bare deserializer message (or, for
//! a number urdf-rs would silently drop, not at all).

use super::source::{parse_list, Src};
use crate::error::{Error, Result};
use crate::model::JointKind;
use roxmltree::Node;

/// Numeric attributes of standard elements: (element, attribute, how many numbers).
const NUMERIC: &[(&str, &str, usize)] = &[
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("origin", "quat_xyzw", 4),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("axis", "xyz", 3),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("limit", "acceleration", 1),
    ("limit", "deceleration", 1),
    ("limit", "jerk", 1),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("mimic", "multiplier", 1),
    ("mimic", "offset", 1),
    ("calibration", "rising", 1),
    ("calibration", "falling", 1),
    ("safety_controller", "soft_lower_limit", 1),
    ("safety_controller", "soft_upper_limit", 1),
    ("safety_controller", "k_position", 1),
    ("safety_controller", "k_velocity", 1),
    ("box", "size", 3),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("capsule", "radius", 1),
    ("capsule", "length", 1),
    ("sphere", "radius", 1),
    ("mesh", "scale", 3),
    ("color", "rgba", 4),
];

/// Attributes urdf-rs cannot do without: (element, attribute).
const REQUIRED: &[(&str, &str)] = &[
    ("link", "name"),
    ("joint", "name"),
    ("joint", "type"),
    ("parent", "link"),
    ("child", "link"),
    ("mass", "value"),
    ("inertia", "ixx"),
    ("inertia", "ixy"),
    ("inertia", "ixz"),
    ("inertia", "iyy"),
    ("inertia", "iyz"),
    ("inertia", "izz"),
    ("axis", "xyz"),
    ("mimic", "joint"),
    ("box", "size"),
    ("cylinder", "radius"),
    ("cylinder", "length"),
    ("capsule", "radius"),
    ("capsule", "length"),
    ("sphere", "radius"),
    ("mesh", "filename"),
    ("material", "name"),
    ("color", "rgba"),
    ("texture", "filename"),
    ("safety_controller", "k_velocity"),
];

/// How often a standard child element may appear: (parent, child, min, max).
const CHILDREN: &[(&str, &str, usize, usize)] = &[
    ("link", "inertial", 0, 1),
    ("inertial", "origin", 0, 1),
    ("inertial", "mass", 1, 1),
    ("inertial", "inertia", 1, 1),
    ("visual", "origin", 0, 1),
    ("visual", "geometry", 1, 1),
    ("visual", "material", 0, 1),
    ("collision", "origin", 0, 1),
    ("collision", "geometry", 1, 1),
    ("material", "color", 0, 1),
    ("material", "texture", 0, 1),
    ("joint", "origin", 0, 1),
    ("joint", "parent", 1, 1),
    ("joint", "child", 1, 1),
    ("joint", "axis", 0, 1),
    ("joint", "limit", 0, 1),
    ("joint", "calibration", 0, 1),
    ("joint", "dynamics", 0, 1),
    ("joint", "mimic", 0, 1),
    ("joint", "safety_controller", 0, 1),
];

/// The shapes a `<geometry>` may hold.
const SHAPES: &[&str] = &["box", "cylinder", "capsule", "sphere", "mesh"];

/// Deeper nesting is refused before urdf-rs, whose XML readers recurse.
const MAX_DEPTH: usize = 200;

/// Checks every `<link>`, `<joint>`, `<material>` and `<tribo:loop_joint>` under `<robot>`
/// (other elements, such as `<transmission>` or `<gazebo>`, are not ours to judge).
pub(super) fn standard(src: &Src, robot: Node) -> Result<()> {
    for child in robot.children().filter(Node::is_element) {
        let name = child.tag_name().name();
        let ours = if src.is_std(child) {
            matches!(name, "link" | "joint" | "material")
        } else {
            Src::is_tribo(child) && name == "loop_joint"
        };
        if ours {
            subtree(src, child)?;
        }
    }
    Ok(())
}

/// What roxmltree accepts but urdf-rs's XML readers would refuse without a position, or could
/// not survive: nesting deeper than [`MAX_DEPTH`] (they recurse), names such as `<:axis>`, and a
/// closing tag that differs from its start tag only in such a prefix.
pub(super) fn xml_guards(src: &Src, robot: Node) -> Result<()> {
    check_depth(src, robot)?;
    for node in robot.descendants().filter(Node::is_element) {
        let qname = src.qname(node);
        if qname.starts_with(':') {
            return Err(src.err(node, format!("malformed element name '{qname}'")));
        }
        let whole = src.text.get(node.range()).unwrap_or_default();
        if !whole.ends_with("/>") {
            let at = whole.rfind("</");
            let closing = at.map_or(qname, |at| whole[at + 2..].trim_end_matches('>').trim_end());
            if closing != qname {
                // At the closing tag, where the mistake is (the start tag is named in the message).
                let start = src.pos(node.range().start);
                let msg = format!(
                    "<{qname}> (opened at line {}, column {}) is closed by a malformed tag '</{closing}>'",
                    start.line, start.col
                );
                let offset = node.range().start + at.unwrap_or(0);
                return Err(Error::input_at(src.pos(offset), msg));
            }
        }
        for attr in node.attributes() {
            // roxmltree caps the length it records for a qname, so the range may be off.
            let attr_qname = src.text.get(attr.range_qname()).unwrap_or_default();
            if attr_qname.starts_with(':') {
                let msg = format!("malformed attribute name '{attr_qname}'");
                return Err(src.err_attr_node(attr, msg));
            }
        }
    }
    Ok(())
}

fn check_depth(src: &Src, robot: Node) -> Result<()> {
    let mut stack = vec![(robot, 0)];
    while let Some((node, depth)) = stack.pop() {
        if depth > MAX_DEPTH {
            return Err(src.err(
                node,
                format!("elements nested more than {MAX_DEPTH} levels deep"),
            ));
        }
        stack.extend(
            node.children()
                .filter(Node::is_element)
                .map(|c| (c, depth + 1)),
        );
    }
    Ok(())
}

/// Walks the standard elements below `top` (without recursion: the input may be hostile);
/// elements of other namespaces and what they hold are skipped.
fn subtree(src: &Src, top: Node) -> Result<()> {
    let mut stack = vec![top];
    while let Some(node) = stack.pop() {
        if src.is_std(node) {
            element(src, node)?;
        }
        if src.is_std(node) || node == top {
            // No standard element of a link or a joint holds text; urdf-rs would choke on it.
            if let Some(text) = node
                .children()
                .find(|c| c.is_text() && !c.text().unwrap_or("").trim().is_empty())
            {
                let shown: String = text.text().unwrap_or("").trim().chars().take(20).collect();
                let raw = src.text.get(text.range()).unwrap_or_default();
                let at = text.range().start + raw.len() - raw.trim_start().len();
                let msg = format!("unexpected text '{shown}' in <{}>", src.qname(node));
                return Err(Error::input_at(src.pos(at), msg));
            }
            let children: Vec<Node> = node.children().filter(Node::is_element).collect();
            stack.extend(children.into_iter().rev());
        }
    }
    Ok(())
}

fn element(src: &Src, node: Node) -> Result<()> {
    let name = node.tag_name().name();
    for &(_, attr) in REQUIRED.iter().filter(|(e, _)| *e == name) {
        src.required(node, attr)?;
    }
    for &(_, attr, n) in NUMERIC.iter().filter(|(e, _, _)| *e == name) {
        if let Some(value) = node.attribute(attr) {
            let values = parse_list(value, n)
                .map_err(|why| src.err_attr(node, attr, format!("{attr}=\"{value}\": {why}")))?;
            if is_size(name, attr) && values.iter().any(|&x| x < 0.0) {
                return Err(src.err_attr(
                    node,
                    attr,
                    format!("<{name}> {attr} must not be negative"),
                ));
            }
        }
    }
    for &(_, child, min, max) in CHILDREN.iter().filter(|(p, ..)| *p == name) {
        child_count(src, node, child, min, max)?;
    }
    if matches!(name, "link" | "joint")
        && node.attribute("name").is_some_and(|n| n.trim().is_empty())
    {
        return Err(src.err_attr(node, "name", format!("<{name}> has an empty name")));
    }
    match name {
        "joint" => joint_kind(src, node).map(drop),
        "geometry" => geometry(src, node),
        "origin" => orientation(src, node),
        "limit" if src.version < (1, 2) && node.attribute("velocity").is_none() => Err(src.err(
            node,
            "<limit> needs a velocity=\"...\" attribute (before URDF 1.2 it is required)",
        )),
        _ => Ok(()),
    }
}

/// `node` holds from `min` to `max` (0 or 1) standard `<child>` elements.
pub(super) fn child_count(
    src: &Src,
    node: Node,
    child: &str,
    min: usize,
    max: usize,
) -> Result<()> {
    let found: Vec<Node> = src.std_children(node, child).collect();
    let name = src.qname(node);
    if found.len() > max {
        return Err(src.err(found[max], format!("<{name}> may hold only one <{child}>")));
    }
    if found.len() < min {
        return Err(src.err(node, format!("<{name}> needs a <{child}> element")));
    }
    Ok(())
}

/// Shape dimensions, which cannot be negative.
fn is_size(element: &str, attr: &str) -> bool {
    matches!(
        (element, attr),
        ("box", "size") | (_, "radius") | ("cylinder" | "capsule", "length")
    )
}

fn geometry(src: &Src, node: Node) -> Result<()> {
    let mut shapes = node.children().filter(|c| src.is_std(*c));
    let Some(shape) = shapes.next() else {
        return Err(src.err(
            node,
            "<geometry> holds no shape (box, cylinder, capsule, sphere or mesh)",
        ));
    };
    if !SHAPES.contains(&shape.tag_name().name()) {
        return Err(src.err(
            shape,
            format!(
                "unknown geometry <{}>: expected box, cylinder, capsule, sphere or mesh",
                shape.tag_name().name()
            ),
        ));
    }
    match shapes.next() {
        Some(extra) => Err(src.err(extra, "<geometry> may hold only one shape")),
        None => Ok(()),
    }
}

/// `quat_xyzw` is URDF 1.1; urdf-rs and ROS would ignore it in an older file, which would
/// silently lose the orientation, so it is refused there.
fn orientation(src: &Src, node: Node) -> Result<()> {
    let Some(quat) = src.numbers::<4>(node, "quat_xyzw")? else {
        return Ok(());
    };
    let fail = |msg: &str| Err(src.err_attr(node, "quat_xyzw", msg));
    if src.version < (1, 1) {
        return fail("quat_xyzw needs <robot version=\"1.1\"> or later (older URDF ignores it)");
    }
    if node.attribute("rpy").is_some() {
        return fail("give either rpy or quat_xyzw, not both");
    }
    if quat.iter().all(|&q| q == 0.0) {
        return fail("quat_xyzw=\"0 0 0 0\" is not a rotation");
    }
    Ok(())
}

/// The joint type of a `<joint>` or `<tribo:loop_joint>`, with URDF's `floating` and `planar`
/// refused: the root link is fixed to the world, and tribo analyses constrained mechanisms.
pub(super) fn joint_kind(src: &Src, node: Node) -> Result<JointKind> {
    let ty = src.required(node, "type")?;
    let fail = |msg: String| Err(src.err_attr(node, "type", msg));
    match ty {
        "revolute" => Ok(JointKind::Revolute),
        "continuous" => Ok(JointKind::Continuous),
        "prismatic" => Ok(JointKind::Prismatic),
        "fixed" => Ok(JointKind::Fixed),
        "spherical" => Ok(JointKind::Spherical),
        "floating" | "planar" => fail(format!(
            "joint type '{ty}' is not supported: the root link is fixed to the world and tribo \
             analyses constrained mechanisms (use revolute, continuous, prismatic, fixed or \
             spherical joints)"
        )),
        _ => fail(format!(
            "unknown joint type '{ty}': expected revolute, continuous, prismatic, fixed or \
             spherical"
        )),
    }
}
