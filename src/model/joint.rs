//! A joint between two links, from a URDF `<joint>` or a `<tribo:loop_joint>`.

use super::{FrictionSpec, LinkId, Pos};
use nalgebra::{Isometry3, Unit, Vector3};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Spherical,
}

impl JointKind {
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

#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent: LinkId,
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
    pub friction: Option<FrictionSpec>,
    /// `<dynamics friction>`: constant Coulomb friction, N·m or N.
    pub coulomb: f64,
    /// `<dynamics damping>`: viscous damping, N·m·s/rad or N·s/m.
    pub damping: f64,
    pub mimic: Option<Mimic>,
    /// `<limit lower upper>` (rad or m) of a tree joint that has one, with lower < upper.
    pub limits: Option<(f64, f64)>,
    pub pos: Pos,
}

/// URDF `<mimic>`: q = multiplier·q_leader + offset.
#[derive(Debug, Clone)]
pub struct Mimic {
    pub leader: String,
    pub multiplier: f64,
    pub offset: f64,
    pub pos: Pos,
}
