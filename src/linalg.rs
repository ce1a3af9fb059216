//! Small dense LU with partial pivoting, in place and without allocation after construction.
//!
//! The hot loop solves with φ_q (velocities, accelerations) and with φ_qᵀ (multipliers) at every
//! sample: one factorisation serves both through [`Lu::solve`] and [`Lu::solve_transpose`].
//! nalgebra's LU consumes its matrix and has no transposed solve, hence this helper.

use nalgebra::{DMatrix, DVector};

#[derive(Debug, Clone)]
pub struct Lu {
    lu: DMatrix<f64>,
    perm: Vec<usize>,
    /// Smallest |pivot| over largest |pivot| of the last factorisation (of the equilibrated matrix).
    pub pivot_ratio: f64,
    /// Column scaling applied before factorising (equilibration), undone in the solves.
    col_scale: Vec<f64>,
    row_scale: Vec<f64>,
    tmp: Vec<f64>,
}

impl Lu {
    pub fn new(n: usize) -> Self {
        Self {
            lu: DMatrix::zeros(n, n),
            perm: (0..n).collect(),
            pivot_ratio: 0.0,
            col_scale: vec![1.0; n],
            row_scale: vec![1.0; n],
            tmp: vec![0.0; n],
        }
    }

    pub fn dim(&self) -> usize {
        self.perm.len()
    }

    /// Factorises `a` (square); see [`Self::factor_in_place`].
    pub fn factor(&mut self, a: &DMatrix<f64>) -> bool {
        self.lu.copy_from(a);
        self.factor_in_place()
    }

    /// The matrix to fill before [`Self::factor_in_place`] (avoids a copy).
    pub fn matrix_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.lu
    }

    /// Factorises the matrix written through [`Self::matrix_mut`]. Rows and columns are first
    /// scaled to unit max-norm so that the pivot ratio does not depend on units; returns false for
    /// an exactly singular matrix.
    pub fn factor_in_place(&mut self) -> bool {
        let n = self.dim();
        for i in 0..n {
            let m = (0..n).fold(0.0f64, |m, j| m.max(self.lu[(i, j)].abs()));
            self.row_scale[i] = if m > 0.0 { 1.0 / m } else { 1.0 };
            for j in 0..n {
                self.lu[(i, j)] *= self.row_scale[i];
            }
        }
        for j in 0..n {
            let m = (0..n).fold(0.0f64, |m, i| m.max(self.lu[(i, j)].abs()));
            self.col_scale[j] = if m > 0.0 { 1.0 / m } else { 1.0 };
            for i in 0..n {
                self.lu[(i, j)] *= self.col_scale[j];
            }
        }
        for (k, p) in self.perm.iter_mut().enumerate() {
            *p = k;
        }
        let (mut pmin, mut pmax) = (f64::INFINITY, 0.0f64);
        for k in 0..n {
            let (mut piv, mut best) = (k, self.lu[(k, k)].abs());
            for i in k + 1..n {
                let v = self.lu[(i, k)].abs();
                if v > best {
                    piv = i;
                    best = v;
                }
            }
            pmin = pmin.min(best);
            pmax = pmax.max(best);
            if best == 0.0 || !best.is_finite() {
                self.pivot_ratio = 0.0;
                return false;
            }
            if piv != k {
                self.lu.swap_rows(k, piv);
                self.perm.swap(k, piv);
            }
            let d = self.lu[(k, k)];
            for i in k + 1..n {
                let l = self.lu[(i, k)] / d;
                self.lu[(i, k)] = l;
                if l != 0.0 {
                    for j in k + 1..n {
                        let u = self.lu[(k, j)];
                        self.lu[(i, j)] -= l * u;
                    }
                }
            }
        }
        self.pivot_ratio = if n == 0 { 1.0 } else { pmin / pmax };
        true
    }

    /// Solves A x = b in place.
    pub fn solve(&mut self, b: &mut DVector<f64>) {
        let n = self.dim();
        // (R A C) y = R b, x = C y; with P the row permutation: L U = P R A C.
        for i in 0..n {
            self.tmp[i] = b[self.perm[i]] * self.row_scale[self.perm[i]];
        }
        for i in 0..n {
            let mut s = self.tmp[i];
            for j in 0..i {
                s -= self.lu[(i, j)] * self.tmp[j];
            }
            self.tmp[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = self.tmp[i];
            for j in i + 1..n {
                s -= self.lu[(i, j)] * self.tmp[j];
            }
            self.tmp[i] = s / self.lu[(i, i)];
        }
        for i in 0..n {
            b[i] = self.tmp[i] * self.col_scale[i];
        }
    }

    /// Solves Aᵀ x = b in place.
    pub fn solve_transpose(&mut self, b: &mut DVector<f64>) {
        let n = self.dim();
        // Aᵀ = R⁻¹ Pᵀ (L U)ᵀ... : (LU)ᵀ z = C b, x = R Pᵀ z.
        for i in 0..n {
            self.tmp[i] = b[i] * self.col_scale[i];
        }
        for i in 0..n {
            let mut s = self.tmp[i];
            for j in 0..i {
                s -= self.lu[(j, i)] * self.tmp[j];
            }
            self.tmp[i] = s / self.lu[(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = self.tmp[i];
            for j in i + 1..n {
                s -= self.lu[(j, i)] * self.tmp[j];
            }
            self.tmp[i] = s;
        }
        for i in 0..n {
            let p = self.perm[i];
            b[p] = self.tmp[i] * self.row_scale[p];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_and_transposed_solves_match_a_direct_product() {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 2.0, 1.0, 1e3, //
                1.0, 0.5, 0.0, 2.0, //
                3.0, 0.0, 1e-3, 1.0, //
                0.2, 1.0, 4.0, 0.0,
            ],
        );
        let x = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]);
        let mut lu = Lu::new(4);
        assert!(lu.factor(&a));
        let mut b = &a * &x;
        lu.solve(&mut b);
        assert!((b - &x).amax() < 1e-12);
        let mut bt = a.transpose() * &x;
        lu.solve_transpose(&mut bt);
        assert!((bt - &x).amax() < 1e-12);
    }

    #[test]
    fn singular_matrix_is_refused() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let mut lu = Lu::new(2);
        let ok = lu.factor(&a);
        assert!(!ok || lu.pivot_ratio < 1e-15);
    }
}
