//! Block elimination over a tree: φ_q of a fully driven tree in O(n).
//!
//! Ordered parents before children ([`TreeBlock`]), the rows of a joint touch only its child's
//! coordinates (a square block Aⱼ, regular wherever the joint's frames are defined) and its
//! parent's (Bⱼ): φ_q is block lower triangular with no fill-in. So φ_q x = y is a forward pass
//! from the root, xⱼ = Aⱼ⁻¹(yⱼ − Bⱼ x_parent), and φ_qᵀλ = b a backward pass from the leaves,
//! λⱼ = Aⱼ⁻ᵀ(b_child − Σ_children Bₖᵀλₖ): the recursive Newton–Euler scheme written in the
//! absolute coordinates, each joint's multipliers from its child body's equations once its
//! children's are known. Both cost one small LU per joint per factorisation.

use super::Lu;
use crate::constraints::{Jacobian, TreeBlock};
use nalgebra::{DMatrix, DVector};

/// The block factorisation of a tree's φ_q.
#[derive(Debug, Clone)]
pub struct TreeLu {
    blocks: Vec<TreeBlock>,
    /// LU of each joint's child block Aⱼ (its rows × the child's coordinates).
    child: Vec<Lu>,
    /// Each joint's parent block Bⱼ (its rows × the parent's coordinates; empty on the ground).
    parent: Vec<DMatrix<f64>>,
    /// The block of each row and the row's place in it.
    place: Vec<(usize, usize)>,
    /// Smallest pivot ratio over the blocks' factorisations.
    pub pivot_ratio: f64,
    /// Samples whose dynamics took the fast path ([`crate::solve::tree`]) with this
    /// factorisation: the report's `summary.dynamics`.
    pub fast_samples: usize,
    /// Column-indexed and row-indexed scratch of length n.
    cols: Vec<f64>,
    rows: Vec<f64>,
    /// Block-sized scratch.
    tmp: DVector<f64>,
}

impl TreeLu {
    /// The factorisation's structure for the blocks of an n × n φ_q.
    pub fn new(blocks: Vec<TreeBlock>, n: usize) -> Self {
        let mut place = vec![(0, 0); n];
        for (b, block) in blocks.iter().enumerate() {
            for (i, &r) in block.rows.iter().enumerate() {
                place[r] = (b, i);
            }
        }
        let k = blocks.iter().map(|b| b.rows.len()).max().unwrap_or(0);
        Self {
            child: blocks.iter().map(|b| Lu::new(b.rows.len())).collect(),
            parent: blocks
                .iter()
                .map(|b| {
                    let p = b.parent.as_ref().map_or(0, |p| p.len());
                    DMatrix::zeros(b.rows.len(), p)
                })
                .collect(),
            blocks,
            place,
            pivot_ratio: 0.0,
            fast_samples: 0,
            cols: vec![0.0; n],
            rows: vec![0.0; n],
            tmp: DVector::zeros(k),
        }
    }

    /// The blocks, parents before children.
    pub fn blocks(&self) -> &[TreeBlock] {
        &self.blocks
    }

    /// The block of constraint row `r`, and the row's place in it.
    pub fn place(&self, r: usize) -> (usize, usize) {
        self.place[r]
    }

    /// Factorises φ_q; false if an entry lies outside its joint's two blocks or a block is
    /// exactly singular.
    pub fn factor(&mut self, jac: &Jacobian) -> bool {
        let mut ratio = 1.0f64;
        for (b, block) in self.blocks.iter().enumerate() {
            let a = self.child[b].matrix_mut();
            a.fill(0.0);
            let p = &mut self.parent[b];
            p.fill(0.0);
            for (i, &r) in block.rows.iter().enumerate() {
                let (cs, vs) = jac.row(r);
                for (&c, &v) in cs.iter().zip(vs) {
                    if block.child.contains(&c) {
                        a[(i, c - block.child.start)] = v;
                    } else if let Some(pc) = block.parent.as_ref().filter(|pc| pc.contains(&c)) {
                        p[(i, c - pc.start)] = v;
                    } else if v != 0.0 {
                        return false;
                    }
                }
            }
            if !self.child[b].factor_in_place() {
                self.pivot_ratio = 0.0;
                return false;
            }
            ratio = ratio.min(self.child[b].pivot_ratio);
        }
        self.pivot_ratio = ratio;
        true
    }

