//! Constraint models: the joint equations φ(q, t) = 0 in absolute coordinates (paper eqs. 1–4).
//!
//! A model supplies, at a configuration, the constraint residual, its Jacobian φ_q, the
//! acceleration right-hand side γ, the mass matrix and generalized forces, and for every joint the
//! linear maps from the multipliers λ to the joint's reaction and friction loads. The friction
//! solvers in [`crate::solve`] see only those matrices, never the coordinates.

pub mod planar;

/// Which rows of λ belong to a joint, and what they mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowRange {
    pub start: usize,
    pub len: usize,
}

impl RowRange {
    pub fn end(&self) -> usize {
        self.start + self.len
    }
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.end()
    }
}
