//! The spatial model as a tree of 6 × 6 blocks, when it is one (see [`Model::tree_blocks`]).
//!
//! [`Model::tree_blocks`]: crate::constraints::Model::tree_blocks

use super::body::BodyFrame;
use super::SpatialModel;
use crate::constraints::tree::{tree_blocks, JointPlace};
use crate::constraints::TreeBlock;
use crate::model::JointKind;
use nalgebra::{Unit, UnitQuaternion};

impl SpatialModel {
    /// The joints as 6 × 6 blocks, parents before children, when the model is a fully driven tree
    /// ([`tree_blocks`]).
    pub fn tree(&self) -> Option<Vec<TreeBlock>> {
        let places: Vec<JointPlace> = self
            .joints
            .iter()
            .map(|j| JointPlace {
                parent: j.parent,
                child: j.child,
                rows: j.rows,
            })
            .collect();
        tree_blocks(
            &places,
            &self.drivers,
            !self.mimic_rows.is_empty(),
            self.bodies.len(),
            6,
        )
    }
}

impl SpatialModel {
    /// Forward kinematics of a fully driven tree, parents before children (`blocks`): each
    /// child's joint frame is its parent's turned about the axis by the joint's angle (revolute)
    /// or moved along it by its displacement (prismatic), or the same (fixed), which satisfies
    /// every joint equation exactly, and the child's centre of mass and orientation follow. Each
    /// quaternion keeps the sign of the one in `q` (the orientation rows' multipliers keep theirs),
    /// and each angle's branch hint becomes the angle. False for a joint without a value (a
    /// spherical joint), which a fully driven tree does not have.
    pub fn forward_positions(&self, blocks: &[TreeBlock], q: &mut [f64], drives: &[f64]) -> bool {
        let mut value = vec![None; self.joints.len()];
        for (d, &x) in self.drivers.iter().zip(drives) {
            value[d.joint] = Some(x);
        }
        for block in blocks {
            let j = &self.joints[block.joint];
            let Some(c) = j.child else { return false };
            let fp = BodyFrame::of(j.parent, q, &[]);
            let qa = fp.quat * j.qp;
            let p = fp.point(&j.sp);
            let (qb, pc) = match (j.kind, value[block.joint]) {
                (JointKind::Revolute | JointKind::Continuous, Some(theta)) => (
                    qa * UnitQuaternion::from_axis_angle(&Unit::new_normalize(j.axis), theta),
                    p,
                ),
                (JointKind::Prismatic, Some(d)) => (qa, p + qa * (j.axis * d)),
                (JointKind::Fixed, _) => (qa, p),
                _ => return false,
            };
            let quat = qb * j.qc.inverse();
            let r = pc - quat * j.sc;
            let mut w = quat.quaternion().coords; // (x, y, z, w)
            let o = 7 * c;
            let old = w[3] * q[o + 3] + w[0] * q[o + 4] + w[1] * q[o + 5] + w[2] * q[o + 6];
            if old < 0.0 {
                w = -w;
            }
            q[o..o + 3].copy_from_slice(r.as_slice());
            q[o + 3] = w[3];
            q[o + 4] = w[0];
            q[o + 5] = w[1];
            q[o + 6] = w[2];
            if let (Some(h), Some(theta)) = (j.hint, value[block.joint]) {
                q[h] = theta;
            }
        }
        true
    }
}
