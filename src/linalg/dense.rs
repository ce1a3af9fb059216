//! Small dense LU with partial pivoting, in place and without allocation after construction.
//!
//! The hot loop solves with φ_q (velocities, accelerations) and with φ_qᵀ (multipliers) at every
//! sample: one factorisation serves both through [`Lu::solve`] and [`Lu::solve_transpose`].
//! nalgebra's LU consumes its matrix and has no transposed solve, hence this helper. The matrix is
//! stored column-major, so the elimination runs over contiguous columns.

use nalgebra::{DMatrix, DVector};

/// A dense LU factorisation P·A = L·U of an n × n matrix (equilibrated first), reusable across
/// samples: the storage is allocated once by [`Lu::new`].
#[derive(Debug, Clone)]
pub struct Lu {
    lu: DMatrix<f64>,
    perm: Vec<usize>,
    /// Smallest |pivot| over largest |pivot| of the last factorisation (of the equilibrated matrix).
    pub pivot_ratio: f64,
    /// Row and column scaling applied before factorising (equilibration), undone in the solves.
    row_scale: Vec<f64>,
    col_scale: Vec<f64>,
    tmp: Vec<f64>,
}

impl Lu {
    /// Storage for n × n matrices; nothing is factorised yet.
    pub fn new(n: usize) -> Self {
        Self {
            lu: DMatrix::zeros(n, n),
            perm: (0..n).collect(),
            pivot_ratio: 0.0,
            row_scale: vec![1.0; n],
            col_scale: vec![1.0; n],
            tmp: vec![0.0; n],
        }
    }

