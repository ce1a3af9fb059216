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

/// R(λ) = φ_qᵀλ − b − Σ dₖ fₖ(λ) into `ws.r` (the magnitudes fₖ into `ws.f`), and
/// max|Rᵢ| over the size of the terms in row i, taken separately over force rows and moment rows
/// (so that the measure does not depend on units): scale = maxᵢ (|bᵢ| + Σⱼ|Jᵀᵢⱼλⱼ| + Σₖ|dₖᵢ fₖ|),
/// with J = φ_q and λ expanded from μ when the problem is reduced ([`super::Problem::unreduced`]).
pub fn relative_residual(p: &Problem, lambda: &DVector<f64>, ws: &mut Workspace) -> f64 {
    // R = φ_qᵀλ − b − Σ dₖfₖ and its scale, in one pass over φ_q's entries when not reduced (over
    // plain slices: this runs two or three times a sample).
    let n = p.b.len();
    let (r, scale) = (&mut ws.r.as_mut_slice()[..n], &mut ws.scale[..n]);
    for ((r, s), b) in r.iter_mut().zip(scale.iter_mut()).zip(p.b.as_slice()) {
        *r = -b;
        *s = b.abs();
    }
    match p.unreduced {
        None => {
            let jac = p.jac;
            for (l, span) in lambda.as_slice().iter().zip(jac.row_ptr.windows(2)) {
                let (cols, vals) = (&jac.col[span[0]..span[1]], &jac.val[span[0]..span[1]]);
                for (&c, v) in cols.iter().zip(vals) {
                    let t = v * l;
                    r[c] += t;
                    scale[c] += t.abs();
                }
            }
        }
        Some(u) => {
            p.jac.mul_transpose(1.0, lambda.as_slice(), 1.0, r);
            if ws.expanded.len() != u.q.nrows() {
                ws.expanded = DVector::zeros(u.q.nrows());
            }
            ws.expanded.gemv(1.0, u.q, lambda, 0.0);
            add_terms(u.jac, ws.expanded.as_slice(), scale);
        }
    }
    // The magnitudes fₖ = hₖ(Lₖλ) + cₖ, each joint's load and hₖ kept for the factorisation that
    // Newton makes next at this λ, the uniqueness test and the per-joint friction
    // ([`Workspace::evaluated_at`]).
    ws.f.clear();
    ws.evaluated.clear();
    for t in &p.terms {
        let mut e = Evaluated {
            load: [0.0; MAX_LOAD],
            h: 0.0,
        };
        t.load(lambda.as_slice(), &mut e.load);
        e.h = t.law.value(&e.load[..t.law.load_dim()]);
        ws.f.push(e.h + t.constant);
        ws.evaluated.push(e);
    }
    ws.evaluated_lambda.clear();
    ws.evaluated_lambda.extend_from_slice(lambda.as_slice());
    for (t, f) in p.terms.iter().zip(&ws.f) {
        for &(i, d) in &t.geometry.dir {
            r[i] -= f * d;
            scale[i] += (d * f).abs();
        }
    }
    // Force rows and moment rows, in one pass.
    let (mut rmax, mut smax) = ([0.0f64; 2], [0.0f64; 2]);
    for ((r, s), &moment) in r.iter().zip(scale.iter()).zip(&p.moment_rows[..n]) {
        let g = usize::from(moment);
        smax[g] = smax[g].max(*s);
        rmax[g] = rmax[g].max(r.abs());
    }
    let mut worst: f64 = 0.0;
    for g in 0..2 {
        if smax[g] > 0.0 {
            worst = worst.max(rmax[g] / smax[g]);
        }
    }
    worst
}
