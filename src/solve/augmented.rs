//! The friction-augmented matrix of eqs. (13) and (15), and Newton's Jacobian.

use super::{Problem, MAX_LOAD};
use crate::linalg::Factorization;
use nalgebra::{DMatrix, DVector};

/// Writes φ_qᵀ − Σₖ sₖ dₖ ∇hₖᵀ Lₖ at `lambda` into `m`, without term `skip`: sₖ = (hₖ + cₖ)/hₖ for
/// the paper's secant (`secant`), 1 for Newton's tangent. Terms at zero load contribute no row
/// (their gradient is zero); [`secant_rhs`] gives the secant's right-hand side for them.
pub fn fill(
    p: &Problem,
    lambda: &DVector<f64>,
    skip: Option<usize>,
    secant: bool,
    m: &mut DMatrix<f64>,
) {
    p.jac.to_dense_transpose(m);
    let (mut y, mut g) = ([0.0; MAX_LOAD], [0.0; MAX_LOAD]);
    for (k, t) in p.terms.iter().enumerate() {
        if Some(k) == skip {
            continue;
        }
        let dim = t.law.load_dim();
        t.load(lambda.as_slice(), &mut y);
        let h = t.law.value(&y[..dim]);
        if h <= 0.0 {
            continue;
        }
        t.law.gradient(&y[..dim], &mut g);
        let scale = if secant { (h + t.constant) / h } else { 1.0 };
        for (row, gr) in t.geometry.load.iter().zip(&g[..dim]) {
            let coef = scale * gr;
            if coef == 0.0 {
                continue;
            }
            for &(i, d) in &t.geometry.dir {
                for &(c, l) in row {
                    m[(i, c)] -= coef * d * l;
                }
            }
        }
    }
}

/// b plus, for the secant, the constant part of the terms at zero load (which it cannot carry).
pub fn secant_rhs(p: &Problem, lambda: &DVector<f64>, rhs: &mut DVector<f64>) {
    rhs.copy_from(&p.b);
    let mut y = [0.0; MAX_LOAD];
    for t in &p.terms {
        let dim = t.law.load_dim();
        t.load(lambda.as_slice(), &mut y);
        if t.law.value(&y[..dim]) <= 0.0 {
            for &(i, d) in &t.geometry.dir {
                rhs[i] += t.constant * d;
            }
        }
    }
}

/// Assembles the friction-augmented matrix (as [`fill`] does) into `target` and factorises it:
/// densely for a dense factorisation, as sparse entries (φ_qᵀ's pattern plus one outer product
/// per term) for a sparse one. False if the factorisation fails.
pub fn assemble(
    p: &Problem,
    lambda: &DVector<f64>,
    skip: Option<usize>,
    secant: bool,
    target: &mut Factorization,
) -> bool {
    match target {
        Factorization::Dense(lu) => {
            fill(p, lambda, skip, secant, lu.matrix_mut());
            lu.factor_in_place()
        }
        // φ_q's tree elimination does not apply to the augmented matrix.
        Factorization::Tree(_) => false,
        Factorization::Sparse(lu) => lu.factor_with(|lu| {
            for r in 0..p.jac.nrows() {
                let (cols, vals) = p.jac.row(r);
                for (&c, &v) in cols.iter().zip(vals) {
                    lu.push(c, r, v);
                }
            }
            let (mut y, mut g) = ([0.0; MAX_LOAD], [0.0; MAX_LOAD]);
            for (k, t) in p.terms.iter().enumerate() {
                let dim = t.law.load_dim();
                t.load(lambda.as_slice(), &mut y);
                let h = t.law.value(&y[..dim]);
                // Keep the pattern of every term (zeros where it does not contribute), so that the
                // symbolic factorisation stays valid from one sample and iteration to the next.
                let active = Some(k) != skip && h > 0.0;
                if active {
                    t.law.gradient(&y[..dim], &mut g);
                }
                let scale = if secant && active {
                    (h + t.constant) / h
                } else {
                    1.0
                };
                for (row, gr) in t.geometry.load.iter().zip(&g[..dim]) {
                    let coef = if active { scale * gr } else { 0.0 };
                    for &(i, d) in &t.geometry.dir {
                        for &(c, l) in row {
                            lu.push(i, c, -coef * d * l);
                        }
                    }
                }
            }
        }),
    }
}
