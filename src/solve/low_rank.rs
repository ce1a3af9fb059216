//! The friction-augmented matrix as a low-rank update of φ_qᵀ.
//!
//! K = φ_qᵀ − Σₖ dₖ gₖᵀ, one rank-one term per joint with friction (gₖ = sₖ ∇hₖᵀ Lₖ). Only the
//! gₖ change from one iteration to the next, the dₖ and φ_q are fixed for the sample. With
//! W = φ_q⁻ᵀ D computed once per sample (one transposed solve per term with the kinematics' LU),
//! the Sherman–Morrison–Woodbury identity
//!
//! ```text
//! K⁻¹x = y + W (I − G W)⁻¹ G y,     y = φ_q⁻ᵀ x
//! ```
//!
//! costs per iteration one t × t factorisation (t the number of terms) instead of an n × n one.
//! K is singular exactly when the capacitance C = I − G W is (det K = det φ_qᵀ · det C).

use super::{Problem, MAX_LOAD};
use crate::linalg::{Factorization, Lu};
use nalgebra::{DMatrix, DVector};

/// Largest number of friction terms for which the low-rank form is used (beyond it the full
/// matrix is factorised: the t × t capacitance would cost more than it saves).
pub const MAX_TERMS: usize = 24;

/// The columns of W = φ_q⁻ᵀ D, one per friction term k: `y` ← φ_q⁻ᵀ dₖ (one transposed solve
/// with the kinematics' LU), handed to `column(k, y)`.
pub(super) fn solve_directions(
    p: &Problem,
    jlu: &mut Factorization,
    y: &mut DVector<f64>,
    mut column: impl FnMut(usize, &DVector<f64>),
) {
    for (k, term) in p.terms.iter().enumerate() {
        y.as_mut_slice().fill(0.0);
        for &(i, d) in &term.geometry.dir {
            y[i] += d;
        }
        jlu.solve_transpose(y);
        column(k, y);
    }
}

/// Scratch and factors of the low-rank form.
///
/// The t × n and n × t products are written as plain loops over contiguous slices: at the sizes of
/// the hot loop (n ≈ 9, t ≈ 4) nalgebra's general gemm/gemv cost several times their arithmetic.
#[derive(Debug, Clone, Default)]
pub struct LowRank {
    /// W = φ_q⁻ᵀ D, n × t (column k = φ_q⁻ᵀ dₖ, contiguous).
    w: DMatrix<f64>,
    /// G, t × n row-major (row k = sₖ ∇hₖᵀ Lₖ, contiguous).
    g: Vec<f64>,
    cap: Option<Lu>,
    y: DVector<f64>,
    z: DVector<f64>,
}

impl LowRank {
    /// Computes W for this sample's terms.
    pub fn prepare(&mut self, p: &Problem, jlu: &mut Factorization) {
        let (n, t) = (p.b.len(), p.terms.len());
        if self.w.shape() != (n, t) {
            self.w = DMatrix::zeros(n, t);
            self.g = vec![0.0; t * n];
            self.cap = Some(Lu::new(t));
            self.y = DVector::zeros(n);
            self.z = DVector::zeros(t);
        }
        let w = self.w.as_mut_slice();
        solve_directions(p, jlu, &mut self.y, |k, col| {
            w[k * n..(k + 1) * n].copy_from_slice(col.as_slice())
        });
    }

    /// Factorises C = I − G W at `lambda` (tangent, or the paper's secant); false if singular, with
    /// the pivot ratio of C in `pivot_ratio`.
    pub fn factor(
        &mut self,
        p: &Problem,
        lambda: &DVector<f64>,
        secant: bool,
        pivot_ratio: &mut f64,
    ) -> bool {
        let (n, t) = (p.b.len(), p.terms.len());
        let (mut y, mut grad) = ([0.0; MAX_LOAD], [0.0; MAX_LOAD]);
        let g = &mut self.g[..t * n];
        g.fill(0.0);
        for (k, term) in p.terms.iter().enumerate() {
            let dim = term.law.load_dim();
            term.load(lambda.as_slice(), &mut y);
            let h = term.law.value(&y[..dim]);
            if h <= 0.0 {
                continue;
            }
            term.law.gradient(&y[..dim], &mut grad);
            let scale = if secant { (h + term.constant) / h } else { 1.0 };
            let gk = &mut g[k * n..(k + 1) * n];
            for (row, gr) in term.geometry.load.iter().zip(&grad[..dim]) {
                let coef = scale * gr;
                for &(c, l) in row {
                    gk[c] += coef * l;
                }
            }
        }
        let cap = self.cap.as_mut().expect("prepared");
        // C = I − G W, column-major: entry (k, j) = δₖⱼ − (row k of G)·(column j of W).
        let (c, w) = (cap.matrix_mut().as_mut_slice(), self.w.as_slice());
        for j in 0..t {
            let wj = &w[j * n..(j + 1) * n];
            for k in 0..t {
                let gk = &g[k * n..(k + 1) * n];
                let dot: f64 = gk.iter().zip(wj).map(|(a, b)| a * b).sum();
                c[j * t + k] = f64::from(u8::from(k == j)) - dot;
            }
        }
        let ok = cap.factor_in_place();
        *pivot_ratio = cap.pivot_ratio;
        ok
    }

