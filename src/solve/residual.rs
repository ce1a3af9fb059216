//! The residual of the dynamic equations and its scale-free size.

use super::{Problem, Workspace};
use nalgebra::DVector;

/// R(λ) = φ_qᵀλ − b − Σ dₖ fₖ(λ) into `ws.r`; the magnitudes fₖ into `ws.f`.
pub fn residual(p: &Problem, lambda: &DVector<f64>, ws: &mut Workspace) {
    ws.r.copy_from(&p.b);
    p.jac
        .mul_transpose(1.0, lambda.as_slice(), -1.0, ws.r.as_mut_slice());
    super::magnitudes(p, lambda, &mut ws.f);
    for (t, f) in p.terms.iter().zip(&ws.f) {
        for &(i, d) in &t.geometry.dir {
            ws.r[i] -= f * d;
        }
    }
}

/// max|Rᵢ| over the size of the terms in row i, taken separately over force rows and moment rows
/// (so that the measure does not depend on units): scale = maxᵢ (|bᵢ| + Σⱼ|Jᵀᵢⱼλⱼ| + Σₖ|dₖᵢ fₖ|).
pub fn relative_residual(p: &Problem, lambda: &DVector<f64>, ws: &mut Workspace) -> f64 {
    residual(p, lambda, ws);
    for (s, b) in ws.scale.iter_mut().zip(p.b.iter()) {
        *s = b.abs();
    }
    for r in 0..p.jac.nrows() {
        let (cols, vals) = p.jac.row(r);
        for (&c, v) in cols.iter().zip(vals) {
            ws.scale[c] += (v * lambda[r]).abs();
        }
    }
    for (t, f) in p.terms.iter().zip(&ws.f) {
        for &(i, d) in &t.geometry.dir {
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
