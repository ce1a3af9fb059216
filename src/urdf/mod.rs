//! Reading a mechanism from URDF with the tribo extension tags (contract §1).
//!
//! urdf-rs reads the standard model; roxmltree reads the same text for the extension tags and for
//! the position of every element, so that each message reads `file:line:col: what is wrong`.
//! The XML tree is checked first (`check.rs`, `tags.rs`), because urdf-rs reports its errors
//! without positions and silently drops tokens that are not numbers. Then links and joints are
//! built (`build.rs`), the joint graph is checked (`topology.rs`) and the friction parameters a tag
//! leaves out are derived from collision geometry (`geometry.rs`).

mod build;
mod check;
mod geometry;
mod source;
mod tags;
mod topology;

use crate::error::{Error, Result, SourcePos};
use crate::model::Mechanism;
use roxmltree::Node;
use source::{Src, TRIBO_NS};
use std::path::Path;

/// Reads and validates the URDF file at `path`. Every failure is an [`Error::Input`] (exit code 2)
/// naming the file, and where it can, the line and column.
pub fn read_urdf(path: &Path) -> Result<Mechanism> {
    let bytes = std::fs::read(path).map_err(|e| {
        Error::input(format!(
            "{}: cannot read the URDF file: {e}",
            path.display()
        ))
    })?;
    match std::str::from_utf8(&bytes) {
        Ok(text) => parse_urdf(text, path),
        Err(e) => {
            let valid = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or_default();
            let pos = SourcePos::from_offset(path, valid, valid.len());
            Err(Error::input_at(
                pos,
                "the file is not UTF-8 text, as URDF must be",
            ))
        }
    }
}

/// Parses and validates URDF `text`; `path` is only used in messages and recorded as the
/// mechanism's source.
pub fn parse_urdf(text: &str, path: &Path) -> Result<Mechanism> {
    // A byte-order mark is not part of the text an editor shows, so positions are counted after it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(Error::input_at(
            SourcePos::new(path, 1, 1),
            "the file is empty: expected a URDF <robot> element",
        ));
    }
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc =
        roxmltree::Document::parse_with_options(text, options).map_err(|e| xml_error(path, &e))?;
    let robot = doc.root_element();
    let src = Src::new(path, text, robot);
    if robot.tag_name().name() != "robot" {
        return Err(src.err(
            robot,
            format!(
                "expected a URDF <robot> element, found <{}>",
                src.qname(robot)
            ),
        ));
    }
    check::xml_guards(&src, robot)?;
    check::standard(&src, robot)?;
    tags::check_placement(&src, robot)?;
    let urdf = urdf_rs::read_from_string(text)
        .map_err(|e| src.err(robot, format!("urdf-rs cannot read this URDF: {e}")))?;

    let link_nodes: Vec<Node> = src.std_children(robot, "link").collect();
    let tree_nodes: Vec<Node> = src.std_children(robot, "joint").collect();
    if link_nodes.len() != urdf.links.len() || tree_nodes.len() != urdf.joints.len() {
        return Err(src.err(
            robot,
            format!(
                "urdf-rs read {} links and {} joints where the file has {} <link> and {} \
                 <joint> elements",
                urdf.links.len(),
                urdf.joints.len(),
                link_nodes.len(),
                tree_nodes.len()
            ),
        ));
    }
    let links = link_nodes
        .iter()
        .zip(&urdf.links)
        .map(|(node, link)| build::link(&src, *node, link))
        .collect::<Result<Vec<_>>>()?;
    let link_ids = topology::unique_names(
        &src,
        "link",
        links
            .iter()
            .map(|l| l.name.as_str())
            .zip(link_nodes.iter().copied()),
    )?;

    let mut parts = Vec::new();
    for (node, joint) in tree_nodes.iter().zip(&urdf.joints) {
        parts.push((*node, build::tree_joint_parts(&src, *node, joint)?, false));
    }
    parts.extend(
        tags::loop_joints(&src, robot)?
            .into_iter()
            .map(|(node, p)| (node, p, true)),
    );
    topology::unique_names(
        &src,
        "joint",
        parts.iter().map(|(node, p, _)| (p.name.as_str(), *node)),
    )?;
    let nodes: Vec<Node> = parts.iter().map(|(node, ..)| *node).collect();
    let mut joints = parts
        .into_iter()
        .map(|(node, p, is_loop)| build::joint(&src, node, p, is_loop, &link_ids))
        .collect::<Result<Vec<_>>>()?;

    let root = topology::root(&src, robot, &links, &joints, &nodes)?;
    topology::check_mimics(&src, &joints, &nodes)?;
    geometry::resolve_friction(&links, &mut joints)?;
    Ok(Mechanism {
        name: urdf.name,
        source: path.to_path_buf(),
        links,
        joints,
        root,
    })
}

/// A roxmltree error as an input error at its position, without roxmltree's own " at r:c".
fn xml_error(path: &Path, e: &roxmltree::Error) -> Error {
    let p = e.pos();
    let text = e.to_string();
    let what = text.strip_suffix(&format!(" at {p}")).unwrap_or(&text);
    let hint = match e {
        roxmltree::Error::UnknownNamespace(prefix, _) if prefix == "tribo" => {
            format!(" (declare xmlns:tribo=\"{TRIBO_NS}\" on <robot>)")
        }
        _ => String::new(),
    };
    Error::input_at(
        SourcePos::new(path, p.row, p.col),
        format!("not well-formed XML: {what}{hint}"),
    )
}