    /// W = φ_q⁻ᵀ D of the last [`Self::prepare`].
    pub fn w(&self) -> &DMatrix<f64> {
        &self.w
    }

    /// x ← K⁻¹ x with the last factorisation.
    pub fn solve(&mut self, jlu: &mut Factorization, x: &mut DVector<f64>) {
        let (n, t) = self.w.shape();
        jlu.solve_transpose(x);
        let (xs, g, w) = (
            &mut x.as_mut_slice()[..n],
            &self.g[..t * n],
            self.w.as_slice(),
        );
        for (k, z) in self.z.iter_mut().enumerate() {
            *z = g[k * n..(k + 1) * n]
                .iter()
                .zip(&*xs)
                .map(|(a, b)| a * b)
                .sum();
        }
        self.cap.as_mut().expect("factored").solve(&mut self.z);
        for (j, &z) in self.z.iter().enumerate() {
            for (xi, wi) in xs.iter_mut().zip(&w[j * n..(j + 1) * n]) {
                *xi += wi * z;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::{FrictionGeometry, Jacobian};
    use crate::friction::LoadLaw;
    use crate::solve::FrictionTerm;

    #[test]
    fn woodbury_solve_matches_the_assembled_matrix() {
        // A 4 × 4 φ_q with two journal terms.
        let dense = [
            [2.0, 0.3, 0.0, 1.0],
            [0.1, 1.5, 0.2, 0.0],
            [0.0, 0.4, 3.0, 0.5],
            [1.0, 0.0, 0.2, 2.5],
        ];
        let mut jac = Jacobian::new(4);
        for row in dense {
            for (c, v) in row.iter().enumerate() {
                jac.push(c, *v);
            }
            jac.end_row();
        }
        let term = |dir: Vec<(usize, f64)>, load: Vec<Vec<(usize, f64)>>| FrictionTerm {
            joint: 0,
            geometry: FrictionGeometry { dir, load },
            law: LoadLaw::Journal { arm: 0.2 },
            constant: 0.1,
        };
        let terms = vec![
            term(
                vec![(2, 1.0), (0, -0.5)],
                vec![vec![(0, 1.0)], vec![(1, 1.0), (3, 0.5)]],
            ),
            term(vec![(3, 1.0)], vec![vec![(2, 1.0)], vec![(0, -0.3)]]),
        ];
        let moment_rows = vec![false; 4];
        let p = Problem {
            jac: &jac,
            b: DVector::from_vec(vec![1.0, 2.0, -1.0, 0.5]),
            terms,
            moment_rows: &moment_rows,
            unreduced: None,
        };
        let lambda = DVector::from_vec(vec![3.0, -1.0, 2.0, 0.7]);
        let mut jlu = Factorization::Dense(Lu::new(4));
        assert!(jlu.factor_jacobian(&jac, false));
        for secant in [false, true] {
            let mut full = Factorization::Dense(Lu::new(4));
            super::super::augmented::assemble(&p, &lambda, None, secant, &mut full);
            assert!(full.pivot_ratio() > 0.0);
            let mut lr = LowRank::default();
            lr.prepare(&p, &mut jlu);
            let mut pr = 0.0;
            assert!(lr.factor(&p, &lambda, secant, &mut pr));
            let rhs = DVector::from_vec(vec![0.3, -2.0, 1.0, 4.0]);
            let (mut a, mut b) = (rhs.clone(), rhs.clone());
            full.solve(&mut a);
            lr.solve(&mut jlu, &mut b);
            assert!((a - b).amax() < 1e-12);
        }
    }
}
