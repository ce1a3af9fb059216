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

use super::{Evaluated, Problem, MAX_LOAD};
use crate::linalg::{Factorization, Lu};
use nalgebra::{DMatrix, DVector};

/// Largest number of friction terms for which the low-rank form is used (beyond it the full
/// matrix is factorised: the t × t capacitance would cost more than it saves).
pub const MAX_TERMS: usize = 24;

/// W = φ_q⁻ᵀ D into `w` (n × t column-major, column k = φ_q⁻ᵀ dₖ for friction term k): the
/// columns dₖ written out, then solved together with the kinematics' LU (`y`: n entries of
/// scratch for a factorisation that solves one at a time).
pub(super) fn solve_directions(
    p: &Problem,
    jlu: &mut Factorization,
    y: &mut DVector<f64>,
    w: &mut [f64],
) {
    solve_directions_from(p, 0, jlu, y, w);
}

/// [`solve_directions`] for the columns of terms `from..`, the others left as they are.
fn solve_directions_from(
    p: &Problem,
    from: usize,
    jlu: &mut Factorization,
    y: &mut DVector<f64>,
    w: &mut [f64],
) {
    let n = p.b.len();
    let w = &mut w[n * from..n * p.terms.len()];
    w.fill(0.0);
    for (term, col) in p.terms[from..].iter().zip(w.chunks_exact_mut(n)) {
        for &(i, d) in &term.geometry.dir {
            col[i] += d;
        }
    }
    jlu.solve_transpose_many(w, y);
}

/// Scratch and factors of the low-rank form.
///
/// G is kept as its non-zero entries (a joint's load reads a few multipliers: the slider-crank's
/// G has about 20 of its 36 entries), and the products with it and with W are plain loops over
/// slices: at the sizes of the hot loop (n ≈ 9, t ≈ 4) nalgebra's general gemm/gemv cost several
/// times their arithmetic.
#[derive(Debug, Clone, Default)]
pub struct LowRank {
    /// W = φ_q⁻ᵀ D, n × t (column k = φ_q⁻ᵀ dₖ, contiguous).
    w: DMatrix<f64>,
    /// G = Σₖ eₖ sₖ ∇hₖᵀ Lₖ as entries (k, c, value); a column may repeat within a row (the
    /// values add).
    g: Vec<(usize, usize, f64)>,
    cap: Option<Lu>,
    y: DVector<f64>,
    z: DVector<f64>,
    /// W, the capacitance's LU and z of the shape before the current one: a sample with a joint
    /// at rest solves its friction ranges with one term more and the next sample goes back, which
    /// reallocated the three (eight allocations) each way.
    spare: Option<TermSized>,
}

/// The parts of [`LowRank`] whose size is the number of terms.
#[derive(Debug, Clone)]
struct TermSized {
    w: DMatrix<f64>,
    cap: Option<Lu>,
    z: DVector<f64>,
}

impl LowRank {
    /// Computes W for this sample's terms. With `kept` > 0 the first `kept` terms of `p` are
    /// those of the problem last prepared, on the same φ_q: their columns of W are kept (moved
    /// along when the number of terms changes), and only the others solved. The friction ranges
    /// at a joint at rest solve the sample's problem with one term appended, on either side; a
    /// column solved alone has the arithmetic of one solved with others
    /// ([`Factorization::solve_transpose_many`]).
    pub fn prepare(&mut self, p: &Problem, jlu: &mut Factorization, kept: usize) {
        let (n, t) = (p.b.len(), p.terms.len());
        // (Columns that W does not have are solved, whatever the caller says.)
        let kept = if self.w.nrows() == n {
            kept.min(t).min(self.w.ncols())
        } else {
            0
        };
        if self.w.shape() != (n, t) {
            // The storage of the last other shape back when it is this one, else new; the current
            // one kept as the spare (every value is written before it is read).
            let mut other = match self.spare.take() {
                Some(s) if s.w.shape() == (n, t) => s,
                _ => TermSized {
                    w: DMatrix::zeros(n, t),
                    cap: Some(Lu::new(t)),
                    z: DVector::zeros(t),
                },
            };
            std::mem::swap(&mut self.w, &mut other.w);
            std::mem::swap(&mut self.cap, &mut other.cap);
            std::mem::swap(&mut self.z, &mut other.z);
            // The kept columns from the last shape's W (n rows each, contiguous).
            self.w.as_mut_slice()[..n * kept].copy_from_slice(&other.w.as_slice()[..n * kept]);
            self.spare = Some(other);
            if self.y.len() != n {
                self.y = DVector::zeros(n);
            }
        }
        // G's storage is not sized here: `factor` extends it, growing it (amortized) only when a
        // sample's terms have more entries than any before, so that the iterations of a sample
        // whose terms have been factored once do not allocate. (Summing the terms' load lengths
        // to reserve them was 0.1k instructions a sample on the targets' slider-crank.)
        solve_directions_from(p, kept, jlu, &mut self.y, self.w.as_mut_slice());
    }

