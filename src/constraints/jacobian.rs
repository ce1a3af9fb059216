//! The constraint Jacobian in compressed rows, with the constraint values that come with it.
//!
//! Rows are written one after the other ([`Jacobian::push`], [`Jacobian::end_row`]); an entry may
//! appear twice in a row (a body on both sides of a joint) and the values add. The dense solvers
//! expand it, the sparse ones take it as it is; the pattern is the same at every sample.

use nalgebra::{DMatrix, DVector};

/// Sparse vector: (index, value) pairs, repeated indices add.
pub type SparseVec = Vec<(usize, f64)>;

/// A sparse m × n matrix in compressed rows.
#[derive(Debug, Clone, Default)]
pub struct Jacobian {
    /// Number of columns n (the model's `nv`).
    pub ncols: usize,
    /// Start of each row in `col`/`val`, plus one past the end (length nrows + 1).
    pub row_ptr: Vec<usize>,
    /// Column of each entry.
    pub col: Vec<usize>,
    /// Value of each entry.
    pub val: Vec<f64>,
}

impl Jacobian {
    /// An empty matrix (no rows) with `ncols` columns.
    pub fn new(ncols: usize) -> Self {
        Self {
            ncols,
            row_ptr: vec![0],
            col: Vec::new(),
            val: Vec::new(),
        }
    }

    /// Number of rows written so far.
    pub fn nrows(&self) -> usize {
        self.row_ptr.len() - 1
    }

    /// Removes all rows, keeping the allocations (one clear per evaluation).
    pub fn clear(&mut self) {
        self.row_ptr.truncate(1);
        self.col.clear();
        self.val.clear();
    }

    /// Appends an entry to the row being written.
    pub fn push(&mut self, col: usize, val: f64) {
        self.col.push(col);
        self.val.push(val);
    }

    /// Closes the row being written.
    pub fn end_row(&mut self) {
        self.row_ptr.push(self.col.len());
    }

    /// Entries of row r: (columns, values).
    pub fn row(&self, r: usize) -> (&[usize], &[f64]) {
        let (a, b) = (self.row_ptr[r], self.row_ptr[r + 1]);
        (&self.col[a..b], &self.val[a..b])
    }

    /// Sum of the row's entries in column c.
    pub fn get(&self, r: usize, c: usize) -> f64 {
        let (cols, vals) = self.row(r);
        let mut sum = 0.0;
        for (&k, &v) in cols.iter().zip(vals) {
            if k == c {
                sum += v;
            }
        }
        sum
    }

    /// out = J x.
    pub fn mul(&self, x: &[f64], out: &mut [f64]) {
        for (r, o) in out.iter_mut().enumerate().take(self.nrows()) {
            let (cols, vals) = self.row(r);
            *o = cols.iter().zip(vals).map(|(&c, v)| v * x[c]).sum();
        }
    }

    /// out = α·Jᵀ y + β·out.
    pub fn mul_transpose(&self, alpha: f64, y: &[f64], beta: f64, out: &mut [f64]) {
        for o in out.iter_mut() {
            *o *= beta;
        }
        for (r, yr) in y.iter().enumerate().take(self.nrows()) {
            let (cols, vals) = self.row(r);
            for (&c, v) in cols.iter().zip(vals) {
                out[c] += alpha * v * yr;
            }
        }
    }

    /// Writes J (m × n) densely into `out`.
    pub fn to_dense(&self, out: &mut DMatrix<f64>) {
        assert_eq!(out.shape(), (self.nrows(), self.ncols), "J's shape");
        // Column-major: entry (r, c) at c·m + r. The slice's fill is a memset, and walking the
        // rows by their bounds avoids the per-entry checks of `row` (this runs before every
        // dense factorisation).
        let m = out.nrows();
        let a = out.as_mut_slice();
        a.fill(0.0);
        for (r, bounds) in self.row_ptr.windows(2).enumerate() {
            let (b, e) = (bounds[0], bounds[1]);
            for (&c, &v) in self.col[b..e].iter().zip(&self.val[b..e]) {
                a[c * m + r] += v;
            }
        }
    }

    /// Writes Jᵀ (n × m) densely into `out`.
    pub fn to_dense_transpose(&self, out: &mut DMatrix<f64>) {
        assert_eq!(out.shape(), (self.ncols, self.nrows()), "Jᵀ's shape");
        // Column-major: entry (c, r) at r·n + c, so that row r of J fills column r contiguously.
        let n = out.nrows();
        let a = out.as_mut_slice();
        a.fill(0.0);
        if n == 0 {
            return;
        }
        for (col, bounds) in a.chunks_exact_mut(n).zip(self.row_ptr.windows(2)) {
            let (b, e) = (bounds[0], bounds[1]);
            for (&c, &v) in self.col[b..e].iter().zip(&self.val[b..e]) {
                col[c] += v;
            }
        }
    }
}

/// Constraint values at one configuration (a per-sample scratch, allocated once).
#[derive(Debug, Clone)]
pub struct ConstraintEval {
    /// φ(q) without the drivers' prescribed values.
    pub phi: DVector<f64>,
    /// φ_q, m × nv.
    pub jac: Jacobian,
    /// φ̇_q v (so γ = −bias − φ_tt).
    pub bias: DVector<f64>,
    /// Scratch for the planar model's evaluation: the pose and velocity of every body, computed
    /// once per evaluation for all rows (the velocities only by an evaluation of the bias, the
    /// one part that reads them).
    pub bodies: Vec<crate::constraints::planar::BodyState>,
}

impl ConstraintEval {
    /// Zeroed values for a model with `m` rows and `nv` velocity coordinates.
    pub fn new(m: usize, nv: usize) -> Self {
        Self {
            phi: DVector::zeros(m),
            jac: Jacobian::new(nv),
            bias: DVector::zeros(m),
            bodies: Vec::new(),
        }
    }
}
