//! The XML text as roxmltree sees it: positions for messages, and numbers read straight from
//! attribute values (urdf-rs silently drops tokens that are not numbers, so every number is
//! checked here first, where its position is known).

use crate::error::{Error, Result, SourcePos};
use crate::model::Pos;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use roxmltree::{Attribute, Node};
use std::path::Path;

/// The namespace of the tribo extension tags (contract §1).
pub(crate) const TRIBO_NS: &str = "urn:tribo:urdf:1";

/// The file being read, and the namespace its standard URDF elements are in (that of `<robot>`,
/// normally none).
pub(crate) struct Src<'t> {
    pub path: &'t Path,
    pub text: &'t str,
    pub urdf_ns: Option<String>,
    /// `<robot version>` as (major, minor); 1.0 when absent or malformed, as urdf-rs does.
    pub version: (u32, u32),
    /// Byte offset of the start of every line, so that a position costs a binary search.
    line_starts: Vec<usize>,
}

impl<'t> Src<'t> {
    pub fn new(path: &'t Path, text: &'t str, robot: Node) -> Self {
        let breaks = text.match_indices('\n').map(|(i, _)| i + 1);
        Src {
            path,
            text,
            urdf_ns: robot.tag_name().namespace().map(str::to_string),
            version: urdf_version(robot),
            line_starts: std::iter::once(0).chain(breaks).collect(),
        }
    }

    /// The position of a byte offset, as [`SourcePos::from_offset`] counts it.
    pub fn pos(&self, offset: usize) -> SourcePos {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&start| start <= offset);
        let start = self.line_starts[line - 1];
        let col = self
            .text
            .get(start..offset)
            .map_or(0, |s| s.chars().count());
        SourcePos::new(self.path, line as u32, col as u32 + 1)
    }

    /// Error at the start tag of `node`.
    pub fn err(&self, node: Node, message: impl Into<String>) -> Error {
        Error::input_at(self.pos(node.range().start), message)
    }

    /// Error at attribute `attr` of `node` (at the node when the attribute is absent).
    pub fn err_attr(&self, node: Node, attr: &str, message: impl Into<String>) -> Error {
        match node.attribute_node(attr) {
            Some(a) => self.err_attr_node(a, message),
            None => self.err(node, message),
        }
    }

    /// Error at an attribute.
    pub fn err_attr_node(&self, attr: Attribute, message: impl Into<String>) -> Error {
        Error::input_at(self.pos(attr.range().start), message)
    }

    /// A standard URDF element (in the namespace of `<robot>`).
    pub fn is_std(&self, node: Node) -> bool {
        node.is_element() && node.tag_name().namespace() == self.urdf_ns.as_deref()
    }

    pub fn is_tribo(node: Node) -> bool {
        node.is_element() && node.tag_name().namespace() == Some(TRIBO_NS)
    }

    /// Standard child elements of `node` called `name`, in file order.
    pub fn std_children<'a, 'i: 'a>(
        &'a self,
        node: Node<'a, 'i>,
        name: &'a str,
    ) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
        node.children()
            .filter(move |c| self.is_std(*c) && c.tag_name().name() == name)
    }

    /// The first standard child element called `name`.
    pub fn std_child<'a, 'i: 'a>(
        &'a self,
        node: Node<'a, 'i>,
        name: &'a str,
    ) -> Option<Node<'a, 'i>> {
        self.std_children(node, name).next()
    }

    /// The element's name as written (`tribo:friction`, `link`), for messages.
    pub fn qname(&self, node: Node) -> &'t str {
        let rest = self.text.get(node.range().start + 1..).unwrap_or_default();
        let end = rest
            .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
            .unwrap_or(rest.len());
        &rest[..end]
    }

    /// A required attribute, else an error at the element.
    pub fn required<'a>(&self, node: Node<'a, '_>, attr: &str) -> Result<&'a str> {
        node.attribute(attr).ok_or_else(|| {
            self.err(
                node,
                format!("<{}> needs a {attr}=\"...\" attribute", self.qname(node)),
            )
        })
    }

    /// `N` finite numbers in attribute `attr`, or `None` when it is absent.
    pub fn numbers<const N: usize>(&self, node: Node, attr: &str) -> Result<Option<[f64; N]>> {
        let Some(value) = node.attribute(attr) else {
            return Ok(None);
        };
        parse_numbers::<N>(value)
            .map(Some)
            .map_err(|why| self.err_attr(node, attr, format!("{attr}=\"{value}\": {why}")))
    }

    /// One finite number in attribute `attr`, or `None` when it is absent.
    pub fn number(&self, node: Node, attr: &str) -> Result<Option<f64>> {
        Ok(self.numbers::<1>(node, attr)?.map(|[x]| x))
    }

    /// `N` numbers in attribute `attr` of the first standard child `child` of `node`, or `None`
    /// when either is absent.
    pub fn child_numbers<const N: usize>(
        &self,
        node: Node,
        child: &str,
        attr: &str,
    ) -> Result<Option<[f64; N]>> {
        match self.std_child(node, child) {
            Some(c) => self.numbers::<N>(c, attr),
            None => Ok(None),
        }
    }

    /// The pose an `<origin>`-like element gives (`xyz`, and `rpy` or, from URDF 1.1, `quat_xyzw`);
    /// identity when the element is absent. The attributes were validated by the standard check.
    pub fn pose(&self, node: Option<Node>) -> Result<Isometry3<f64>> {
        let Some(node) = node else {
            return Ok(Isometry3::identity());
        };
        let xyz = self.numbers::<3>(node, "xyz")?.unwrap_or_default();
        let rotation = match self.numbers::<4>(node, "quat_xyzw")? {
            Some([x, y, z, w]) if self.version >= (1, 1) => {
                UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
            }
            _ => rpy_rotation(self.numbers::<3>(node, "rpy")?.unwrap_or_default()),
        };
        Ok(isometry(xyz, rotation))
    }
}