    /// Factorises C = I − G W at `lambda` (tangent, or the paper's secant); false if singular, with
    /// the pivot ratio of C in `pivot_ratio`. `evaluated`: the terms' loads and law values at
    /// `lambda` when the residual was just evaluated there (Newton), else they are computed here.
    pub fn factor(
        &mut self,
        p: &Problem,
        lambda: &DVector<f64>,
        evaluated: Option<&[Evaluated]>,
        secant: bool,
        pivot_ratio: &mut f64,
    ) -> bool {
        let (n, t) = (p.b.len(), p.terms.len());
        let (mut y, mut grad) = ([0.0; MAX_LOAD], [0.0; MAX_LOAD]);
        self.g.clear();
        for (k, term) in p.terms.iter().enumerate() {
            let dim = term.law.load_dim();
            let h = term.load_and_value(k, lambda.as_slice(), evaluated, &mut y);
            if h <= 0.0 {
                continue;
            }
            term.law.gradient(&y[..dim], &mut grad);
            let scale = if secant { (h + term.constant) / h } else { 1.0 };
            for (row, gr) in term.geometry.load.iter().zip(&grad[..dim]) {
                let coef = scale * gr;
                if coef != 0.0 {
                    self.g.extend(row.iter().map(|&(c, l)| (k, c, coef * l)));
                }
            }
        }
        let cap = self.cap.as_mut().expect("prepared");
        // C = I − G W, column-major t × t: entry (k, j) = δₖⱼ − Σ over G's entries (k, c) of
        // G_kc W_cj.
        let (c, w) = (cap.matrix_mut().as_mut_slice(), &self.w.as_slice()[..n * t]);
        c.fill(0.0);
        for k in 0..t {
            c[k * t + k] = 1.0;
        }
        for &(k, col, v) in &self.g {
            for j in 0..t {
                c[j * t + k] -= v * w[j * n + col];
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
        let n = self.w.nrows();
        jlu.solve_transpose(x);
        let (xs, z) = (&mut x.as_mut_slice()[..n], self.z.as_mut_slice());
        z.fill(0.0);
        for &(k, c, v) in &self.g {
            z[k] += v * xs[c];
        }
        self.cap.as_mut().expect("factored").solve(&mut self.z);
        for (&zj, wj) in self.z.iter().zip(self.w.as_slice().chunks_exact(n)) {
            for (xi, wi) in xs.iter_mut().zip(wj) {
                *xi += wi * zj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn woodbury_solve_matches_the_assembled_matrix() {
        let fixture = super::super::fixtures::two_journals(0.2);
        let (jac, p) = (&fixture.jac, fixture.problem());
        let lambda = DVector::from_vec(vec![3.0, -1.0, 2.0, 0.7]);
        let mut jlu = Factorization::Dense(Lu::new(4));
        assert!(jlu.factor_jacobian(jac, false));
        for secant in [false, true] {
            let mut full = Factorization::Dense(Lu::new(4));
            super::super::augmented::assemble(&p, &lambda, None, secant, &mut full);
            assert!(full.pivot_ratio() > 0.0);
            let mut lr = LowRank::default();
            lr.prepare(&p, &mut jlu, 0);
            let mut pr = 0.0;
            assert!(lr.factor(&p, &lambda, None, secant, &mut pr));
            let rhs = DVector::from_vec(vec![0.3, -2.0, 1.0, 4.0]);
            let (mut a, mut b) = (rhs.clone(), rhs.clone());
            full.solve(&mut a);
            lr.solve(&mut jlu, &mut b);
            assert!((a - b).amax() < 1e-12);
        }
    }

    /// The friction ranges' prepare: W of a problem with a term appended (and then with the
    /// appended term's direction reversed), keeping the columns of the problem before, is the W
    /// prepared afresh, bit for bit; a `kept` beyond the columns W has is solved all the same.
    #[test]
    fn kept_columns_are_those_prepared_afresh() {
        let fixture = super::super::fixtures::two_journals(0.2);
        let full = fixture.problem();
        let mut jlu = Factorization::Dense(Lu::new(4));
        assert!(jlu.factor_jacobian(&fixture.jac, false));
        let afresh = |p: &Problem, jlu: &mut Factorization| {
            let mut lr = LowRank::default();
            lr.prepare(p, jlu, 0);
            lr.w().clone()
        };
        let bits = |w: &DMatrix<f64>| w.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        let first = Problem {
            terms: full.terms[..1].to_vec(),
            ..full.clone()
        };
        let mut reversed = full.clone();
        for e in &mut reversed.terms[1].geometry.dir {
            e.1 = -e.1;
        }
        let mut lr = LowRank::default();
        lr.prepare(&first, &mut jlu, 0);
        lr.prepare(&full, &mut jlu, 1);
        assert_eq!(bits(lr.w()), bits(&afresh(&full, &mut jlu)));
        lr.prepare(&reversed, &mut jlu, 1);
        assert_eq!(bits(lr.w()), bits(&afresh(&reversed, &mut jlu)));
        // The reversed column is another one (the test would pass with W left as it was).
        assert_ne!(bits(lr.w()), bits(&afresh(&full, &mut jlu)));
        let mut fresh = LowRank::default();
        fresh.prepare(&full, &mut jlu, 2);
        assert_eq!(bits(fresh.w()), bits(&afresh(&full, &mut jlu)));
    }
}