    /// The size n.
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
        if n == 0 {
            self.pivot_ratio = 1.0;
            return true;
        }
        let a = self.lu.as_mut_slice();
        debug_assert_eq!(a.len(), n * n);
        // Equilibrate: rows, then columns, to unit max-norm (plain comparisons: no NaN care needed,
        // a NaN fails the pivot test below). Written over whole columns, as selects rather than
        // branches, so that the compiler vectorises them.
        let rs = &mut self.row_scale;
        rs.fill(0.0);
        for col in a.chunks_exact(n) {
            for (m, v) in rs.iter_mut().zip(col) {
                let v = v.abs();
                *m = if v > *m { v } else { *m };
            }
        }
        for m in rs.iter_mut() {
            *m = if *m > 0.0 { 1.0 / *m } else { 1.0 };
        }
        for (col, cs) in a.chunks_exact_mut(n).zip(self.col_scale.iter_mut()) {
            let mut m = 0.0f64;
            for (v, r) in col.iter_mut().zip(rs.iter()) {
                *v *= r;
                let x = v.abs();
                m = if x > m { x } else { m };
            }
            let c = if m > 0.0 { 1.0 / m } else { 1.0 };
            *cs = c;
            for v in col.iter_mut() {
                *v *= c;
            }
        }
        for (k, p) in self.perm.iter_mut().enumerate() {
            *p = k;
        }
        let (mut pmin, mut pmax) = (f64::INFINITY, 0.0f64);
        for k in 0..n {
            // Pivot: the largest entry of column k at or below the diagonal.
            let (mut piv, mut best) = (k, a[k * n + k].abs());
            for (i, v) in a[k * n + k + 1..(k + 1) * n].iter().enumerate() {
                let v = v.abs();
                if v > best {
                    piv = k + 1 + i;
                    best = v;
                }
            }
            if best.is_nan() || best == 0.0 || best == f64::INFINITY {
                self.pivot_ratio = 0.0;
                return false;
            }
            pmin = pmin.min(best);
            pmax = pmax.max(best);
            if piv != k {
                for col in a.chunks_exact_mut(n) {
                    col.swap(k, piv);
                }
                self.perm.swap(k, piv);
            }
            // Multipliers in column k, then update the trailing columns (contiguous axpys).
            let (left, right) = a.split_at_mut((k + 1) * n);
            let colk = &mut left[k * n + k..k * n + n];
            let inv = 1.0 / colk[0];
            for v in &mut colk[1..] {
                *v *= inv;
            }
            let colk = &colk[1..];
            for col in right.chunks_exact_mut(n) {
                let akj = col[k];
                if akj != 0.0 {
                    let tail = &mut col[k + 1..];
                    for (x, l) in tail.iter_mut().zip(colk) {
                        *x -= l * akj;
                    }
                }
            }
        }
        self.pivot_ratio = pmin / pmax;
        true
    }

    /// Solves A x = b in place.
    pub fn solve(&mut self, b: &mut DVector<f64>) {
        let n = self.dim();
        let a = self.lu.as_slice();
        // L U = P R A C: (R A C) y = R b, x = C y.
        for (t, &p) in self.tmp.iter_mut().zip(&self.perm) {
            *t = b[p] * self.row_scale[p];
        }
        // Forward with unit L, column by column.
        for j in 0..n {
            let tj = self.tmp[j];
            if tj != 0.0 {
                let col = &a[j * n..(j + 1) * n];
                for (t, l) in self.tmp[j + 1..].iter_mut().zip(&col[j + 1..]) {
                    *t -= l * tj;
                }
            }
        }
        // Backward with U, column by column.
        for j in (0..n).rev() {
            let col = &a[j * n..(j + 1) * n];
            let tj = self.tmp[j] / col[j];
            self.tmp[j] = tj;
            if tj != 0.0 {
                for (t, u) in self.tmp[..j].iter_mut().zip(&col[..j]) {
                    *t -= u * tj;
                }
            }
        }
        for ((x, t), c) in b.iter_mut().zip(&self.tmp).zip(&self.col_scale) {
            *x = t * c;
        }
    }

    /// Solves Aᵀ x = b in place.
    pub fn solve_transpose(&mut self, b: &mut DVector<f64>) {
        let n = self.dim();
        let a = self.lu.as_slice();
        // Aᵀ = C⁻¹ Uᵀ Lᵀ P R⁻¹: Uᵀ w = C b, Lᵀ z = w, x = R Pᵀ z.
        for ((t, x), c) in self.tmp.iter_mut().zip(b.iter()).zip(&self.col_scale) {
            *t = x * c;
        }
        // Uᵀ is lower triangular: row i of Uᵀ is column i of U (contiguous).
        for i in 0..n {
            let col = &a[i * n..(i + 1) * n];
            let s: f64 = col[..i]
                .iter()
                .zip(&self.tmp[..i])
                .map(|(u, t)| u * t)
                .sum();
            self.tmp[i] = (self.tmp[i] - s) / col[i];
        }
        // Lᵀ is unit upper triangular: row i of Lᵀ is column i of L below the diagonal.
        for i in (0..n).rev() {
            let col = &a[i * n..(i + 1) * n];
            let s: f64 = col[i + 1..]
                .iter()
                .zip(&self.tmp[i + 1..])
                .map(|(l, t)| l * t)
                .sum();
            self.tmp[i] -= s;
        }
        for (t, &p) in self.tmp.iter().zip(&self.perm) {
            b[p] = t * self.row_scale[p];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> DMatrix<f64> {
        DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 2.0, 1.0, 1e3, //
                1.0, 0.5, 0.0, 2.0, //
                3.0, 0.0, 1e-3, 1.0, //
                0.2, 1.0, 4.0, 0.0,
            ],
        )
    }

    #[test]
    fn solves_and_transposed_solves_match_a_direct_product() {
        let a = sample();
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
    fn random_systems_solve_to_round_off() {
        // A deterministic pseudo-random sweep of sizes and scalings.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [1, 2, 3, 7, 12, 30] {
            let a = DMatrix::from_fn(n, n, |i, j| {
                next() * 10f64.powi(((i + 2 * j) % 5) as i32 - 2)
            });
            let x = DVector::from_fn(n, |_, _| next());
            let mut lu = Lu::new(n);
            assert!(lu.factor(&a));
            let mut b = &a * &x;
            lu.solve(&mut b);
            let mut bt = a.transpose() * &x;
            lu.solve_transpose(&mut bt);
            assert!((b - &x).amax() < 1e-9, "n = {n}");
            assert!((bt - &x).amax() < 1e-9, "n = {n}");
        }
    }

    #[test]
    fn singular_matrix_is_refused() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let mut lu = Lu::new(2);
        let ok = lu.factor(&a);
        assert!(!ok || lu.pivot_ratio < 1e-15);
    }
}
