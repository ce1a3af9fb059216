//! Which models are trees of square blocks ([`Model::tree_blocks`]), shared by the planar and the
//! spatial model.
//!
//! [`Model::tree_blocks`]: super::Model::tree_blocks

use super::{DriverRow, RowRange, TreeBlock};

/// One joint as the tree test sees it: its parent and child bodies (`None` for the ground) and
/// its own rows.
#[derive(Debug, Clone, Copy)]
pub struct JointPlace {
    /// Moving body of the parent link.
    pub parent: Option<usize>,
    /// Moving body of the child link.
    pub child: Option<usize>,
    /// The joint's own rows.
    pub rows: RowRange,
}

/// The joints as square blocks of `k` rows over bodies of `k` velocity coordinates each (body b
/// has coordinates k·b .. k·b + k), parents before children. `None` when there are mimic rows, a
/// joint closes a loop (its child is the ground or already the child of another joint), a body is
/// not reached from the ground, or a joint's rows with its driver are not `k` (a freedom not
/// driven, or a spherical joint).
pub fn tree_blocks(
    joints: &[JointPlace],
    drivers: &[DriverRow],
    has_mimic: bool,
    bodies: usize,
    k: usize,
) -> Option<Vec<TreeBlock>> {
    if has_mimic || joints.len() != bodies {
        return None;
    }
    let mut rows: Vec<Vec<usize>> = joints.iter().map(|j| j.rows.range().collect()).collect();
    for d in drivers {
        rows[d.joint].push(d.row);
    }
    let mut joint_of_child = vec![None; bodies];
    // Joints by parent body (index `bodies` for the ground).
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); bodies + 1];
    for (id, j) in joints.iter().enumerate() {
        let c = j.child?;
        if joint_of_child[c].replace(id).is_some() || rows[id].len() != k {
            return None;
        }
        children[j.parent.unwrap_or(bodies)].push(id);
    }
    // Depth first from the ground: every body once, since each has one parent joint.
    let mut order = Vec::with_capacity(bodies);
    let mut stack: Vec<usize> = children[bodies].iter().rev().copied().collect();
    while let Some(id) = stack.pop() {
        order.push(id);
        let c = joints[id].child.expect("checked above");
        stack.extend(children[c].iter().rev());
    }
    if order.len() != bodies {
        return None;
    }
    let cols = |b: usize| k * b..k * b + k;
    Some(
        order
            .into_iter()
            .map(|id| TreeBlock {
                joint: id,
                rows: std::mem::take(&mut rows[id]),
                child: cols(joints[id].child.expect("checked above")),
                parent: joints[id].parent.map(cols),
            })
            .collect(),
    )
}
