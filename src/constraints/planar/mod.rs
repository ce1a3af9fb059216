//! The planar model: absolute coordinates (x, y, φ) of each moving body's centre of mass in the
//! mechanism's plane (paper eqs. 1–9), chosen when every revolute axis is parallel to one normal n
//! and every prismatic axis lies in the plane.
//!
//! Bodies may sit in parallel planes: only their in-plane motion is modelled. Reactions out of the
//! plane (forces along n, moments about in-plane axes) are not computed; loads with components out
//! of the plane are reported by the scene as a warning.

mod body;
mod build;
mod equations;
mod eval;

pub use body::{perp, rot, BodyRef, BodyState};
pub use build::{build, detect_plane, NotPlanar};
pub use equations::{Coordinate, Row, RowBlock};

use super::{DriverRow, RowRange};
use crate::model::{JointId, JointKind, LinkId};
use nalgebra::{Matrix3, Vector2, Vector3};

/// An orthonormal basis (e1, e2, n) of the mechanism's plane, in world coordinates.
#[derive(Debug, Clone, Copy)]
pub struct PlaneFrame {
    /// First in-plane axis.
    pub e1: Vector3<f64>,
    /// Second in-plane axis, n × e1.
    pub e2: Vector3<f64>,
    /// The plane normal: the common direction of the revolute axes.
    pub n: Vector3<f64>,
}

impl PlaneFrame {
    /// In-plane components (e1·v, e2·v) of a world vector; the part along n is dropped.
    pub fn to_plane(&self, v: &Vector3<f64>) -> Vector2<f64> {
        Vector2::new(self.e1.dot(v), self.e2.dot(v))
    }
    /// The world vector of in-plane components.
    pub fn to_world(&self, v: &Vector2<f64>) -> Vector3<f64> {
        self.e1 * v.x + self.e2 * v.y
    }
}

/// A moving body: a link other than the root.
#[derive(Debug, Clone)]
pub struct PlanarBody {
    /// The link it models.
    pub link: LinkId,
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia about the axis n through the centre of mass.
    pub inertia: f64,
    /// The full inertia tensor about the centre of mass in world axes at the reference pose.
    pub inertia_world: Matrix3<f64>,
    /// Centre of mass in the link frame.
    pub com_link: Vector3<f64>,
    /// World rotation of the link frame at the URDF configuration (φ = 0).
    pub rot0: Matrix3<f64>,
    /// Offset of the centre of mass along n (constant).
    pub z: f64,
    /// Coordinates at the URDF configuration.
    pub q0: [f64; 3],
}

impl PlanarBody {
    /// The body-fixed planar vector (from the centre of mass) of a point given in the link frame.
    pub fn local(&self, frame: &PlaneFrame, p_link: &Vector3<f64>) -> Vector2<f64> {
        frame.to_plane(&(self.rot0 * (p_link - self.com_link)))
    }
}

/// A joint's place in the planar model.
#[derive(Debug, Clone)]
pub struct PlanarJoint {
    /// The mechanism joint.
    pub joint: JointId,
    /// Its type.
    pub kind: JointKind,
    /// Rows of the joint's own equations in λ (drivers and mimic rows are separate).
    pub rows: RowRange,
    /// The parent link's body (`None`: the ground).
    pub parent: BodyRef,
    /// The child link's body.
    pub child: BodyRef,
    /// Joint origin on the parent, body-fixed (relative to the parent's centre of mass; for the
    /// ground, in plane coordinates).
    pub sp: Vector2<f64>,
    /// Joint origin on the child, body-fixed.
    pub sc: Vector2<f64>,
    /// For rotational joints: axis·n (±1).
    pub sigma: f64,
    /// For prismatic joints: the unit axis, body-fixed in the parent.
    pub u: Vector2<f64>,
    /// The joint's position as a function of q (revolute, continuous, prismatic).
    pub coordinate: Option<Coordinate>,
}

/// The planar constraint model of a mechanism with its drivers.
#[derive(Debug, Clone)]
pub struct PlanarModel {
    /// The plane of motion.
    pub frame: PlaneFrame,
    /// The moving bodies, in coordinate order: body b owns `q[3b..3b+3]` = (x, y, φ).
    pub bodies: Vec<PlanarBody>,
    /// Body of each link (`None` for the root).
    pub body_of_link: Vec<BodyRef>,
    /// One entry per mechanism joint, same index.
    pub joints: Vec<PlanarJoint>,
    /// All rows: joints' rows, then mimic rows, then driver rows.
    pub rows: Vec<Row>,
    /// How the evaluation walks `rows` ([`RowBlock::plan`] of them, made with the model; an
    /// evaluation whose plan does not cover the rows walks them one at a time).
    pub plan: Vec<RowBlock>,
    /// Rows of `<mimic>` constraints: (follower joint, row).
    pub mimic_rows: Vec<(JointId, usize)>,
    /// The driver rows, one per driven joint.
    pub drivers: Vec<DriverRow>,
    /// Characteristic length: the largest distance of a centre of mass or joint point from its
    /// reference.
    pub length_scale: f64,
}
