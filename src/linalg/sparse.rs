//! faer's sparse LU behind a triplet interface, with the symbolic factorisation (column ordering
//! and elimination structure) computed once and reused while the sparsity pattern is unchanged,
//! as it is from one sample to the next.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu as FaerLu, SymbolicLu};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use nalgebra::DVector;

/// A sparse LU (faer) of a square matrix given as triplets: [`SparseLu::clear`], then
/// [`SparseLu::push`] every entry, then factorise and solve.
#[derive(Debug, Clone)]
pub struct SparseLu {
    n: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    /// The pattern the symbolic data below was built for.
    pattern: Vec<(usize, usize)>,
    symbolic: Option<(
        SymbolicSparseColMat<usize>,
        Argsort<usize>,
        SymbolicLu<usize>,
    )>,
    numeric: Option<FaerLu<usize, f64>>,
    /// 1 after a successful factorisation, 0 after a failed one.
    pub pivot_ratio: f64,
}

impl SparseLu {
    /// An empty n × n matrix.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            rows: vec![],
            cols: vec![],
            vals: vec![],
            pattern: vec![],
            symbolic: None,
            numeric: None,
            pivot_ratio: 0.0,
        }
    }

    /// Removes all entries, keeping the allocations and the symbolic factorisation.
    pub fn clear(&mut self) {
        self.rows.clear();
        self.cols.clear();
        self.vals.clear();
    }

    /// Adds an entry (duplicates add up).
    pub fn push(&mut self, r: usize, c: usize, v: f64) {
        self.rows.push(r);
        self.cols.push(c);
        self.vals.push(v);
    }

    /// Factorises the pushed entries; false if the matrix is singular.
    pub fn factor(&mut self) -> bool {
        self.numeric = None;
        self.pivot_ratio = 0.0;
        let same = self.pattern.len() == self.rows.len()
            && self
                .pattern
                .iter()
                .zip(self.rows.iter().zip(&self.cols))
                .all(|(&(r, c), (&r2, &c2))| r == r2 && c == c2);
        if !same || self.symbolic.is_none() {
            let idx: Vec<Pair<usize, usize>> = self
                .rows
                .iter()
                .zip(&self.cols)
                .map(|(&r, &c)| Pair::new(r, c))
                .collect();
            let Ok((sym, argsort)) =
                SymbolicSparseColMat::try_new_from_indices(self.n, self.n, &idx)
            else {
                return false;
            };
            let Ok(slu) = SymbolicLu::try_new(sym.as_ref()) else {
                return false;
            };
            self.symbolic = Some((sym, argsort, slu));
            self.pattern = self
                .rows
                .iter()
                .copied()
                .zip(self.cols.iter().copied())
                .collect();
        }
        let (sym, argsort, slu) = self.symbolic.as_ref().expect("built above");
        let Ok(mat) = SparseColMat::new_from_argsort(sym.clone(), argsort, &self.vals) else {
            return false;
        };
        match FaerLu::try_new_with_symbolic(slu.clone(), mat.as_ref()) {
            Ok(lu) => {
                self.numeric = Some(lu);
                self.pivot_ratio = 1.0;
                true
            }
            Err(_) => false,
        }
    }

    /// x ← A⁻¹x (or A⁻ᵀx).
    pub fn solve(&self, x: &mut DVector<f64>, transpose: bool) {
        let lu = self.numeric.as_ref().expect("factorised before solving");
        let mut m = faer::MatMut::from_column_major_slice_mut(x.as_mut_slice(), self.n, 1);
        if transpose {
            lu.solve_transpose_in_place(m.as_mut());
        } else {
            lu.solve_in_place(m.as_mut());
        }
        if !x.iter().all(|v| v.is_finite()) {
            x.fill(f64::NAN);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_and_transposed_solves_and_pattern_reuse() {
        let n = 5;
        let entries = [
            (0, 0, 4.0),
            (1, 1, 3.0),
            (2, 2, 2.0),
            (3, 3, 5.0),
            (4, 4, 1.5),
            (0, 4, 1.0),
            (4, 0, -1.0),
            (2, 1, 0.5),
            (3, 2, 0.25),
        ];
        let dense = |scale: f64| {
            let mut a = nalgebra::DMatrix::zeros(n, n);
            for &(r, c, v) in &entries {
                a[(r, c)] += v * if r == c { 1.0 } else { scale };
            }
            a
        };
        let mut lu = SparseLu::new(n);
        for scale in [1.0, 2.0] {
            lu.clear();
            for &(r, c, v) in &entries {
                lu.push(r, c, v * if r == c { 1.0 } else { scale });
            }
            assert!(lu.factor());
            let a = dense(scale);
            let x = DVector::from_vec(vec![1.0, -2.0, 3.0, 0.5, 4.0]);
            let mut b = &a * &x;
            lu.solve(&mut b, false);
            assert!((b - &x).amax() < 1e-12);
            let mut bt = a.transpose() * &x;
            lu.solve(&mut bt, true);
            assert!((bt - &x).amax() < 1e-12);
        }
    }
}
