//! faer's sparse LU behind a triplet interface, with the symbolic factorisation (column ordering
//! and elimination structure) computed once and reused while the sparsity pattern is unchanged,
//! as it is from one sample to the next, and the numeric factorisation redone over the pivot
//! sequence of the last full one while its pivots stay acceptable (a refactorisation, as KLU's).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::perm::PermRef;
use faer::sparse::linalg::lu::simplicial::{
    factorize_simplicial_numeric_lu, factorize_simplicial_numeric_lu_scratch, SimplicialLu,
};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, Par};
use nalgebra::DVector;
use std::sync::Arc;

/// A sparse LU (faer) of a square matrix given as triplets: [`SparseLu::clear`], then
/// [`SparseLu::push`] every entry, then factorise and solve.
///
/// Everything that depends only on the pattern is made once and kept while the pattern stays:
/// the compressed-column structure, where each triplet lands in it, the symbolic factorisation,
/// the numeric factors' storage and the scratch memory. A factorisation then refactorises the
/// values summed into place over the kept pivot sequence (or runs faer's numeric LU, see
/// [`SparseLu::factor`]); nothing is allocated (at thousands of unknowns the allocations, copies
/// and clears of building all that afresh were a fifth of a sample).
///
/// While the pushed entries follow the kept pattern, each is summed into its compressed slot as
/// it is pushed: the pattern check and the scatter are one pass over it, and the triplets' rows
/// and columns are not stored (at 6003 unknowns, recording the triplets, comparing them with the
/// pattern and scattering them were three passes of some 54 k entries, each larger than the
/// first-level cache, at every factorisation). An entry that leaves the pattern turns the pushes
/// back into plain triplets (the ones before it rebuilt from the pattern) and the next
/// factorisation makes the structure afresh.
pub struct SparseLu {
    n: usize,
    /// The triplets' rows and columns, when they are not following the kept pattern (see
    /// `following`).
    rows: Vec<usize>,
    cols: Vec<usize>,
    /// Every pushed value, in push order (while following the pattern only when `keep_values`).
    vals: Vec<f64>,
    /// Whether the pushes keep their values ([`SparseLu::factor_with`] does not while they follow
    /// the pattern, and calls its filling again to record them if they leave it).
    keep_values: bool,
    /// Set when an entry left the pattern in a push that keeps no values: the entries are lost
    /// (and the rest ignored) until [`SparseLu::factor_with`] fills again.
    lost: bool,
    /// The pattern's structure, or None before the first factorisation (shared with the
    /// [`Pattern`]s taken from it).
    structure: Option<Arc<Structure>>,
    /// Whether the entries pushed since the last [`SparseLu::clear`] are the first `cursor` of
    /// the kept pattern, their values summed into `csc_vals` (`rows` and `cols` then empty).
    following: bool,
    cursor: usize,
    /// The compressed-column values of the last factorised matrix (while `following`, the sums
    /// of the entries pushed so far).
    csc_vals: Vec<f64>,
    /// faer's factors, for a pattern faer factorises with its supernodal variant (these are not
    /// refactorised).
    numeric: NumericLu<usize, f64>,
    /// faer's simplicial factors and row permutation (forward, inverse) of the last full
    /// factorisation, kept to reuse their storage (their values are copied into `plan`).
    simplicial: SimplicialLu<usize, f64>,
    row_perm: (Vec<usize>, Vec<usize>),
    /// The fixed pivot sequence and factor patterns of the last full factorisation, with the
    /// factors of the last factorisation (full or refactorised), for a simplicial pattern.
    plan: Plan,
    /// Which factors hold the last factorisation's result.
    factored: Factored,
    /// Scratch for the factorisation and the solves (sized for both).
    scratch: MemBuffer,
    /// 1 after a successful factorisation, 0 after a failed one.
    pub pivot_ratio: f64,
    /// How many factorisations ran faer's full LU (with its pivot search) rather than a
    /// refactorisation over the kept pivot sequence (for tests and diagnostics).
    full_factorisations: usize,
}

/// Which factors hold the result of the last factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Factored {
    /// None (never factorised, or the last factorisation failed).
    No,
    /// [`Plan`]'s own (a simplicial pattern).
    Plan,
    /// faer's [`NumericLu`] (a supernodal pattern).
    Faer,
}

/// The structure a [`SparseLu`] made for a pattern of triplets (the symbolic factorisation with
/// it), to start another one of the same size from ([`SparseLu::adopt`]): a scene's check of its
/// φ_q at the URDF configuration leaves it to the analyses, whose kinematics factorise the same
/// pattern (at 6003 unknowns the symbolic analysis costs about as much as ten numeric
/// factorisations).
#[derive(Debug, Clone)]
pub struct Pattern(Arc<Structure>);

/// What a pattern of triplets fixes.
#[derive(Debug)]
struct Structure {
    /// The triplets' (row, column) pairs in push order.
    pattern: Vec<(u32, u32)>,
    /// Compressed columns of the pattern (duplicates merged).
    csc: SymbolicSparseColMat<usize>,
    /// Per triplet, its slot in the compressed values.
    slot: Vec<u32>,
    symbolic: SymbolicLu<usize>,
    /// Whether faer factorises this pattern with its simplicial (left-looking, column by column)
    /// variant, whose factors can be read and refactorised; the supernodal one's cannot.
    simplicial: bool,
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLu")
            .field("n", &self.n)
            .field("entries", &self.vals.len())
            .field("factored", &self.factored)
            .field("refactorable", &self.plan.valid)
            .field("pivot_ratio", &self.pivot_ratio)
            .finish_non_exhaustive()
    }
}

