//! The residual of the dynamic equations and its scale-free size.

use super::{Evaluated, Problem, Workspace, MAX_LOAD};
use crate::constraints::Jacobian;
use nalgebra::DVector;

/// scaleᵢ += Σⱼ |Jⱼᵢ λⱼ|.
fn add_terms(jac: &Jacobian, lambda: &[f64], scale: &mut [f64]) {
    for (r, l) in lambda.iter().enumerate().take(jac.nrows()) {
        let (cols, vals) = jac.row(r);
        for (&c, v) in cols.iter().zip(vals) {
            scale[c] += (v * l).abs();
        }
    }
}

/// r += Jᵀλ and scale += Σⱼ|Jⱼᵢλⱼ|, one pass over J's entries. Not inlined: on its own the loop
/// keeps its pointers and the length in registers (inlined into [`relative_residual`] it reloaded
/// them from the stack at every entry).
#[inline(never)]
fn add_transposed(jac: &Jacobian, lambda: &[f64], r: &mut [f64], scale: &mut [f64]) {
    // Of r's length, so that one bounds check an entry covers both.
    let scale = &mut scale[..r.len()];
    // `val` of `col`'s length likewise (one check a row for both).
    let (col, val) = (&jac.col[..], &jac.val[..jac.col.len()]);
    let mut start = jac.row_ptr[0];
    for (l, &end) in lambda.iter().zip(&jac.row_ptr[1..]) {
        for (&c, v) in col[start..end].iter().zip(&val[start..end]) {
            let t = v * l;
            r[c] += t;
            scale[c] += t.abs();
        }
        start = end;
    }
}

/// R(λ) = φ_qᵀλ − b − Σ dₖ fₖ(λ) into `ws.r` (the magnitudes fₖ into `ws.f`), and
/// max|Rᵢ| over the size of the terms in row i, taken separately over force rows and moment rows
/// (so that the measure does not depend on units): scale = maxᵢ (|bᵢ| + Σⱼ|Jᵀᵢⱼλⱼ| + Σₖ|dₖᵢ fₖ|),
/// with J = φ_q and λ expanded from μ when the problem is reduced ([`super::Problem::unreduced`]).
pub fn relative_residual(p: &Problem, lambda: &DVector<f64>, ws: &mut Workspace) -> f64 {
    // The magnitudes fₖ = hₖ(Lₖλ) + cₖ, each joint's load and hₖ kept for the factorisation that
    // Newton makes next at this λ, the uniqueness test and the per-joint friction
    // ([`Workspace::evaluated_at`]).
    evaluate_laws(p, lambda, ws);
    residual_with_evaluated_laws(p, lambda, ws)
}

/// [`relative_residual`] at `lambda` where [`evaluate_laws`] has just been run at this same
/// `lambda` (its magnitudes in `ws.f`): Newton's start evaluates the laws first to see whether
/// the full residual is worth evaluating ([`super::magnitudes::Magnitudes::may_meet`]), and then
/// does not evaluate them twice.
pub(super) fn residual_with_evaluated_laws(
    p: &Problem,
    lambda: &DVector<f64>,
    ws: &mut Workspace,
) -> f64 {
    debug_assert!(ws.evaluated_at(lambda, p.terms.len()).is_some());
    // R = φ_qᵀλ − b − Σ dₖfₖ and its scale, in one pass over φ_q's entries when not reduced (over
    // plain slices: this runs two or three times a sample).
    let n = p.b.len();
    let (r, scale) = (&mut ws.r.as_mut_slice()[..n], &mut ws.scale[..n]);
    for ((r, s), b) in r.iter_mut().zip(scale.iter_mut()).zip(p.b.as_slice()) {
        *r = -b;
        *s = b.abs();
    }
    match p.unreduced {
        None => add_transposed(p.jac, lambda.as_slice(), r, scale),
        Some(u) => {
            p.jac.mul_transpose(1.0, lambda.as_slice(), 1.0, r);
            if ws.expanded.len() != u.q.nrows() {
                ws.expanded = DVector::zeros(u.q.nrows());
            }
            ws.expanded.gemv(1.0, u.q, lambda, 0.0);
            add_terms(u.jac, ws.expanded.as_slice(), scale);
        }
    }
    // The magnitudes' forces.
    let (r, scale) = (&mut ws.r.as_mut_slice()[..n], &mut ws.scale[..n]);
    for (t, &f) in p.terms.iter().zip(&ws.f) {
        for &(i, d) in &t.geometry.dir {
            r[i] -= f * d;
            scale[i] += (d * f).abs();
        }
    }
    // Force rows and moment rows, in one pass (plain comparisons skip a NaN as `f64::max` does,
    // in fewer instructions).
    // The maxima in scalars, force rows then moment rows by a branch on the row's kind (indexing
    // a two-entry array by it kept them in memory).
    let (mut rf, mut sf, mut rm, mut sm) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for ((r, s), &moment) in r.iter().zip(scale.iter()).zip(&p.moment_rows[..n]) {
        let (ra, sa) = (r.abs(), *s);
        let (rmax, smax) = if moment {
            (&mut rm, &mut sm)
        } else {
            (&mut rf, &mut sf)
        };
        if sa > *smax {
            *smax = sa;
        }
        if ra > *rmax {
            *rmax = ra;
        }
    }
    let mut worst: f64 = 0.0;
    for (rmax, smax) in [(rf, sf), (rm, sm)] {
        if smax > 0.0 {
            worst = worst.max(rmax / smax);
        }
    }
    worst
}

/// The terms' loads, law values and magnitudes at `lambda` into the workspace (the part of
/// [`relative_residual`] that Newton's first step on the magnitudes reads at its start,
/// [`super::newton`]). Written in place over sized buffers (no push per term), the loads summed
/// as [`FrictionTerm::load`](super::FrictionTerm::load) sums them.
pub(super) fn evaluate_laws(p: &Problem, lambda: &DVector<f64>, ws: &mut Workspace) {
    let terms = p.terms.len();
    ws.f.resize(terms, 0.0);
    ws.evaluated.resize(
        terms,
        Evaluated {
            load: [0.0; MAX_LOAD],
            h: 0.0,
        },
    );
    let l = lambda.as_slice();
    // (A load row times λ, as `FrictionTerm::load` sums it.)
    let dot = |row: &[(usize, f64)]| -> f64 { row.iter().map(|&(c, v)| v * l[c]).sum() };
    for ((t, e), f) in p.terms.iter().zip(&mut ws.evaluated).zip(&mut ws.f) {
        let dim = t.law.load_dim();
        // Two load rows (a planar joint's): the loads in registers, the law evaluated on them,
        // then stored. Written into `e.load` one by one and read back as a pair by the law, they
        // made the read wait until the writes reached the cache (a failed store-to-load
        // forwarding: a quarter of this function's time on the targets' slider-crank, `perf`).
        let (load, h) = match (dim, &t.geometry.load[..]) {
            (2, [r0, r1]) => {
                let y = [dot(r0), dot(r1), 0.0, 0.0, 0.0, 0.0];
                (y, t.law.value(&y[..2]))
            }
            _ => {
                let mut y = [0.0; MAX_LOAD];
                t.load(l, &mut y);
                (y, t.law.value(&y[..dim]))
            }
        };
        (e.load, e.h) = (load, h);
        *f = h + t.constant;
    }
    ws.evaluated_lambda.clear();
    ws.evaluated_lambda.extend_from_slice(l);
}
