//! The friction-augmented matrix of eqs. (13) and (15), and Newton's Jacobian.

use super::Problem;
use nalgebra::{DMatrix, DVector};

/// The friction-augmented matrix at `lambda`, without term `skip`: φ_qᵀ − Σ dₖ sₖ ∇hₖᵀ Lₖ, with
/// sₖ = (hₖ + cₖ)/hₖ for the paper's secant (`secant`) or 1 for Newton's tangent. `rhs` gets b plus,
/// for the secant, the constant parts of the terms at zero load (those the secant cannot carry).
#[allow(clippy::too_many_arguments)]
pub fn augmented(
    p: &Problem,
    lambda: &DVector<f64>,
    skip: Option<usize>,
    secant: bool,
    ws_y: &mut [f64],
    ws_g: &mut [f64],
    m: &mut DMatrix<f64>,
    rhs: &mut DVector<f64>,
) {
    m.copy_from(&p.jt);
    rhs.copy_from(&p.b);
    for (k, t) in p.terms.iter().enumerate() {
        if Some(k) == skip {
            continue;
        }
        let dim = t.law.load_dim();
        for (r, y) in ws_y.iter_mut().enumerate().take(dim) {
            *y = t.load.row(r).dot(&lambda.transpose());
        }
        let h = t.law.value(&ws_y[..dim]);
        if h > 0.0 {
            t.law.gradient(&ws_y[..dim], ws_g);
            let scale = if secant { (h + t.constant) / h } else { 1.0 };
            for (r, g) in ws_g.iter().enumerate().take(dim) {
                let coef = scale * g;
                if coef != 0.0 {
                    // m −= coef · dₖ Lₖ[r, :]
                    m.ger(-coef, &t.dir, &t.load.row(r).transpose(), 1.0);
                }
            }
        } else if secant {
            rhs.axpy(t.constant, &t.dir, 1.0);
        }
    }
}