    /// A block-sized scratch vector (the blocks of a model all have one size, so this reuses one).
    fn scratch(&mut self, k: usize) -> DVector<f64> {
        let t = std::mem::take(&mut self.tmp);
        if t.len() == k {
            t
        } else {
            DVector::zeros(k)
        }
    }

    /// x ← φ_q⁻¹x: the forward pass from the root.
    pub fn solve(&mut self, x: &mut DVector<f64>) {
        for b in 0..self.blocks.len() {
            let k = self.blocks[b].rows.len();
            let mut t = self.scratch(k);
            let block = &self.blocks[b];
            for (i, &r) in block.rows.iter().enumerate() {
                t[i] = x[r];
            }
            if let Some(pc) = &block.parent {
                let p = &self.parent[b];
                for i in 0..k {
                    t[i] -= (0..pc.len())
                        .map(|c| p[(i, c)] * self.cols[pc.start + c])
                        .sum::<f64>();
                }
            }
            self.child[b].solve(&mut t);
            self.cols[block.child.clone()].copy_from_slice(t.as_slice());
            self.tmp = t;
        }
        x.as_mut_slice().copy_from_slice(&self.cols);
    }

    /// λ ← φ_q⁻ᵀλ: the backward pass from the leaves.
    pub fn solve_transpose(&mut self, x: &mut DVector<f64>) {
        self.cols.copy_from_slice(x.as_slice());
        for b in (0..self.blocks.len()).rev() {
            let mut t = self.scratch(self.blocks[b].rows.len());
            self.child_multipliers(b, &mut t);
            self.subtract_from_parent(b, t.as_slice());
            for (i, &r) in self.blocks[b].rows.iter().enumerate() {
                self.rows[r] = t[i];
            }
            self.tmp = t;
        }
        x.as_mut_slice().copy_from_slice(&self.rows);
    }

    /// One step of the backward pass: the multipliers of block `b`'s rows from its child's
    /// equations, Aⱼ⁻ᵀ c_child, into `out` (as long as the block), with c the column-indexed
    /// right-hand side left by the blocks after it (see [`Self::begin_backward`]).
    pub fn child_multipliers(&mut self, b: usize, out: &mut DVector<f64>) {
        let block = &self.blocks[b];
        out.as_mut_slice()
            .copy_from_slice(&self.cols[block.child.clone()]);
        self.child[b].solve_transpose(out);
    }

    /// Aⱼ⁻ᵀ d for a vector d over block `b`'s child coordinates.
    pub fn child_solve_transpose(&mut self, b: usize, d: &mut DVector<f64>) {
        self.child[b].solve_transpose(d);
    }

    /// Ends the step of block `b` in the backward pass: its parent's right-hand side loses Bⱼᵀλⱼ.
    pub fn subtract_from_parent(&mut self, b: usize, lambda: &[f64]) {
        let block = &self.blocks[b];
        if let Some(pc) = &block.parent {
            let p = &self.parent[b];
            for c in 0..pc.len() {
                let s: f64 = (0..lambda.len()).map(|i| p[(i, c)] * lambda[i]).sum();
                self.cols[pc.start + c] -= s;
            }
        }
    }

    /// Starts a backward pass by hand with the column-indexed right-hand side `b`.
    pub fn begin_backward(&mut self, b: &[f64]) {
        self.cols.copy_from_slice(b);
    }

    /// Adds `v` to entry `c` of the backward pass's right-hand side (a load found on the way).
    pub fn add_to_rhs(&mut self, c: usize, v: f64) {
        self.cols[c] += v;
    }
}
