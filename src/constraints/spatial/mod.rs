//! The spatial model: absolute coordinates of each moving body in space (paper eqs. 7–9).
//!
//! Each moving body (a link other than the root) has the position r of its centre of mass and
//! the orientation of its link frame as a unit quaternion: 7 numbers of q. Its velocity is
//! (ṙ, ω′), ω′ the angular velocity in the body frame: 6 numbers of v, and the Jacobian columns
//! are taken with respect to (δr, δπ′), δπ′ a virtual rotation in the body frame, so that the mass
//! matrix is diag(m, J′) and the gyroscopic term is ω̃′J′ω′ (eq. 8). Quaternions need no
//! normalisation equation: [`Model::integrate`](crate::constraints::Model::integrate) moves them
//! on the sphere.
//!
//! After the 7·nb body coordinates, q holds one *branch hint* per revolute or continuous joint:
//! the joint's last angle, so that its angle is continuous over any number of turns
//! (θ = h + wrap(atan2(s, c) − h), see [`SpatialJoint::hint`]). The hints follow the motion in
//! `integrate`; they carry no velocity and no equation.
//!
//! Joints, in the tree or as loop joints: spherical (3 equations), revolute and continuous (3 + 2),
//! prismatic (2 + 3), fixed (3 + 3); `<mimic>` adds one equation and each driven joint a driver.
//! Position equations are the components of the child's joint point relative to the parent's,
//! along axes fixed in the parent's joint frame; orientation equations are components of the
//! vector part of the relative quaternion of the two joint frames ([`Equation`]). Unlike dot
//! products of axes, these have no spurious roots: a revolute joint's axes cannot assemble
//! flipped, a fixed joint's frames cannot assemble turned by π. A planar mechanism built from these joints is
//! over-constrained (design notes, fact 6): the model produces every row and
//! [`redundancy`] finds the dependent ones.

mod body;
mod build;
mod eval;
mod redundancy;
mod rows;
mod tree;

pub use body::{quat_from_slice, BodyFrame};
pub use build::build;
pub use redundancy::{dimensionless_jacobian, redundancy, Redundancy};
pub use rows::{Equation, Row};

use super::{DriverRow, RowRange};
use crate::model::{JointId, JointKind, LinkId};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// A moving body: a link other than the root.
#[derive(Debug, Clone)]
pub struct SpatialBody {
    /// The link it is.
    pub link: LinkId,
    /// Mass, kg (0 for a massless frame).
    pub mass: f64,
    /// Inertia tensor J′ about the centre of mass, in the link frame's axes (the body frame).
    pub inertia: Matrix3<f64>,
    /// Centre of mass in the link frame (the body frame's origin).
    pub com_link: Vector3<f64>,
    /// Coordinates at the URDF configuration: r, then the quaternion (w, x, y, z).
    pub q0: [f64; 7],
}

/// A joint's place in the spatial model. Vectors "on the parent" are body-fixed in the parent's
/// body frame (relative to its centre of mass), or world vectors when the parent is the ground;
/// likewise on the child.
#[derive(Debug, Clone)]
pub struct SpatialJoint {
    /// The mechanism joint it is.
    pub joint: JointId,
    /// Its kind, which decides its rows.
    pub kind: JointKind,
    /// Rows of the joint's own equations in λ (its mimic row and driver are separate).
    pub rows: RowRange,
    /// Moving body of the parent link (`None` for the ground).
    pub parent: Option<usize>,
    /// Moving body of the child link (`None` for the ground: a loop joint closing on the root).
    pub child: Option<usize>,
    /// Joint origin on the parent.
    pub sp: Vector3<f64>,
    /// Joint origin on the child.
    pub sc: Vector3<f64>,
    /// Axes of the parent's joint frame (columns), on the parent.
    pub rp: Matrix3<f64>,
    /// Axes of the child's joint frame (columns), on the child.
    pub rc: Matrix3<f64>,
    /// `rp` as a quaternion.
    pub qp: UnitQuaternion<f64>,
    /// `rc` as a quaternion.
    pub qc: UnitQuaternion<f64>,
    /// Unit joint axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Two unit vectors ⊥ the axis in the joint frame, with u2 = axis × u1: the basis of the
    /// radial loads, the bending moment and the revolute angle (θ is the angle of the child's u1
    /// from the parent's u1 about the axis).
    pub u1: Vector3<f64>,
    /// axis × u1.
    pub u2: Vector3<f64>,
    /// For revolute and continuous joints: the index in q of the branch hint of the angle.
    pub hint: Option<usize>,
}

impl SpatialJoint {
    /// The joint axis on the parent (body-fixed).
    pub fn axis_on_parent(&self) -> Vector3<f64> {
        self.rp * self.axis
    }
}

/// The spatial constraint model of a mechanism with its drivers.
#[derive(Debug, Clone)]
pub struct SpatialModel {
    /// The moving bodies, in the order of the coordinates.
    pub bodies: Vec<SpatialBody>,
    /// Body of each link (`None` for the root).
    pub body_of_link: Vec<Option<usize>>,
    /// One entry per mechanism joint, same index.
    pub joints: Vec<SpatialJoint>,
    /// All rows: joints' rows, then mimic rows, then driver rows.
    pub rows: Vec<Row>,
    /// Rows of `<mimic>` constraints: (follower joint, row).
    pub mimic_rows: Vec<(JointId, usize)>,
    /// Driver rows, in the order of the drive targets.
    pub drivers: Vec<DriverRow>,
    /// Number of branch hints after the 7·nb body coordinates.
    pub hints: usize,
    /// Initial hints (the joints' angles at the URDF configuration).
    pub hints0: Vec<f64>,
    /// Characteristic length: the largest distance of a centre of mass from the origin or of a
    /// joint point from its body's centre of mass.
    pub length_scale: f64,
}
