//! Linear solvers for the per-sample systems: a small dense LU for small mechanisms, faer's sparse
//! LU (its symbolic analysis reused while the pattern stays the same, its numeric factorisation
//! redone over the kept pivot sequence while that stays acceptable) for large ones, chosen by
//! size ([`Factorization::for_size`]), and a block elimination over the tree for a fully driven
//! tree ([`TreeLu`]).

mod dense;
mod small;
mod sparse;
mod tree;

pub use dense::Lu;
pub use small::{solve_equilibrated, solve_small, solve_small_equilibrated, SMALL_SOLVE_MAX};
pub use sparse::{Pattern, SparseLu};
pub use tree::TreeLu;

use crate::constraints::Jacobian;
use nalgebra::DVector;

/// Size above which the sparse LU is used.
pub const DENSE_MAX: usize = 40;

/// A factorisation of a square matrix, dense or sparse.
#[derive(Debug, Clone)]
pub enum Factorization {
    /// The dense LU, for up to [`DENSE_MAX`] unknowns.
    Dense(Lu),
    /// Boxed: large and rarely used.
    Sparse(Box<SparseLu>),
    /// The block elimination of a fully driven tree's φ_q, O(n) (only for φ_q itself, never for
    /// the friction-augmented matrix).
    Tree(Box<TreeLu>),
}

impl Factorization {
    /// Dense up to [`DENSE_MAX`] unknowns, sparse beyond.
    pub fn for_size(n: usize) -> Self {
        if n <= DENSE_MAX {
            Factorization::Dense(Lu::new(n))
        } else {
            Factorization::Sparse(Box::new(SparseLu::new(n)))
        }
    }

    /// Factorises a square Jacobian given by compressed rows (`transpose`: its transpose).
    pub fn factor_jacobian(&mut self, jac: &Jacobian, transpose: bool) -> bool {
        match self {
            Factorization::Dense(lu) => {
                if transpose {
                    jac.to_dense_transpose(lu.matrix_mut());
                    lu.factor_in_place()
                } else {
                    lu.factor_jacobian(jac)
                }
            }
            Factorization::Sparse(lu) => lu.factor_with(|lu| {
                for r in 0..jac.nrows() {
                    let (cols, vals) = jac.row(r);
                    for (&c, &v) in cols.iter().zip(vals) {
                        if transpose {
                            lu.push(c, r, v);
                        } else {
                            lu.push(r, c, v);
                        }
                    }
                }
            }),
            Factorization::Tree(lu) => !transpose && lu.factor(jac),
        }
    }

    /// The sparse LU's structure of the last factorised pattern ([`SparseLu::pattern`]), if this
    /// is a sparse factorisation that has one.
    pub fn sparse_pattern(&self) -> Option<Pattern> {
        match self {
            Factorization::Sparse(lu) => lu.pattern(),
            _ => None,
        }
    }

    /// Starts a sparse factorisation from `pattern` ([`SparseLu::adopt`]); nothing otherwise.
    pub fn adopt_pattern(&mut self, pattern: &Pattern) {
        if let Factorization::Sparse(lu) = self {
            lu.adopt(pattern);
        }
    }

    /// Relative size of the smallest pivot (dense); 1 for a sparse factorisation that succeeded
    /// (faer does not expose its pivots; singularity shows as a failed factorisation).
    pub fn pivot_ratio(&self) -> f64 {
        match self {
            Factorization::Dense(lu) => lu.pivot_ratio,
            Factorization::Sparse(lu) => lu.pivot_ratio,
            Factorization::Tree(lu) => lu.pivot_ratio,
        }
    }

    /// x ← A⁻¹x.
    pub fn solve(&mut self, x: &mut DVector<f64>) {
        match self {
            Factorization::Dense(lu) => lu.solve(x),
            Factorization::Sparse(lu) => lu.solve(x, false),
            Factorization::Tree(lu) => lu.solve(x),
        }
    }

    /// x ← A⁻ᵀx.
    pub fn solve_transpose(&mut self, x: &mut DVector<f64>) {
        match self {
            Factorization::Dense(lu) => lu.solve_transpose(x),
            Factorization::Sparse(lu) => lu.solve(x, true),
            Factorization::Tree(lu) => lu.solve_transpose(x),
        }
    }

    /// xᵢ ← A⁻ᵀxᵢ for the right-hand sides stored one after another in `x` (A's size each):
    /// together in one pass when dense ([`Lu::solve_transpose_many`]), else one at a time through
    /// `scratch`.
    pub fn solve_transpose_many(&mut self, x: &mut [f64], scratch: &mut DVector<f64>) {
        if let Factorization::Dense(lu) = self {
            return lu.solve_transpose_many(x);
        }
        let n = scratch.len();
        for xi in x.chunks_exact_mut(n) {
            scratch.copy_from_slice(xi);
            self.solve_transpose(scratch);
            xi.copy_from_slice(scratch.as_slice());
        }
    }

    /// The dense LU, if this is one (the redundancy reduction needs its matrix).
    pub fn dense_mut(&mut self) -> Option<&mut Lu> {
        match self {
            Factorization::Dense(lu) => Some(lu),
            Factorization::Sparse(_) | Factorization::Tree(_) => None,
        }
    }

    /// The tree factorisation, if this is one.
    pub fn tree(&self) -> Option<&TreeLu> {
        match self {
            Factorization::Tree(lu) => Some(lu),
            _ => None,
        }
    }

    /// The tree factorisation, if this is one (the fully driven tree's fast path).
    pub fn tree_mut(&mut self) -> Option<&mut TreeLu> {
        match self {
            Factorization::Tree(lu) => Some(lu),
            _ => None,
        }
    }
}
