//! The residual of the dynamic equations and its scale-free size.

use super::{Problem, Workspace};
use nalgebra::DVector;

/// R(λ) = φ_qᵀλ − b − Σ dₖ fₖ(λ) into `ws.r`.
pub fn residual(p: &Problem, lambda: &DVector<f64>, ws: &mut Workspace) {
    ws.r.copy_from(&p.b);
    ws.r.gemv(1.0, &p.jt, lambda, -1.0);
    for t in &p.terms {
        let y = &t.load * lambda;
        let f = t.law.value(y.as_slice()) + t.constant;
        ws.r.axpy(-f, &t.dir, 1.0);
    }
}

/// max|Rᵢ| over the size of the terms in row i, taken separately over force rows and moment rows
/// (so that the measure does not depend on units): scale = maxᵢ (|bᵢ| + Σⱼ|Jᵀᵢⱼλⱼ| + Σₖ|dₖᵢ fₖ|).
pub fn relative_residual(p: &Problem, lambda: &DVector<f64>, ws: &mut Workspace) -> f64 {
    residual(p, lambda, ws);
    let f = super::magnitudes(p, lambda);
    let mut worst: f64 = 0.0;
    for group in [false, true] {
        let (mut rmax, mut scale): (f64, f64) = (0.0, 0.0);
        for i in 0..p.b.len() {
            if p.moment_rows[i] != group {
                continue;
            }
            let mut s = p.b[i].abs();
            for j in 0..lambda.len() {
                s += (p.jt[(i, j)] * lambda[j]).abs();
            }
            for (t, fk) in p.terms.iter().zip(&f) {
                s += (t.dir[i] * fk).abs();
            }
            scale = scale.max(s);
            rmax = rmax.max(ws.r[i].abs());
        }
        if scale > 0.0 {
            worst = worst.max(rmax / scale);
        }
    }
    worst
}