/// An input error at a position recorded in the model (a link's, a joint's, a friction tag's).
pub(crate) fn error_at(pos: &Pos, message: impl Into<String>) -> Error {
    Error::Input {
        pos: pos.clone(),
        message: message.into(),
    }
}

/// Parses exactly `N` whitespace-separated finite numbers; the error says what is wrong.
pub(crate) fn parse_numbers<const N: usize>(value: &str) -> Result<[f64; N], String> {
    let list = parse_list(value, N)?;
    Ok(<[f64; N]>::try_from(list).expect("parse_list gives exactly N numbers"))
}

/// Parses exactly `n` whitespace-separated finite numbers.
pub(crate) fn parse_list(value: &str, n: usize) -> Result<Vec<f64>, String> {
    let tokens: Vec<&str> = value.split_whitespace().collect();
    if tokens.len() != n {
        let what = if n == 1 {
            "one number".to_string()
        } else {
            format!("{n} numbers")
        };
        return Err(format!("expected {what}, found {} value(s)", tokens.len()));
    }
    tokens
        .iter()
        .map(|token| match token.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(format!("'{token}' is not a finite number")),
            Err(_) => Err(format!("'{token}' is not a number")),
        })
        .collect()
}

/// URDF's roll-pitch-yaw: R = Rz(yaw)·Ry(pitch)·Rx(roll), which is nalgebra's
/// `from_euler_angles(roll, pitch, yaw)`.
pub(crate) fn rpy_rotation([roll, pitch, yaw]: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

pub(crate) fn isometry(xyz: [f64; 3], rotation: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(Vector3::from(xyz)), rotation)
}

/// `<robot version="M.m">`, read as urdf-rs reads it (absent or malformed: 1.0).
fn urdf_version(robot: Node) -> (u32, u32) {
    robot
        .attribute("version")
        .and_then(|v| {
            let (major, minor) = v.trim().split_once('.')?;
            Some((major.parse().ok()?, minor.parse().ok()?))
        })
        .unwrap_or((1, 0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3};

    #[test]
    fn positions_match_source_pos() {
        let text = "<robot>\n  <link name='ä'/>\r\n\n <x/></robot>";
        let doc = roxmltree::Document::parse(text).unwrap();
        let src = Src::new(Path::new("f"), text, doc.root_element());
        for offset in 0..=text.len() + 3 {
            if text.is_char_boundary(offset.min(text.len())) {
                assert_eq!(
                    src.pos(offset),
                    SourcePos::from_offset("f", text, offset),
                    "{offset}"
                );
            }
        }
    }

    #[test]
    fn numbers_are_checked() {
        assert_eq!(parse_numbers::<3>("1 2.5e1 -3"), Ok([1.0, 25.0, -3.0]));
        assert!(parse_numbers::<3>("1 2")
            .unwrap_err()
            .contains("expected 3 numbers"));
        assert!(parse_numbers::<3>("1 x 3")
            .unwrap_err()
            .contains("'x' is not a number"));
        assert!(parse_numbers::<1>("inf")
            .unwrap_err()
            .contains("not a finite number"));
        assert!(parse_numbers::<1>("NaN")
            .unwrap_err()
            .contains("not a finite number"));
        assert!(parse_numbers::<1>("")
            .unwrap_err()
            .contains("expected one number"));
    }

    #[test]
    fn rpy_is_z_then_y_then_x() {
        let (r, p, y) = (0.3, -0.7, 1.9);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), y)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), p)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), r);
        let got: Matrix3<f64> = rpy_rotation([r, p, y]).to_rotation_matrix().into_inner();
        assert!((got - expected.into_inner()).norm() < 1e-14);
    }
}