impl Clone for SparseLu {
    /// A copy with the same entries and structure; its factors are made at its first
    /// factorisation.
    fn clone(&self) -> Self {
        let mut copy = Self {
            rows: self.rows.clone(),
            cols: self.cols.clone(),
            vals: self.vals.clone(),
            following: self.following,
            keep_values: self.keep_values,
            lost: self.lost,
            cursor: self.cursor,
            ..Self::new(self.n)
        };
        if let Some(s) = &self.structure {
            copy.keep(s.clone());
            copy.csc_vals.copy_from_slice(&self.csc_vals);
        }
        copy
    }
}

impl Structure {
    /// The structure of the triplets (`rows`, `cols`) of an n × n matrix, or None if faer cannot
    /// analyse it.
    fn new(n: usize, rows: &[usize], cols: &[usize]) -> Option<Self> {
        // (Indices in u32 to halve the pattern's memory traffic.)
        if rows.iter().chain(cols).any(|&i| i >= n) || u32::try_from(n).is_err() {
            return None;
        }
        // Triplets bucketed by column (a counting sort), then by row within each column.
        let mut start = vec![0usize; n + 1];
        for &c in cols {
            start[c + 1] += 1;
        }
        for c in 0..n {
            start[c + 1] += start[c];
        }
        let mut order = vec![0usize; rows.len()];
        let mut next = start.clone();
        for (k, &c) in cols.iter().enumerate() {
            order[next[c]] = k;
            next[c] += 1;
        }
        for c in 0..n {
            order[start[c]..start[c + 1]].sort_unstable_by_key(|&k| rows[k]);
        }
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(rows.len());
        let mut slot = vec![0u32; rows.len()];
        let mut last = None;
        for &k in &order {
            let (r, c) = (rows[k], cols[k]);
            if last != Some((r, c)) {
                row_idx.push(r);
                col_ptr[c + 1] += 1;
                last = Some((r, c));
            }
            slot[k] = (row_idx.len() - 1) as u32;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let csc = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_lu(csc.as_ref(), Default::default()).ok()?;
        // faer does not say which variant it chose; its numeric scratch is exactly the simplicial
        // one's for the simplicial variant, and larger for the supernodal one (which adds a
        // transposed copy of the matrix to it).
        let simplicial = symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default())
            == factorize_simplicial_numeric_lu_scratch::<usize, f64>(n, n);
        Some(Self {
            pattern: rows
                .iter()
                .zip(cols)
                .map(|(&r, &c)| (r as u32, c as u32))
                .collect(),
            csc,
            slot,
            symbolic,
            simplicial,
        })
    }
}

