//! The mechanism as read from URDF: links, joints (tree and loop), friction parameters.
//!
//! This is the immutable description. It knows nothing about planar or spatial coordinates; the
//! constraint models in [`crate::constraints`] are built from it.

mod friction;
mod joint;
mod link;

pub use friction::{FrictionLaw, FrictionSpec, Sourced, ValueSource};
pub use joint::{Joint, JointKind, Mimic};
pub use link::{Collision, CollisionShape, Link};

use crate::error::SourcePos;
use nalgebra::{Isometry3, Vector3};
use std::path::PathBuf;

/// Index of a link in [`Mechanism::links`].
pub type LinkId = usize;
/// Index of a joint in [`Mechanism::joints`].
pub type JointId = usize;

/// A mechanism: a tree of links rooted at a link fixed to the world, plus loop-closing joints.
#[derive(Debug, Clone)]
pub struct Mechanism {
    /// `<robot name>`.
    pub name: String,
    /// The URDF file it came from (for messages).
    pub source: PathBuf,
    /// All links; `links[root]` is fixed to the world.
    pub links: Vec<Link>,
    /// Tree joints first (in URDF order), then loop joints (in file order).
    pub joints: Vec<Joint>,
    /// The root link, fixed to the world.
    pub root: LinkId,
}

impl Mechanism {
    /// The index of the link named `name`.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The index of the joint (tree or loop) named `name`.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Tree joints (those that are not loop joints).
    pub fn tree_joints(&self) -> impl Iterator<Item = (JointId, &Joint)> {
        self.joints.iter().enumerate().filter(|(_, j)| !j.is_loop)
    }

    /// World pose of every link's frame at the URDF configuration (all tree joints at 0).
    pub fn reference_poses(&self) -> Vec<Isometry3<f64>> {
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        let mut done = vec![false; self.links.len()];
        done[self.root] = true;
        // The tree is validated (no cycles, one parent each), so repeated passes terminate.
        let mut progress = true;
        while progress {
            progress = false;
            for (_, j) in self.tree_joints() {
                if done[j.parent] && !done[j.child] {
                    poses[j.child] = poses[j.parent] * j.origin;
                    done[j.child] = true;
                    progress = true;
                }
            }
        }
        poses
    }
}

/// A point on a link, given in the link's frame; `link` may be `None` for the world.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkPoint {
    /// The link, or `None` for the world frame.
    pub link: Option<LinkId>,
    /// The point, m, in the link's frame (in the world frame for `link = None`).
    pub point: Vector3<f64>,
}

/// Where in the URDF a thing was written (for messages that point at it).
pub type Pos = Option<SourcePos>;
