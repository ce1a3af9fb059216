//! The residual of the dynamic equations and its scale-free size.

use super::{Problem, Workspace};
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
    // R = φ_qᵀλ − b − Σ dₖfₖ and its scale, in one pass over φ_q's entries when not reduced.
    for ((r, s), b) in ws.r.iter_mut().zip(ws.scale.iter_mut()).zip(p.b.iter()) {
        *r = -b;
        *s = b.abs();
    }
    match p.unreduced {
        None => {
            for (row, l) in lambda.iter().enumerate().take(p.jac.nrows()) {
                let (cols, vals) = p.jac.row(row);
                for (&c, v) in cols.iter().zip(vals) {
                    let t = v * l;
                    ws.r[c] += t;
                    ws.scale[c] += t.abs();
                }
            }
        }
        Some(u) => {
            p.jac
                .mul_transpose(1.0, lambda.as_slice(), 1.0, ws.r.as_mut_slice());
            if ws.expanded.len() != u.q.nrows() {
                ws.expanded = DVector::zeros(u.q.nrows());
            }
            ws.expanded.gemv(1.0, u.q, lambda, 0.0);
            add_terms(u.jac, ws.expanded.as_slice(), &mut ws.scale);
        }
    }
    super::magnitudes(p, lambda, &mut ws.f);
    for (t, f) in p.terms.iter().zip(&ws.f) {
        for &(i, d) in &t.geometry.dir {
            ws.r[i] -= f * d;
            ws.scale[i] += (d * f).abs();
        }
    }
    let mut worst: f64 = 0.0;
    for group in [false, true] {
        let (mut rmax, mut scale): (f64, f64) = (0.0, 0.0);
        for i in 0..p.b.len() {
            if p.moment_rows[i] == group {
                scale = scale.max(ws.scale[i]);
                rmax = rmax.max(ws.r[i].abs());
            }
        }
        if scale > 0.0 {
            worst = worst.max(rmax / scale);
        }
    }
    worst
}
