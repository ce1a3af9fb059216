//! A joint between two links, from a URDF `<joint>` or a `<tribo:loop_joint>`.

use super::{FrictionSpec, LinkId, Pos};
use nalgebra::{Isometry3, Unit, Vector3};

/// The joint types of URDF, plus `spherical` (contract §1.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// One rotation about the axis (URDF `<limit>` is accepted but not enforced).
    Revolute,
    /// One unbounded rotation about the axis.
    Continuous,
    /// One translation along the axis.
    Prismatic,
    /// No relative motion: the two links move as one body.
    Fixed,
    /// A ball joint: three rotations about the joint origin (a tribo extension to URDF).
    Spherical,
}

impl JointKind {
    /// The URDF spelling of the type (`"revolute"`, …), for messages and `tribo check`.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
            JointKind::Spherical => "spherical",
        }
    }

    /// Revolute or continuous: one rotation about the axis.
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }

    /// Degrees of freedom the joint leaves free.
    pub fn freedoms(self) -> usize {
        match self {
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => 1,
            JointKind::Fixed => 0,
            JointKind::Spherical => 3,
        }
    }
}

/// A joint between a parent and a child link: a URDF `<joint>` (tree) or a `<tribo:loop_joint>`.
/// In the report (contract §4) its reaction is exerted by the parent on the child, its friction
/// acts on the child, and its relative velocity is the child's relative to the parent's.
#[derive(Debug, Clone)]
pub struct Joint {
    /// The URDF name, as the report's `joints` keys it.
    pub name: String,
    /// The joint type.
    pub kind: JointKind,
    /// The parent link (the side that exerts the reported reaction).
    pub parent: LinkId,
    /// The child link (the side the reported reaction, friction and drive effort act on).
    pub child: LinkId,
    /// Joint frame in the parent link's frame (`<origin>`).
    pub origin: Isometry3<f64>,
    /// Joint frame in the child link's frame: identity for tree joints (URDF puts the child frame at
    /// the joint), `<tribo:child_origin>` for loop joints.
    pub child_origin: Isometry3<f64>,
    /// Unit axis in the joint frame (meaningless for fixed and spherical joints).
    pub axis: Unit<Vector3<f64>>,
    /// A `<tribo:loop_joint>` rather than a tree joint.
    pub is_loop: bool,
    /// `<tribo:friction>`, if any: the load-dependent Coulomb friction.
    pub friction: Option<FrictionSpec>,
    /// `<dynamics friction>`: constant Coulomb friction, N·m or N.
    pub coulomb: f64,
    /// `<dynamics damping>`: viscous damping, N·m·s/rad or N·s/m.
    pub damping: f64,
    /// `<mimic>`, if any: a constraint tying this joint's position to a leader's.
    pub mimic: Option<Mimic>,
    /// `<limit lower upper>` (rad or m) of a tree joint that has one, with lower < upper.
    pub limits: Option<(f64, f64)>,
    /// Position of the `<joint>` or `<tribo:loop_joint>` element.
    pub pos: Pos,
}

/// URDF `<mimic>`: q = multiplier·q_leader + offset.
#[derive(Debug, Clone)]
pub struct Mimic {
    /// The name of the leader joint, as written (checked by the importer).
    pub leader: String,
    /// The factor on the leader's position (dimensionless for joints of the same kind).
    pub multiplier: f64,
    /// Added to the position, rad or m.
    pub offset: f64,
    /// Position of the `<mimic>` element.
    pub pos: Pos,
}
