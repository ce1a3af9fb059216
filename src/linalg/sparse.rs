//! faer's sparse LU behind a triplet interface, with the symbolic factorisation (column ordering
//! and elimination structure) computed once and reused while the sparsity pattern is unchanged,
//! as it is from one sample to the next.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Par};
use nalgebra::DVector;
use std::sync::Arc;

/// A sparse LU (faer) of a square matrix given as triplets: [`SparseLu::clear`], then
/// [`SparseLu::push`] every entry, then factorise and solve.
///
/// Everything that depends only on the pattern is made once and kept while the pattern stays:
/// the compressed-column structure, where each triplet lands in it, the symbolic factorisation,
/// the numeric factors' storage and the scratch memory. A factorisation then runs faer's numeric
/// LU on values summed into place; nothing is allocated (at thousands of unknowns the
/// allocations, copies and clears of building all that afresh were a fifth of a sample).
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
    numeric: NumericLu<usize, f64>,
    /// Whether `numeric` holds the factors of the last factorisation.
    factored: bool,
    /// Scratch for the factorisation and the solves (sized for both).
    scratch: MemBuffer,
    /// 1 after a successful factorisation, 0 after a failed one.
    pub pivot_ratio: f64,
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
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLu")
            .field("n", &self.n)
            .field("entries", &self.vals.len())
            .field("factored", &self.factored)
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
        Some(Self {
            pattern: rows
                .iter()
                .zip(cols)
                .map(|(&r, &c)| (r as u32, c as u32))
                .collect(),
            csc,
            slot,
            symbolic,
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
            factored: false,
            scratch: MemBuffer::new(StackReq::EMPTY),
            pivot_ratio: 0.0,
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
        self.factored = false;
        self.pivot_ratio = 0.0;
        self.clear();
    }

    /// Keeps `s` as the pattern's structure, with values and scratch sized for it.
    fn keep(&mut self, s: Arc<Structure>) {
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
    pub fn factor(&mut self) -> bool {
        self.factored = false;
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
        let ok = s
            .symbolic
            .factorize_numeric_lu(&mut self.numeric, mat, Par::Seq, stack, Default::default())
            .is_ok();
        self.factored = ok;
        self.pivot_ratio = if ok { 1.0 } else { 0.0 };
        ok
    }

    /// x ← A⁻¹x (or A⁻ᵀx).
    pub fn solve(&mut self, x: &mut DVector<f64>, transpose: bool) {
        assert!(self.factored, "factorised before solving");
        let s = self.structure.as_ref().expect("factorised");
        let lu = LuRef::new_unchecked(&s.symbolic, &self.numeric);
        let m = faer::MatMut::from_column_major_slice_mut(x.as_mut_slice(), self.n, 1);
        let stack = MemStack::new(&mut self.scratch);
        if transpose {
            lu.solve_transpose_in_place_with_conj(Conj::No, m, Par::Seq, stack);
        } else {
            lu.solve_in_place_with_conj(Conj::No, m, Par::Seq, stack);
        }
        // Over the slice: nalgebra's iterator took four times the instructions an entry.
        if !x.as_slice().iter().all(|v| v.is_finite()) {
            x.fill(f64::NAN);
        }
    }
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
