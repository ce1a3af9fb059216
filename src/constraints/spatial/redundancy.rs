//! Redundant constraints: which equations depend on the others, and whose multipliers are not
//! unique (design notes, fact 6).
//!
//! Works on any [`Model`], on the Jacobian made dimensionless as for the degrees of freedom
//! (angle columns and rows scaled by the length scale). Two answers:
//!
//! * the *dependent rows*: rows in their order, each kept when it adds to the rank of the rows
//!   kept before it (modified Gram–Schmidt, twice): the ones left out are "the" redundant
//!   equations, and since a loop joint's rows come after the tree's, they are the loop's;
//! * the *non-unique rows*: rows with a component in the left null space of φ_q (from an SVD):
//!   their multipliers, and so the reactions of their joints and the friction those feed, are
//!   not determined by the dynamics. This set does not depend on the scaling.

use crate::constraints::{ConstraintEval, Model};
use crate::model::JointId;
use nalgebra::DMatrix;

/// Singular values (and Gram–Schmidt residuals) below this fraction count as zero, as in the
/// degree-of-freedom count.
const RANK_TOL: f64 = 1e-9;

/// The redundancy of a model's equations at a configuration.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Redundancy {
    /// Rows of φ_q.
    pub equations: usize,
    /// Rank of φ_q.
    pub rank: usize,
    /// Rows that depend on the rows before them (equations − rank of them, when the two rank
    /// estimates agree).
    pub dependent_rows: Vec<usize>,
    /// Rows whose multipliers are not unique.
    pub non_unique_rows: Vec<usize>,
}

impl Redundancy {
    /// Equations − rank.
    pub fn redundant(&self) -> usize {
        self.equations - self.rank
    }

    /// The joint owning each of `rows` (its own rows or its driver), deduplicated in order; rows
    /// of no joint (mimic rows) are left out.
    pub fn joints_of(model: &dyn Model, njoints: usize, rows: &[usize]) -> Vec<JointId> {
        let mut out: Vec<JointId> = Vec::new();
        for &r in rows {
            let owner = (0..njoints)
                .find(|&j| model.joint_rows(j).range().contains(&r))
                .or_else(|| model.drivers().iter().find(|d| d.row == r).map(|d| d.joint));
            if let Some(j) = owner {
                if !out.contains(&j) {
                    out.push(j);
                }
            }
        }
        out.sort_unstable();
        out
    }
}

/// φ_q of `model` at `q` as a dense matrix made dimensionless: angle columns divided and angle
/// rows multiplied by the length scale, so that rank decisions do not depend on the unit of length.
/// Used here and by the degree-of-freedom count (`scene::dof`).
pub fn dimensionless_jacobian(model: &dyn Model, q: &[f64]) -> DMatrix<f64> {
    let (m, n) = (model.m(), model.nv());
    let mut eval = ConstraintEval::new(m, n);
    model.eval(q, &vec![0.0; n], &mut eval);
    let mut jac = DMatrix::zeros(m, n);
    eval.jac.to_dense(&mut jac);
    let l = model.length_scale();
    for c in 0..n {
        if model.velocity_is_angular(c) {
            jac.column_mut(c).scale_mut(1.0 / l);
        }
    }
    for r in 0..m {
        if model.row_is_angle(r) {
            jac.row_mut(r).scale_mut(l);
        }
    }
    jac
}

/// The redundancy of `model`'s equations at configuration `q`.
pub fn redundancy(model: &dyn Model, q: &[f64]) -> Redundancy {
    let (m, n) = (model.m(), model.nv());
    let jac = dimensionless_jacobian(model, q);
    if m == 0 || n == 0 {
        return Redundancy {
            equations: m,
            rank: 0,
            dependent_rows: (0..m).collect(),
            non_unique_rows: (0..m).collect(),
        };
    }
    // Rank and left null space from the SVD.
    let svd = jac.clone().svd(true, false);
    let smax = svd.singular_values.max();
    let rank = svd
        .singular_values
        .iter()
        .filter(|&&s| s > RANK_TOL * smax)
        .count();
    let u = svd.u.expect("U was requested");
    let mut non_unique_rows = Vec::new();
    for r in 0..m {
        let inside: f64 = (0..u.ncols())
            .filter(|&i| svd.singular_values[i] > RANK_TOL * smax)
            .map(|i| u[(r, i)] * u[(r, i)])
            .sum();
        if 1.0 - inside > 1e-12 {
            non_unique_rows.push(r);
        }
    }
    // Dependent rows in order: Gram–Schmidt against the rows kept so far.
    let mut basis: Vec<nalgebra::DVector<f64>> = Vec::new();
    let mut dependent_rows = Vec::new();
    let row_max = (0..m).fold(0.0f64, |a, r| a.max(jac.row(r).norm()));
    for r in 0..m {
        let mut x = jac.row(r).transpose();
        for _ in 0..2 {
            for b in &basis {
                let c = b.dot(&x);
                x.axpy(-c, b, 1.0);
            }
        }
        let norm = x.norm();
        if norm > RANK_TOL * row_max && basis.len() < n {
            basis.push(x / norm);
        } else {
            dependent_rows.push(r);
        }
    }
    Redundancy {
        equations: m,
        rank,
        dependent_rows,
        non_unique_rows,
    }
}
