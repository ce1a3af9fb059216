//! Is the solution of a sample's friction equations unique? A cheap test from the orientation of
//! the friction-augmented matrix.
//!
//! The equations R(λ) = φ_qᵀλ − b − Σₖ dₖ (hₖ(Lₖλ) + cₖ) = 0 have hₖ positively homogeneous of
//! degree one (|N|, the friction circle's |F|, …), so the map λ ↦ R(λ) + b is made of pieces on which
//! its Jacobian K(λ) = φ_qᵀ − Σₖ dₖ ∇hₖᵀLₖ depends only on the direction of the joint loads. With
//! the low-rank form of [`super::low_rank`], det K(λ) = det φ_qᵀ · det(I − G(λ)W), and since ∇hₖ is
//! odd, K(−λ) = φ_qᵀ + Σₖ dₖ ∇hₖᵀLₖ has det φ_qᵀ · det(I + G(λ)W).
//!
//! The criterion: the sample is flagged as not unique when det(I − GW) at the solution is not
//! positive, or det(I + GW), or one of the determinants with a single joint's load reversed (row k
//! of G negated: K where that joint's load points the other way); i.e. when the
//! friction-augmented matrix at the solution, or at the same loads with some reversed, is oriented
//! against the frictionless φ_qᵀ.
//! * For one friction term with a one-component load (a planar slider's normal force, h = μ|N|)
//!   it is exact: the map is linear on each side of N = 0 with determinants det φ_qᵀ (1 ∓ x), and
//!   it folds (each right-hand side it reaches has two solutions, one on each side, the others
//!   none) exactly when the two have opposite signs, |x| ≥ 1, which is when one of the two tested
//!   determinants is not positive.
//! * In general, a solution with det(I − GW) < 0 is on a sheet of the equations that is folded
//!   over the frictionless one: it is not what raising μ continuously from 0 reaches without a
//!   fold, and (when the map is proper, i.e. short of self-locking) the degree argument gives at
//!   least two more solutions. A reversed determinant ≤ 0 says the map is not coherently oriented
//!   (it folds between the solution's loads and the reversed ones, so some right-hand sides have
//!   several solutions); it does not prove a second solution for this right-hand side, so the flag
//!   reads "may not be unique" there rather than a count.
//!
//! Cost: t loads and gradients (t the number of friction terms), one t × t product and t + 2 t × t
//! determinants, reusing the W = φ_q⁻ᵀD the paper's method and Newton prepared for the sample.
//! Beyond [`super::low_rank::MAX_TERMS`] terms (the full-matrix path) the test is not made.

use super::{low_rank, Problem, Workspace, MAX_LOAD};
use crate::linalg::Factorization;
use nalgebra::{DMatrix, DVector};

/// det(I − G W) at `lambda`, and the smallest of det(I + G W) and of the determinants with one
/// joint's load reversed (row k of G negated): the orientation of the friction-augmented matrix at
/// the solution and at the reversed loads, relative to φ_qᵀ (positive: as without friction).
/// `prepared` says the workspace's W is of this problem (the last solve of `p` used the paper's
/// method or Newton); otherwise it is computed here with `jlu`, the LU of φ_q. None when the problem
/// has no terms or too many for the low-rank form.
pub fn orientation(
    p: &Problem,
    lambda: &DVector<f64>,
    prepared: bool,
    jlu: &mut Factorization,
    ws: &mut Workspace,
) -> Option<[f64; 2]> {
    let t = p.terms.len();
    if t == 0 || t > low_rank::MAX_TERMS {
        return None;
    }
    if !prepared || !ws.use_low_rank {
        ws.prepare(p, jlu);
    }
    let w = ws.low_rank.w();
    if w.shape() != (p.b.len(), t) {
        return None;
    }
    let (mut y, mut grad) = ([0.0; MAX_LOAD], [0.0; MAX_LOAD]);
    // G W, t × t, row k = ∇hₖᵀ Lₖ W.
    let mut gw = DMatrix::zeros(t, t);
    for (k, term) in p.terms.iter().enumerate() {
        let dim = term.law.load_dim();
        term.load(lambda.as_slice(), &mut y);
        if term.law.value(&y[..dim]) <= 0.0 {
            continue;
        }
        term.law.gradient(&y[..dim], &mut grad);
        for (row, gr) in term.geometry.load.iter().zip(&grad[..dim]) {
            for &(c, l) in row {
                for j in 0..t {
                    gw[(k, j)] += gr * l * w[(c, j)];
                }
            }
        }
    }
    let identity = DMatrix::<f64>::identity(t, t);
    let here = (&identity - &gw).determinant();
    // Every load reversed, then each joint's load alone reversed (row k of G negated).
    let mut reversed = (&identity + &gw).determinant();
    if t > 1 {
        let mut one = &identity - &gw;
        for k in 0..t {
            for j in 0..t {
                one[(k, j)] = f64::from(u8::from(k == j)) + gw[(k, j)];
            }
            reversed = reversed.min(one.determinant());
            for j in 0..t {
                one[(k, j)] = f64::from(u8::from(k == j)) - gw[(k, j)];
            }
        }
    }
    Some([here, reversed])
}

/// The flag of a sample of `p` whose friction equations may have several solutions (see the
/// module documentation), or None. `orientation` is from [`orientation`].
pub fn flag(p: &Problem, orientation: Option<[f64; 2]>) -> Option<&'static str> {
    // One term with a one-component load: the criterion is exact either way.
    let exact = p.terms.len() == 1 && p.terms[0].law.load_dim() == 1;
    match orientation? {
        [here, _] if here <= 0.0 => Some("several_friction_solutions"),
        [_, reversed] if reversed <= 0.0 && exact => Some("several_friction_solutions"),
        [_, reversed] if reversed <= 0.0 => Some("friction_solution_may_not_be_unique"),
        _ => None,
    }
}