impl SparseLu {
    /// An empty n × n matrix.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            rows: vec![],
            cols: vec![],
            vals: vec![],
            structure: None,
            following: false,
            keep_values: true,
            lost: false,
            cursor: 0,
            csc_vals: vec![],
            numeric: NumericLu::new(),
            simplicial: SimplicialLu::new(),
            row_perm: (vec![], vec![]),
            plan: Plan::default(),
            factored: Factored::No,
            scratch: MemBuffer::new(StackReq::EMPTY),
            pivot_ratio: 0.0,
            full_factorisations: 0,
        }
    }

    /// Removes all entries, keeping the allocations and the symbolic factorisation; the next
    /// entries are summed into place while they follow the kept pattern.
    pub fn clear(&mut self) {
        self.rows.clear();
        self.cols.clear();
        self.vals.clear();
        self.cursor = 0;
        self.lost = false;
        self.following = self.structure.is_some();
        if self.following {
            self.csc_vals.fill(0.0);
        }
    }

    /// Adds an entry (duplicates add up). Always inlined: called through the filling closure of
    /// [`SparseLu::factor_with`] it was otherwise a call per entry.
    #[inline(always)]
    pub fn push(&mut self, r: usize, c: usize, v: f64) {
        if self.following {
            let s = self.structure.as_ref().expect("following a kept pattern");
            if s.pattern.get(self.cursor) == Some(&(r as u32, c as u32)) {
                // Summed in push order from zero, as a fresh structure sums the triplets.
                self.csc_vals[s.slot[self.cursor] as usize] += v;
                self.cursor += 1;
                if self.keep_values {
                    self.vals.push(v);
                }
                return;
            }
            if !self.keep_values {
                self.following = false;
                self.lost = true;
                return;
            }
            self.leave_pattern();
        }
        if self.lost {
            return;
        }
        self.rows.push(r);
        self.cols.push(c);
        self.vals.push(v);
    }

    /// Factorises the matrix whose entries `fill` pushes, as [`SparseLu::clear`], the pushes and
    /// [`SparseLu::factor`] do; false if it is singular. While the entries follow the kept
    /// pattern their values are only summed into place (not also stored in push order, a stream
    /// of the pattern's length at every factorisation); if they leave it (or stop short of it),
    /// `fill` runs again to record them as triplets for a new structure.
    pub fn factor_with(&mut self, fill: impl Fn(&mut Self)) -> bool {
        self.keep_values = false;
        self.clear();
        fill(self);
        let complete = !self.lost
            && (!self.following
                || self
                    .structure
                    .as_ref()
                    .is_some_and(|s| s.pattern.len() == self.cursor));
        self.keep_values = true;
        if !complete {
            self.clear();
            fill(self);
        }
        self.factor()
    }

    /// The entries pushed so far as plain triplets: the first `cursor` of the pattern.
    #[cold]
    fn leave_pattern(&mut self) {
        debug_assert!(self.keep_values && self.vals.len() == self.cursor);
        let s = self.structure.take().expect("following a kept pattern");
        self.set_triplets(&s.pattern[..self.cursor]);
        self.structure = Some(s);
        self.following = false;
    }

    /// The structure of the last factorised pattern, if any.
    pub fn pattern(&self) -> Option<Pattern> {
        self.structure.clone().map(Pattern)
    }

    /// Starts from `pattern` (made by an LU of the same size): a factorisation of entries that
    /// follow it needs no symbolic analysis. Clears the entries and the factors.
    pub fn adopt(&mut self, pattern: &Pattern) {
        if pattern.0.csc.nrows() != self.n {
            return;
        }
        self.keep(pattern.0.clone());
        self.factored = Factored::No;
        self.pivot_ratio = 0.0;
        self.clear();
    }

    /// Keeps `s` as the pattern's structure, with values and scratch sized for it (and no pivot
    /// sequence: the kept one was another pattern's).
    fn keep(&mut self, s: Arc<Structure>) {
        self.plan.valid = false;
        self.csc_vals = vec![0.0; s.csc.row_idx().len()];
        let need = StackReq::any_of(&[
            s.symbolic
                .factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
            s.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        self.scratch = MemBuffer::new(need);
        self.structure = Some(s);
    }

    /// `rows` and `cols` from (row, column) pairs.
    fn set_triplets(&mut self, pairs: &[(u32, u32)]) {
        self.rows.clear();
        self.cols.clear();
        self.rows.extend(pairs.iter().map(|&(r, _)| r as usize));
        self.cols.extend(pairs.iter().map(|&(_, c)| c as usize));
    }

    /// Factorises the pushed entries; false if the matrix is singular.
    ///
    /// A pattern faer factorises column by column (its simplicial variant, the one of the
    /// mechanisms' sparse Jacobians) is refactorised over the pivot sequence and factor patterns
    /// of the last full factorisation: the matrices of successive samples differ only in their
    /// values, and faer's per-column depth-first search of the factors' pattern, its pivot
    /// search and its growth of the factors' storage were well over a third of its numeric LU
    /// (at 6003 unknowns; a sample of the generated engine takes 37 % fewer instructions
    /// without them). Should a kept pivot have become too small for the new values (or anything
    /// be non-finite), faer's full factorisation runs instead and its pivot sequence is kept.
    pub fn factor(&mut self) -> bool {
        self.factored = Factored::No;
        self.pivot_ratio = 0.0;
        let same = self.following
            && self
                .structure
                .as_ref()
                .is_some_and(|s| s.pattern.len() == self.cursor);
        if !same {
            if self.following {
                // A prefix of the pattern: fewer entries than it has.
                self.leave_pattern();
            }
            let Some(s) = Structure::new(self.n, &self.rows, &self.cols) else {
                self.structure = None;
                return false;
            };
            self.keep(Arc::new(s));
            let s = self.structure.as_ref().expect("kept");
            for (&k, &v) in s.slot.iter().zip(&self.vals) {
                self.csc_vals[k as usize] += v;
            }
            // The values are in place: until the next `clear`, the pushes so far are the
            // pattern's (a second `factor` factorises the same matrix).
            self.rows.clear();
            self.cols.clear();
            self.following = true;
            self.cursor = s.pattern.len();
        }
        let s = self.structure.as_ref().expect("built above");
        let mat = SparseColMatRef::new(s.csc.as_ref(), &self.csc_vals);
        let stack = MemStack::new(&mut self.scratch);
        let ok = if !s.simplicial {
            let ok = s
                .symbolic
                .factorize_numeric_lu(&mut self.numeric, mat, Par::Seq, stack, Default::default())
                .is_ok();
            self.factored = if ok { Factored::Faer } else { Factored::No };
            ok
        } else if self.plan.valid && self.plan.refactor(&self.csc_vals) {
            self.factored = Factored::Plan;
            true
        } else {
            self.full_factorisations += 1;
            let (fwd, inv) = &mut self.row_perm;
            fwd.resize(self.n, 0);
            inv.resize(self.n, 0);
            let col_perm = s.symbolic.col_perm();
            let ok = factorize_simplicial_numeric_lu(
                fwd,
                inv,
                &mut self.simplicial,
                mat,
                col_perm,
                stack,
            )
            .is_ok();
            if ok {
                // (A failed one leaves the kept sequence, which is still a valid one to try.)
                self.plan
                    .build(&self.simplicial, fwd, inv, col_perm, s.csc.as_ref());
                self.factored = Factored::Plan;
            }
            ok
        };
        self.pivot_ratio = if ok { 1.0 } else { 0.0 };
        ok
    }

    /// x ← A⁻¹x (or A⁻ᵀx).
    pub fn solve(&mut self, x: &mut DVector<f64>, transpose: bool) {
        assert!(self.factored != Factored::No, "factorised before solving");
        if self.factored == Factored::Plan {
            self.plan.solve(x.as_mut_slice(), transpose);
        } else {
            let s = self.structure.as_ref().expect("factorised");
            let lu = LuRef::new_unchecked(&s.symbolic, &self.numeric);
            let m = faer::MatMut::from_column_major_slice_mut(x.as_mut_slice(), self.n, 1);
            let stack = MemStack::new(&mut self.scratch);
            if transpose {
                lu.solve_transpose_in_place_with_conj(Conj::No, m, Par::Seq, stack);
            } else {
                lu.solve_in_place_with_conj(Conj::No, m, Par::Seq, stack);
            }
        }
        // Over the slice: nalgebra's iterator took four times the instructions an entry.
        if !x.as_slice().iter().all(|v| v.is_finite()) {
            x.fill(f64::NAN);
        }
    }
}

/// The smallest fraction of the largest entry a refactorisation's pivot may be of the column it is
/// taken from (the entries at and below the diagonal of the partly eliminated matrix): threshold
/// partial pivoting, which bounds the growth of the factors' entries as partial pivoting does
/// (by 1 + 1/0.1 a step rather than 2), while the pivot sequence stays the one chosen for
/// earlier values.
const PIVOT_THRESHOLD: f64 = 0.1;

/// A fixed pivot sequence with the patterns of the factors it gives, for refactorising matrices of
/// one pattern as KLU's `klu_refactor` does (without its depth-first searches and pivot search):
/// P A Q = L U with faer's row permutation P of a full factorisation and its column ordering Q.
///
/// Rows of the factors are pivot positions (rows of P A Q). L is stored without its unit
/// diagonal, U's diagonal as reciprocals beside its strictly upper part. Each column's entries
/// are in faer's order, which for U is a topological order of the column's elimination (an entry
/// is eliminated only after those it depends on), so that a refactorisation of faer's matrix
/// repeats faer's operations in faer's order and gives its factors bit for bit; the solves repeat
/// faer's too. Indices are u32, halving their memory traffic.
#[derive(Debug, Clone, Default)]
struct Plan {
    /// Whether the rest describes a full factorisation of the current pattern.
    valid: bool,
    /// P: `row_fwd[k]` is the row of A pivoted at position k, `row_inv` its inverse.
    row_fwd: Vec<u32>,
    row_inv: Vec<u32>,
    /// Q: `col_fwd[j]` is the column of A eliminated j-th, `col_inv` its inverse.
    col_fwd: Vec<u32>,
    col_inv: Vec<u32>,
    /// Per compressed slot of A, the pivot position of its row.
    a_row: Vec<u32>,
    /// Per column of P A Q, the range of its compressed slots in A.
    a_range: Vec<(u32, u32)>,
    /// L's strictly lower part.
    l: Columns,
    /// U's strictly upper part.
    u: Columns,
    /// 1 / U's diagonal (faer's solves multiply by the reciprocal too).
    u_inv: Vec<f64>,
    /// A column being eliminated, dense over pivot positions; zero between columns.
    work: Vec<f64>,
    /// The permuted right-hand side of a solve.
    y: Vec<f64>,
}

impl Plan {
    /// Takes the pivot sequence, the factors' patterns and their values from faer's full
    /// factorisation `lu` (row permutation `row_fwd`/`row_inv`, column ordering `col`) of a
    /// matrix of pattern `csc`. Allocates only where the new factors outgrow the kept storage.
    fn build(
        &mut self,
        lu: &SimplicialLu<usize, f64>,
        row_fwd: &[usize],
        row_inv: &[usize],
        col: PermRef<'_, usize>,
        csc: SymbolicSparseColMatRef<'_, usize>,
    ) {
        let n = row_fwd.len();
        let to_u32 = |i: usize| i as u32;
        let (col_fwd, col_inv) = col.arrays();
        set(&mut self.row_fwd, row_fwd.iter().map(|&i| to_u32(i)));
        set(&mut self.row_inv, row_inv.iter().map(|&i| to_u32(i)));
        set(&mut self.col_fwd, col_fwd.iter().map(|&i| to_u32(i)));
        set(&mut self.col_inv, col_inv.iter().map(|&i| to_u32(i)));
        set(
            &mut self.a_row,
            csc.row_idx().iter().map(|&r| to_u32(row_inv[r])),
        );
        let col_ptr = csc.col_ptr();
        set(
            &mut self.a_range,
            col_fwd
                .iter()
                .map(|&c| (to_u32(col_ptr[c]), to_u32(col_ptr[c + 1]))),
        );
        // faer's L has its unit diagonal first in each column, its U the diagonal last.
        let l = lu.l_factor_unsorted();
        let u = lu.u_factor_unsorted();
        self.l.clear();
        self.u.clear();
        self.u_inv.clear();
        for j in 0..n {
            let (rows, vals) = (l.row_idx_of_col_raw(j), l.val_of_col(j));
            debug_assert_eq!(rows[0], j, "L's diagonal first");
            self.l.push(&rows[1..], &vals[1..]);
            let (rows, vals) = (u.row_idx_of_col_raw(j), u.val_of_col(j));
            let last = rows.len() - 1;
            debug_assert_eq!(rows[last], j, "U's diagonal last");
            self.u.push(&rows[..last], &vals[..last]);
            self.u_inv.push(1.0 / vals[last]);
        }
        self.work.clear();
        self.work.resize(n, 0.0);
        self.y.resize(n, 0.0);
        self.valid = true;
    }

    /// Refactorises the matrix of the kept pattern with compressed values `vals` over the kept
    /// pivot sequence: a left-looking LU over the kept patterns, no search and no allocation.
    /// False (the factors then unusable) if a pivot fails the [`PIVOT_THRESHOLD`] check or is
    /// zero, or an entry is not finite: the caller then factorises afresh.
    fn refactor(&mut self, vals: &[f64]) -> bool {
        let Self {
            a_row,
            a_range,
            l,
            u,
            u_inv,
            work: x,
            ..
        } = self;
        let mut finite = true;
        for (j, &(lo, hi)) in a_range.iter().enumerate() {
            let (lo, hi) = (lo as usize, hi as usize);
            // The column of A, summed into zeros as faer sums it.
            for (&r, &v) in a_row[lo..hi].iter().zip(&vals[lo..hi]) {
                x[r as usize] += v;
            }
            // U's column: each entry final when reached (topological order), then eliminated
            // with L's column below it.
            let us = u.range(j);
            for (&k, ukj_out) in u.row[us.clone()].iter().zip(&mut u.val[us]) {
                let k = k as usize;
                let ukj = x[k];
                x[k] = 0.0;
                finite &= ukj.is_finite();
                *ukj_out = ukj;
                for (&i, &lik) in l.col(k) {
                    x[i as usize] -= lik * ukj;
                }
            }
            // The pivot against the column it could have been chosen from.
            let ls = l.range(j);
            let pivot = x[j];
            x[j] = 0.0;
            let largest = l.row[ls.clone()]
                .iter()
                .fold(pivot.abs(), |m, &i| m.max(x[i as usize].abs()));
            let accepted =
                pivot != 0.0 && largest.is_finite() && pivot.abs() >= PIVOT_THRESHOLD * largest;
            if !(accepted && finite) {
                for &i in &l.row[ls] {
                    x[i as usize] = 0.0;
                }
                return false;
            }
            let inv = 1.0 / pivot;
            for (&i, lij) in l.row[ls.clone()].iter().zip(&mut l.val[ls]) {
                *lij = x[i as usize] * inv;
                x[i as usize] = 0.0;
            }
            u_inv[j] = inv;
        }
        true
    }

    /// x ← A⁻¹x (or A⁻ᵀx) with the factors, repeating faer's simplicial solves: P, L, U and Q
    /// (Qᵀ, Uᵀ, Lᵀ and Pᵀ) in turn.
    fn solve(&mut self, x: &mut [f64], transpose: bool) {
        let Self {
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            l,
            u,
            u_inv,
            y,
            ..
        } = self;
        let n = y.len();
        if !transpose {
            for (yk, &r) in y.iter_mut().zip(row_fwd.iter()) {
                *yk = x[r as usize];
            }
            for j in 0..n {
                let yj = y[j];
                for (&i, &l) in l.col(j) {
                    y[i as usize] -= l * yj;
                }
            }
            for j in (0..n).rev() {
                let yj = y[j] * u_inv[j];
                y[j] = yj;
                for (&i, &u) in u.col(j).rev() {
                    y[i as usize] -= u * yj;
                }
            }
            for (xi, &k) in x.iter_mut().zip(col_inv.iter()) {
                *xi = y[k as usize];
            }
        } else {
            for (yk, &c) in y.iter_mut().zip(col_fwd.iter()) {
                *yk = x[c as usize];
            }
            for j in 0..n {
                let mut acc = 0.0;
                for (&i, &u) in u.col(j) {
                    acc += u * y[i as usize];
                }
                y[j] = (y[j] - acc) * u_inv[j];
            }
            for j in (0..n).rev() {
                let mut acc = 0.0;
                for (&i, &l) in l.col(j).rev() {
                    acc += l * y[i as usize];
                }
                y[j] -= acc;
            }
            for (xi, &k) in x.iter_mut().zip(row_inv.iter()) {
                *xi = y[k as usize];
            }
        }
    }
}

/// A factor's strictly triangular part by columns, compressed: column j's rows (u32 pivot
/// positions) and values at `ptr[j]..ptr[j + 1]`.
#[derive(Debug, Clone, Default)]
struct Columns {
    ptr: Vec<u32>,
    row: Vec<u32>,
    val: Vec<f64>,
}

impl Columns {
    /// No columns, in the kept storage.
    fn clear(&mut self) {
        self.ptr.clear();
        self.ptr.push(0);
        self.row.clear();
        self.val.clear();
    }

    /// Appends a column of entries at `rows` with `vals`.
    fn push(&mut self, rows: &[usize], vals: &[f64]) {
        self.row.extend(rows.iter().map(|&i| i as u32));
        self.val.extend_from_slice(vals);
        self.ptr.push(self.row.len() as u32);
    }

    /// The slots of column j.
    fn range(&self, j: usize) -> std::ops::Range<usize> {
        self.ptr[j] as usize..self.ptr[j + 1] as usize
    }

    /// Column j's (row, value) pairs, in storage order.
    fn col(
        &self,
        j: usize,
    ) -> std::iter::Zip<std::slice::Iter<'_, u32>, std::slice::Iter<'_, f64>> {
        let r = self.range(j);
        self.row[r.clone()].iter().zip(&self.val[r])
    }
}

/// Sets `v` to the items of `it`, in its kept storage.
fn set<T>(v: &mut Vec<T>, it: impl Iterator<Item = T>) {
    v.clear();
    v.extend(it);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A regular 5 × 5 pattern with off-diagonal entries on both sides (row, column, value).
    const ENTRIES: [(usize, usize, f64); 9] = [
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

    #[test]
    fn sparse_and_transposed_solves_and_pattern_reuse() {
        let n = 5;
        let entries = ENTRIES;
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

    /// Entries summed into the kept pattern as they are pushed give the factors a fresh structure
    /// gives, bit for bit: the same pattern again, one that leaves it half-way (an entry moved),
    /// one that stops short of it (a prefix), a clone taken while following it, and a second
    /// factorisation without new entries.
    #[test]
    fn entries_summed_into_the_kept_pattern_match_a_fresh_structure() {
        // With a repeated entry, which sums into its slot.
        let mut base = ENTRIES.to_vec();
        base.push((1, 1, 0.125));
        let solved = |lu: &mut SparseLu| {
            assert!(lu.factor());
            let mut x = DVector::from_vec(vec![1.0, -2.0, 3.0, 0.5, 4.0]);
            lu.solve(&mut x, false);
            let mut y = DVector::from_vec(vec![0.3, 2.0, -1.0, 0.25, 1.0]);
            lu.solve(&mut y, true);
            x.iter()
                .chain(y.iter())
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        };
        let fresh = |entries: &[(usize, usize, f64)]| {
            let mut lu = SparseLu::new(5);
            for &(r, c, v) in entries {
                lu.push(r, c, v);
            }
            solved(&mut lu)
        };
        let scaled: Vec<_> = base
            .iter()
            .map(|&(r, c, v)| (r, c, v * 1.7 - 0.1))
            .collect();
        let mut moved = scaled.clone();
        moved[6] = (4, 1, -1.0);
        let prefix = &scaled[..8];
        let mut lu = SparseLu::new(5);
        for entries in [&base[..], &scaled, &moved, &scaled, prefix, &scaled] {
            lu.clear();
            for &(r, c, v) in entries {
                lu.push(r, c, v);
            }
            let copy = lu.clone();
            assert_eq!(solved(&mut lu), fresh(entries), "{entries:?}");
            assert_eq!(solved(&mut lu), fresh(entries), "factorised again");
            assert_eq!(solved(&mut { copy }), fresh(entries), "a clone");
        }
        // The same through `factor_with`, whose first filling keeps no values.
        let mut lu = SparseLu::new(5);
        for entries in [&base[..], &scaled, &moved, &scaled, prefix, &scaled] {
            let fill = |lu: &mut SparseLu| {
                for &(r, c, v) in entries {
                    lu.push(r, c, v);
                }
            };
            assert!(lu.factor_with(fill));
            let copy = lu.clone();
            assert_eq!(solved(&mut lu), fresh(entries), "{entries:?}");
            assert_eq!(solved(&mut { copy }), fresh(entries), "a clone");
        }
    }

    /// An LU started from another's pattern factorises entries that follow it without a
    /// symbolic analysis of its own (the structure stays the shared one) and gives the factors a
    /// fresh one gives, bit for bit; one of another size does not take it, and another pattern
    /// is analysed afresh.
    #[test]
    fn an_adopted_pattern_is_reused_and_gives_the_same_factors() {
        let entries = [
            (0, 0, 4.0),
            (1, 1, 3.0),
            (2, 2, 2.0),
            (0, 2, 1.0),
            (2, 0, -1.5),
        ];
        let solve = |lu: &mut SparseLu, scale: f64| {
            lu.clear();
            for &(r, c, v) in &entries {
                lu.push(r, c, v * scale);
            }
            assert!(lu.factor());
            let mut x = DVector::from_vec(vec![1.0, -2.0, 3.0]);
            lu.solve(&mut x, true);
            x.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        };
        let mut first = SparseLu::new(3);
        solve(&mut first, 1.0);
        let pattern = first.pattern().unwrap();
        let mut adopted = SparseLu::new(3);
        adopted.adopt(&pattern);
        assert_eq!(solve(&mut adopted, 0.7), solve(&mut SparseLu::new(3), 0.7));
        assert!(Arc::ptr_eq(&adopted.pattern().unwrap().0, &pattern.0));
        let mut other_size = SparseLu::new(4);
        other_size.adopt(&pattern);
        assert!(other_size.pattern().is_none());
        adopted.clear();
        adopted.push(0, 0, 1.0);
        adopted.push(1, 1, 1.0);
        adopted.push(2, 2, 1.0);
        assert!(adopted.factor());
        assert!(!Arc::ptr_eq(&adopted.pattern().unwrap().0, &pattern.0));
    }

    /// Duplicates add up, a new pattern rebuilds the structure (the triplets in another order
    /// too), and a singular matrix or an index out of range is refused, not a panic.
    #[test]
    fn duplicates_pattern_changes_and_refusals() {
        let mut lu = SparseLu::new(3);
        let solve = |lu: &mut SparseLu, entries: &[(usize, usize, f64)]| {
            lu.clear();
            for &(r, c, v) in entries {
                lu.push(r, c, v);
            }
            if !lu.factor() {
                return None;
            }
            let mut x = DVector::from_vec(vec![1.0, 2.0, 3.0]);
            lu.solve(&mut x, false);
            Some(x)
        };
        // diag(2, 4, 8) with the middle entry given as 1 + 3.
        let x = solve(
            &mut lu,
            &[(0, 0, 2.0), (1, 1, 1.0), (2, 2, 8.0), (1, 1, 3.0)],
        )
        .unwrap();
        assert!((x - DVector::from_vec(vec![0.5, 0.5, 0.375])).amax() < 1e-15);
        // Another pattern, pushed column-last first: [[1, 0, 1], [0, 2, 0], [0, 0, 4]].
        let x = solve(
            &mut lu,
            &[(2, 2, 4.0), (0, 2, 1.0), (1, 1, 2.0), (0, 0, 1.0)],
        )
        .unwrap();
        assert!((x - DVector::from_vec(vec![0.25, 1.0, 0.75])).amax() < 1e-15);
        // Singular (a zero column), then out of range.
        assert!(solve(&mut lu, &[(0, 0, 1.0), (1, 1, 1.0), (2, 1, 1.0)]).is_none());
        assert_eq!(lu.pivot_ratio, 0.0);
        assert!(solve(&mut lu, &[(0, 0, 1.0), (1, 1, 1.0), (3, 2, 1.0)]).is_none());
        // And back to a valid matrix.
        assert!(solve(&mut lu, &[(0, 0, 2.0), (1, 1, 4.0), (2, 2, 8.0)]).is_some());
    }
}

#[cfg(test)]
mod refactor_tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A deterministic stream of numbers in [-1, 1) (xorshift).
    struct Numbers(u64);

    impl Numbers {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// The off-diagonal positions of a random n × n pattern (about `per_col` a column), with the
    /// diagonal added by the callers.
    fn random_pattern(n: usize, per_col: usize, numbers: &mut Numbers) -> Vec<(usize, usize)> {
        let mut pattern = vec![];
        for c in 0..n {
            for _ in 0..per_col {
                let r = ((numbers.next() + 1.0) * 0.5 * n as f64) as usize % n;
                if r != c {
                    pattern.push((r, c));
                }
            }
        }
        pattern
    }

    /// Pushes the diagonal `diag` and the off-diagonal `values` at `pattern`, and factorises.
    fn factor(lu: &mut SparseLu, pattern: &[(usize, usize)], diag: &[f64], values: &[f64]) -> bool {
        lu.clear();
        for (c, &d) in diag.iter().enumerate() {
            lu.push(c, c, d);
        }
        for (&(r, c), &v) in pattern.iter().zip(values) {
            lu.push(r, c, v);
        }
        lu.factor()
    }

    fn dense(n: usize, pattern: &[(usize, usize)], diag: &[f64], values: &[f64]) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(n, n);
        for (c, &d) in diag.iter().enumerate() {
            a[(c, c)] += d;
        }
        for (&(r, c), &v) in pattern.iter().zip(values) {
            a[(r, c)] += v;
        }
        a
    }

    /// A⁻¹b and A⁻ᵀb by `lu`.
    fn solutions(lu: &mut SparseLu, b: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let (mut x, mut y) = (b.clone(), b.clone());
        lu.solve(&mut x, false);
        lu.solve(&mut y, true);
        (x, y)
    }

    /// Matrices of one random pattern with values that change from one to the next (not
    /// diagonally dominant: faer's pivots are off the diagonal too) are refactorised over the
    /// first one's pivot sequence, and their solutions and transposed solutions are a fresh
    /// factorisation's to rounding, and solve the systems.
    #[test]
    fn refactorisations_of_changing_values_solve_as_a_fresh_factorisation() {
        let n = 120;
        let mut numbers = Numbers(0x2545_f491_4f6c_dd1d);
        let pattern = random_pattern(n, 4, &mut numbers);
        let diag0: Vec<f64> = (0..n).map(|_| numbers.next()).collect();
        let vals0: Vec<f64> = pattern.iter().map(|_| numbers.next()).collect();
        let ddiag: Vec<f64> = (0..n).map(|_| numbers.next()).collect();
        let dvals: Vec<f64> = pattern.iter().map(|_| numbers.next()).collect();
        let b = DVector::from_fn(n, |_, _| numbers.next());
        let mut lu = SparseLu::new(n);
        let mut refactored = 0;
        for step in 0..20 {
            let t = 0.01 * step as f64;
            let diag: Vec<f64> = diag0.iter().zip(&ddiag).map(|(a, d)| a + t * d).collect();
            let vals: Vec<f64> = vals0.iter().zip(&dvals).map(|(a, d)| a + t * d).collect();
            let full_before = lu.full_factorisations;
            assert!(factor(&mut lu, &pattern, &diag, &vals));
            assert!(lu.structure.as_ref().unwrap().simplicial);
            refactored += usize::from(lu.full_factorisations == full_before);
            let (x, y) = solutions(&mut lu, &b);
            let mut fresh = SparseLu::new(n);
            assert!(factor(&mut fresh, &pattern, &diag, &vals));
            let (fx, fy) = solutions(&mut fresh, &b);
            let scale = fx.amax().max(fy.amax());
            assert!((&x - &fx).amax() <= 1e-12 * scale, "step {step}");
            assert!((&y - &fy).amax() <= 1e-12 * scale, "step {step}");
            let a = dense(n, &pattern, &diag, &vals);
            assert!((&a * &x - &b).amax() <= 1e-11 * scale * a.amax());
            assert!((a.transpose() * &y - &b).amax() <= 1e-11 * scale * a.amax());
        }
        // Only the first factorisation (and any whose kept pivot failed the check) was full.
        assert!(refactored >= 15, "{refactored} of 20 refactorised");
    }

    /// With columns diagonally dominant faer pivots on the diagonal whatever the values, so a
    /// refactorisation of new values takes faer's pivots: its solves then give faer's own
    /// factorisation's and solves' results bit for bit.
    #[test]
    fn refactorisation_with_faers_pivots_repeats_faer_bit_for_bit() {
        let n = 80;
        let mut numbers = Numbers(0x9e37_79b9_7f4a_7c15);
        let pattern = random_pattern(n, 3, &mut numbers);
        let mut lu = SparseLu::new(n);
        for round in 0..3 {
            let vals: Vec<f64> = pattern.iter().map(|_| numbers.next()).collect();
            let diag: Vec<f64> = (0..n).map(|_| 20.0 + numbers.next()).collect();
            assert!(factor(&mut lu, &pattern, &diag, &vals));
            assert_eq!(lu.full_factorisations, 1, "round {round} refactorised");
            let b = DVector::from_fn(n, |_, _| numbers.next());
            let (x, y) = solutions(&mut lu, &b);
            // faer itself on the same compressed matrix.
            let s = lu.structure.as_ref().unwrap();
            let mat = SparseColMatRef::new(s.csc.as_ref(), &lu.csc_vals);
            let symbolic = factorize_symbolic_lu(s.csc.as_ref(), Default::default()).unwrap();
            let mut numeric = NumericLu::new();
            let mut mem = MemBuffer::new(StackReq::any_of(&[
                symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
                symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
            ]));
            let faer_lu = symbolic
                .factorize_numeric_lu(
                    &mut numeric,
                    mat,
                    Par::Seq,
                    MemStack::new(&mut mem),
                    Default::default(),
                )
                .unwrap();
            let (mut fx, mut fy) = (b.clone(), b.clone());
            let m = faer::MatMut::from_column_major_slice_mut(fx.as_mut_slice(), n, 1);
            faer_lu.solve_in_place_with_conj(Conj::No, m, Par::Seq, MemStack::new(&mut mem));
            let m = faer::MatMut::from_column_major_slice_mut(fy.as_mut_slice(), n, 1);
            faer_lu.solve_transpose_in_place_with_conj(
                Conj::No,
                m,
                Par::Seq,
                MemStack::new(&mut mem),
            );
            let bits = |v: &DVector<f64>| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&x), bits(&fx), "round {round}");
            assert_eq!(bits(&y), bits(&fy), "round {round}");
        }
    }

    /// The first matrix pivots on its diagonal (dominant); the second has the same pattern with
    /// its diagonal tiny, then zero, and a cyclic permutation's entries of 1: the kept pivots
    /// fail the check, faer factorises afresh with new pivots, and the solutions are right.
    /// A non-finite entry falls back too (and gives a non-finite solution, as faer's), and the
    /// next matrix is factorised correctly.
    #[test]
    fn a_kept_pivot_that_becomes_too_small_falls_back_to_a_full_factorisation() {
        let n = 6;
        let full: Vec<(usize, usize)> = (0..n)
            .flat_map(|c| (0..n).filter(move |&r| r != c).map(move |r| (r, c)))
            .collect();
        let b = DVector::from_fn(n, |i, _| 1.0 + i as f64);
        let mut lu = SparseLu::new(n);
        let dominant = vec![10.0; n];
        let ones = vec![0.5; full.len()];
        assert!(factor(&mut lu, &full, &dominant, &ones));
        assert!(factor(&mut lu, &full, &dominant, &ones));
        assert_eq!(lu.full_factorisations, 1, "the same matrix refactorised");
        let cyclic: Vec<f64> = full
            .iter()
            .map(|&(r, c)| if r == (c + 1) % n { 1.0 } else { 1e-3 })
            .collect();
        for (k, small) in [1e-9, 0.0].into_iter().enumerate() {
            let diag = vec![small; n];
            assert!(factor(&mut lu, &full, &dominant, &ones));
            let before = lu.full_factorisations;
            assert!(factor(&mut lu, &full, &diag, &cyclic));
            assert_eq!(
                lu.full_factorisations,
                before + 1,
                "diagonal {small}: no fallback"
            );
            assert_eq!(lu.pivot_ratio, 1.0);
            let (x, y) = solutions(&mut lu, &b);
            let a = dense(n, &full, &diag, &cyclic);
            assert!((&a * &x - &b).amax() < 1e-12, "{k}");
            assert!((a.transpose() * &y - &b).amax() < 1e-12, "{k}");
            // The new pivot sequence is kept: the same matrix is now refactorised.
            assert!(factor(&mut lu, &full, &diag, &cyclic));
            assert_eq!(lu.full_factorisations, before + 1);
        }
        let mut nan = ones.clone();
        nan[3] = f64::NAN;
        let before = lu.full_factorisations;
        lu.clear();
        factor(&mut lu, &full, &dominant, &nan);
        assert_eq!(lu.full_factorisations, before + 1, "a NaN refactorised");
        let (x, _) = solutions(&mut lu, &b);
        assert!(x.iter().all(|v| v.is_nan()));
        assert!(factor(&mut lu, &full, &dominant, &ones));
        let (x, _) = solutions(&mut lu, &b);
        let a = dense(n, &full, &dominant, &ones);
        assert!((&a * &x - &b).amax() < 1e-12);
    }

    /// A clone and an LU that adopts a pattern have no pivot sequence yet (it was chosen for
    /// another's values): each first factorises fully, then refactorises, and solves right.
    #[test]
    fn clones_and_adopted_patterns_factorise_fully_first_then_refactorise() {
        let n = 50;
        let mut numbers = Numbers(0x1234_5678_9abc_def1);
        let pattern = random_pattern(n, 3, &mut numbers);
        let diag: Vec<f64> = (0..n).map(|_| 3.0 + numbers.next()).collect();
        let vals: Vec<f64> = pattern.iter().map(|_| numbers.next()).collect();
        let b = DVector::from_fn(n, |_, _| numbers.next());
        let a = dense(n, &pattern, &diag, &vals);
        let mut lu = SparseLu::new(n);
        assert!(factor(&mut lu, &pattern, &diag, &vals));
        let mut copy = lu.clone();
        let mut adopted = SparseLu::new(n);
        adopted.adopt(&lu.pattern().unwrap());
        for other in [&mut copy, &mut adopted] {
            for round in 0..2 {
                assert!(factor(other, &pattern, &diag, &vals));
                assert_eq!(other.full_factorisations, 1, "round {round}");
                let (x, y) = solutions(other, &b);
                assert!((&a * &x - &b).amax() < 1e-12);
                assert!((a.transpose() * &y - &b).amax() < 1e-12);
            }
        }
    }
}
