//! The spatial model as a tree of 6 × 6 blocks, when it is one (see [`Model::tree_blocks`]).
//!
//! [`Model::tree_blocks`]: crate::constraints::Model::tree_blocks

use super::SpatialModel;
use crate::constraints::tree::{tree_blocks, JointPlace};
use crate::constraints::TreeBlock;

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
