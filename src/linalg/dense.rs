//! Small dense LU with partial pivoting, in place and without allocation after construction.
//!
//! The hot loop solves with φ_q (velocities, accelerations) and with φ_qᵀ (multipliers) at every
//! sample: one factorisation serves both through [`Lu::solve`] and [`Lu::solve_transpose`].
//! nalgebra's LU consumes its matrix and has no transposed solve, hence this helper. The matrix is
//! stored column-major, so the elimination runs over contiguous columns.

use crate::constraints::Jacobian;
use nalgebra::{DMatrix, DVector};

/// Calls `kernel(n, args…)` with `n` a literal for the small sizes of the hot loop (a planar
/// mechanism's φ_q is 3 per moving link), so that each kernel is compiled for its size: the loop
/// bounds are constants, the bounds checks fold away and the short inner loops unroll (callgrind,
/// n = 9: about 3.0k instructions a factorisation and 0.35k a solve, against 4.8k and 1.4k for the
/// earlier size-generic iterator loops). Every size runs the same arithmetic in the same order, so
/// the results do not depend on the dispatch.
macro_rules! with_size {
    ($n:expr, $kernel:ident($($arg:expr),*)) => {
        match $n {
            1 => $kernel(1, $($arg),*),
            2 => $kernel(2, $($arg),*),
            3 => $kernel(3, $($arg),*),
            4 => $kernel(4, $($arg),*),
            5 => $kernel(5, $($arg),*),
            6 => $kernel(6, $($arg),*),
            7 => $kernel(7, $($arg),*),
            8 => $kernel(8, $($arg),*),
            9 => $kernel(9, $($arg),*),
            10 => $kernel(10, $($arg),*),
            11 => $kernel(11, $($arg),*),
            12 => $kernel(12, $($arg),*),
            n => $kernel(n, $($arg),*),
        }
    };
}

/// `for $k in 0..$n $body`, written out as one block per k with k a literal when n ≤ 12, so that
/// inside a kernel inlined with a literal n (see [`with_size!`]) every inner loop `k + 1..n` of
/// the elimination has constant bounds too and unrolls: callgrind showed the short
/// variable-length loops' counters and vector prologues (`range.rs`) at a third of the
/// factorisation's instructions, and n = 9 went from 3.1k to 1.9k instructions a factorisation.
/// The same steps in the same order as the loop, so the same results bit for bit; larger n take
/// the loop. The transposed solves' dot products unroll the same way (their lengths vary with
/// the row: callgrind, the targets' slider-crank, about 175 instructions a sample); the plain
/// solve's did not gain.
macro_rules! unroll {
    (for $k:ident in 0..$n:expr => $body:block) => {{
        let n: usize = $n;
        if n <= 12 {
            unroll!(@each $k n $body; 0 1 2 3 4 5 6 7 8 9 10 11);
        } else {
            for $k in 0..n $body
        }
    }};
    (@each $k:ident $n:ident $body:block; $($i:literal)*) => {
        $(
            if $i < $n {
                let $k: usize = $i;
                $body
            }
        )*
    };
}

/// What a solve kernel reads (factors, row permutation, row and column scales) and its scratch.
type KernelParts<'a> = (&'a [f64], &'a [usize], &'a [f64], &'a [f64], &'a mut [f64]);

/// Right-hand sides that [`Lu::solve_transpose_many`] takes through the factors together (a pair:
/// one SSE2 register).
const LANES: usize = 2;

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
    /// Scratch of [`Lu::solve_transpose_many`]: entry i of each right-hand side of a block (sized
    /// at its first use).
    lanes: Vec<[f64; LANES]>,
    /// Where [`Lu::factor_jacobian`] puts each entry of the last Jacobian pattern it saw.
    scatter: Scatter,
}

/// The storage offset `c·n + r` of each entry of a compressed-row pattern (`row_ptr`, `col`),
/// kept with the pattern it was made for: φ_q has the same pattern at every sample, so that the
/// scatter of its values is one indexed add an entry, without the walk of the rows and the
/// offset arithmetic (callgrind, the targets' slider-crank, n = 9 and 39 entries: 0.67k
/// instructions a factorisation for the row-by-row scatter, 0.62k with the offsets and the test
/// of the pattern).
///
/// One vector, `row_ptr` (n + 1 entries), then `col`, then the offsets (as many as `col`): three
/// would make [`Lu`] too large a variant of [`crate::linalg::Factorization`] beside its boxed
/// ones.
#[derive(Debug, Clone, Default)]
struct Scatter(Vec<usize>);

impl Scatter {
    /// The offsets of `jac`'s entries in an n × n storage, remade unless they are for its pattern
    /// already (an equality test of the index arrays, which allocates nothing).
    fn fit(&mut self, n: usize, jac: &Jacobian) -> &[usize] {
        let (rows, nnz) = (jac.row_ptr.len(), jac.col.len());
        let kept = self.0.len() == rows + 2 * nnz
            && self.0[..rows] == jac.row_ptr[..]
            && self.0[rows..rows + nnz] == jac.col[..];
        if !kept {
            self.0.clear();
            // Its final length at once (extended three times, it grew twice).
            self.0.reserve_exact(rows + 2 * nnz);
            self.0.extend_from_slice(&jac.row_ptr);
            self.0.extend_from_slice(&jac.col);
            for (r, bounds) in jac.row_ptr[..=n].windows(2).enumerate() {
                for &c in &jac.col[bounds[0]..bounds[1]] {
                    assert!(c < n, "a column of the LU's size");
                    self.0.push(c * n + r);
                }
            }
        }
        &self.0[rows + nnz..]
    }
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
            lanes: Vec::new(),
            scatter: Scatter::default(),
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

    /// Factorises the square sparse `jac` (φ_q): its entries are added straight into the zeroed
    /// storage at offsets kept for its pattern (`Scatter`) rather than through
    /// [`Jacobian::to_dense`], whose general loop cost a third as much as the factorisation
    /// itself. Repeated entries add in the rows' order, as `to_dense` adds them, so the same
    /// matrix; then [`Self::factor_in_place`].
    pub fn factor_jacobian(&mut self, jac: &Jacobian) -> bool {
        let n = self.dim();
        assert_eq!(
            (jac.nrows(), jac.ncols),
            (n, n),
            "a square φ_q of the LU's size"
        );
        let at = self.scatter.fit(n, jac);
        let a = &mut self.lu.as_mut_slice()[..n * n];
        a.fill(0.0);
        for (&at, &v) in at.iter().zip(&jac.val) {
            a[at] += v;
        }
        self.factor_in_place()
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
        let (a, perm) = (self.lu.as_mut_slice(), &mut self.perm);
        let (rs, cs) = (&mut self.row_scale, &mut self.col_scale);
        let ratio = with_size!(n, factor_kernel(a, perm, rs, cs));
        self.pivot_ratio = ratio.unwrap_or(0.0);
        ratio.is_some()
    }

    /// The factors, the permutation, the scales and the scratch, borrowed apart for a kernel.
    #[inline(always)]
    fn parts(&mut self) -> KernelParts<'_> {
        (
            self.lu.as_slice(),
            &self.perm,
            &self.row_scale,
            &self.col_scale,
            &mut self.tmp,
        )
    }

    /// Solves A x = b in place.
    pub fn solve(&mut self, b: &mut DVector<f64>) {
        let n = self.dim();
        let (a, perm, rs, cs, tmp) = self.parts();
        with_size!(n, solve_kernel(a, perm, rs, cs, tmp, b.as_mut_slice()));
    }

    /// Solves A xᵢ = bᵢ in place for several right-hand sides stored one after another in `b`
    /// (n entries each): the same arithmetic as [`Self::solve`] on each, so the same results, with
    /// one size dispatch for all (the warm start solves a load row per friction load component).
    pub fn solve_many(&mut self, b: &mut [f64]) {
        let n = self.dim();
        if n == 0 {
            return;
        }
        assert_eq!(b.len() % n, 0, "whole right-hand sides of {n} entries");
        let (a, perm, rs, cs, tmp) = self.parts();
        with_size!(n, solve_many_kernel(a, perm, rs, cs, tmp, b));
    }

    /// Solves Aᵀ x = b in place.
    pub fn solve_transpose(&mut self, b: &mut DVector<f64>) {
        let n = self.dim();
        let (a, perm, rs, cs, tmp) = self.parts();
        with_size!(
            n,
            solve_transpose_kernel(a, perm, rs, cs, tmp, b.as_mut_slice())
        );
    }

    /// Solves Aᵀ xᵢ = bᵢ in place for several right-hand sides stored one after another in `b`
    /// (n entries each), a pair at a time in one pass over the factors: each factor entry is
    /// loaded once for the pair and their sums run side by side in one SSE2 register (callgrind,
    /// n = 9 and four right-hand sides: 1.17k instructions against 1.44k for four
    /// [`Self::solve_transpose`]; four lanes at a time ran out of registers, 1.48k). Each
    /// right-hand side sees the arithmetic of [`Self::solve_transpose`] in its order, so the
    /// results are the same bit for bit.
    pub fn solve_transpose_many(&mut self, b: &mut [f64]) {
        let n = self.dim();
        if n == 0 {
            return;
        }
        assert_eq!(b.len() % n, 0, "whole right-hand sides of {n} entries");
        if self.lanes.len() != n {
            self.lanes = vec![[0.0; LANES]; n];
        }
        let (a, perm, rs, cs) = (
            self.lu.as_slice(),
            &self.perm,
            &self.row_scale,
            &self.col_scale,
        );
        for block in b.chunks_mut(LANES * n) {
            let lanes = &mut self.lanes;
            with_size!(
                n,
                solve_transpose_lanes_kernel(a, perm, rs, cs, lanes, block)
            );
        }
    }
}

/// Equilibrates the column-major n × n `a` (rows, then columns, to unit max-norm; the scales into
/// `rs` and `cs`) and factorises it in place, P·R·A·C = L·U with partial pivoting (the row order in
/// `perm`). Some(smallest / largest |pivot|), None for an exactly singular (or non-finite) matrix.
/// U is stored as D U′ with U′'s unit diagonal replaced by D⁻¹ (see [`solve_kernel`]).
///
/// Max-norms by plain comparisons (no NaN care needed: a NaN fails the pivot test).
#[inline(always)]
fn factor_kernel(
    n: usize,
    a: &mut [f64],
    perm: &mut [usize],
    rs: &mut [f64],
    cs: &mut [f64],
) -> Option<f64> {
    let a = &mut a[..n * n];
    let (perm, rs, cs) = (&mut perm[..n], &mut rs[..n], &mut cs[..n]);
    rs.fill(0.0);
    for j in 0..n {
        for i in 0..n {
            let v = a[j * n + i].abs();
            rs[i] = if v > rs[i] { v } else { rs[i] };
        }
    }
    for m in rs.iter_mut() {
        *m = if *m > 0.0 { 1.0 / *m } else { 1.0 };
    }
    for j in 0..n {
        // The column's max-norm in two running maxima, of the even and of the odd rows, so
        // that the pair of entries a register holds is compared at once (callgrind, n = 9: the
        // single running maximum made a chain of scalar comparisons, 63 instructions a column
        // against 45). The same value: a maximum of non-negative numbers does not depend on
        // the order they are compared in, and NaN, which the comparison skips, is skipped in
        // either lane.
        let mut m = [0.0f64; 2];
        for i in 0..n {
            let v = a[j * n + i] * rs[i];
            a[j * n + i] = v;
            let x = v.abs();
            let l = &mut m[i % 2];
            *l = if x > *l { x } else { *l };
        }
        let m = if m[1] > m[0] { m[1] } else { m[0] };
        let c = if m > 0.0 { 1.0 / m } else { 1.0 };
        cs[j] = c;
        for i in 0..n {
            a[j * n + i] *= c;
        }
    }
    for (k, p) in perm.iter_mut().enumerate() {
        *p = k;
    }
    let (mut pmin, mut pmax) = (f64::INFINITY, 0.0f64);
    unroll!(for k in 0..n => {
        // Pivot: the largest entry of column k at or below the diagonal.
        let (mut piv, mut best) = (k, a[k * n + k].abs());
        for i in k + 1..n {
            let v = a[k * n + i].abs();
            if v > best {
                piv = i;
                best = v;
            }
        }
        if best.is_nan() || best == 0.0 || best == f64::INFINITY {
            return None;
        }
        pmin = pmin.min(best);
        pmax = pmax.max(best);
        if piv != k {
            for j in 0..n {
                a.swap(j * n + k, j * n + piv);
            }
            perm.swap(k, piv);
        }
        // Multipliers in column k, then update the trailing columns (contiguous axpys).
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            a[k * n + i] *= inv;
        }
        for j in k + 1..n {
            let akj = a[j * n + k];
            if akj != 0.0 {
                for i in k + 1..n {
                    a[j * n + i] -= a[k * n + i] * akj;
                }
            }
        }
        // Row k of U, used: kept as D U′ (see the solves), U′'s row k over the pivot's inverse
        // on the diagonal.
        for j in k + 1..n {
            a[j * n + k] *= inv;
        }
        a[k * n + k] = inv;
    });
    Some(pmin / pmax)
}

/// b ← A⁻¹b with the factors of [`factor_kernel`]: L U = P R A C, so (R A C) y = R b, x = C y.
///
/// U is kept as D U′, U′ unit upper triangular and D's inverse on the diagonal (the pivots'
/// inverses, which the elimination computes anyway): the substitutions, here and in the
/// transposed solves, then scale by D⁻¹ apart from their chains and never wait in them for a
/// division or a scaling. Each unknown waits for the one before, and a division (about 14
/// cycles) was the slowest link of that chain. On the targets' slider-crank, with the same
/// instructions, multiplying by the inverse in the chain took 5 % less time a sample than
/// dividing (`examples/time_samples`: 1.85 → 1.75 µs on its regular samples), taking the
/// scaling out of it 2 % more (1.955 → 1.917 µs the whole run); the results differ within
/// rounding.
#[inline(always)]
fn solve_kernel(
    n: usize,
    a: &[f64],
    perm: &[usize],
    rs: &[f64],
    cs: &[f64],
    tmp: &mut [f64],
    b: &mut [f64],
) {
    let a = &a[..n * n];
    let (perm, rs, cs, tmp, b) = (&perm[..n], &rs[..n], &cs[..n], &mut tmp[..n], &mut b[..n]);
    for (t, &p) in tmp.iter_mut().zip(perm) {
        *t = b[p] * rs[p];
    }
    // Forward with unit L, column by column.
    for j in 0..n {
        let tj = tmp[j];
        if tj != 0.0 {
            for i in j + 1..n {
                tmp[i] -= a[j * n + i] * tj;
            }
        }
    }
    // Backward with U = D U′: U′x = D⁻¹t, column by column (U′ has a unit diagonal).
    for j in 0..n {
        tmp[j] *= a[j * n + j];
    }
    for j in (0..n).rev() {
        let tj = tmp[j];
        if tj != 0.0 {
            for i in 0..j {
                tmp[i] -= a[j * n + i] * tj;
            }
        }
    }
    for i in 0..n {
        b[i] = tmp[i] * cs[i];
    }
}

/// [`solve_kernel`] on each n-entry chunk of `b`.
#[inline(always)]
fn solve_many_kernel(
    n: usize,
    a: &[f64],
    perm: &[usize],
    rs: &[f64],
    cs: &[f64],
    tmp: &mut [f64],
    b: &mut [f64],
) {
    for x in b.chunks_exact_mut(n) {
        solve_kernel(n, a, perm, rs, cs, tmp, x);
    }
}

/// b ← A⁻ᵀb with the factors of [`factor_kernel`]: Aᵀ = C⁻¹ Uᵀ Lᵀ P R⁻¹, so Uᵀ w = C b,
/// Lᵀ z = w, x = R Pᵀ z. Row i of Uᵀ (of Lᵀ) is column i of U (of L): contiguous dot products.
#[inline(always)]
fn solve_transpose_kernel(
    n: usize,
    a: &[f64],
    perm: &[usize],
    rs: &[f64],
    cs: &[f64],
    tmp: &mut [f64],
    b: &mut [f64],
) {
    let a = &a[..n * n];
    let (perm, rs, cs, tmp, b) = (&perm[..n], &rs[..n], &cs[..n], &mut tmp[..n], &mut b[..n]);
    for i in 0..n {
        tmp[i] = b[i] * cs[i];
    }
    unroll!(for i in 0..n => {
        // Summed from −0.0 as `Iterator::sum` does, left to right.
        let mut s = -0.0;
        for j in 0..i {
            s += a[i * n + j] * tmp[j];
        }
        tmp[i] -= s;
    });
    // Uᵀ = U′ᵀD: the unit-triangular solve above gave D w.
    for i in 0..n {
        tmp[i] *= a[i * n + i];
    }
    unroll!(for k in 0..n => {
        let i = n - 1 - k;
        // Summed from the far end, so that tᵢ₊₁, the unknown solved last, comes in last: summed
        // from it, each row's sum waited for it through all of its additions.
        let mut s = -0.0;
        for j in (i + 1..n).rev() {
            s += a[i * n + j] * tmp[j];
        }
        tmp[i] -= s;
    });
    for (t, &p) in tmp.iter().zip(perm) {
        b[p] = t * rs[p];
    }
}

/// Σⱼ a[i·n + j] tⱼ over `js` (entries of column i of the column-major factors) lane by lane,
/// each lane summed from −0.0 in the order of `js`, as [`solve_transpose_kernel`] sums.
#[inline(always)]
fn lanes_dot(
    a: &[f64],
    n: usize,
    i: usize,
    js: impl Iterator<Item = usize>,
    t: &[[f64; LANES]],
) -> [f64; LANES] {
    let mut s = [-0.0; LANES];
    for j in js {
        let (aij, tj) = (a[i * n + j], t[j]);
        for c in 0..LANES {
            s[c] += aij * tj[c];
        }
    }
    s
}

/// [`solve_transpose_kernel`] on up to [`LANES`] right-hand sides at once (`b`: m ≤ LANES of
/// them, n entries each), lane c of `t` carrying right-hand side c; lanes beyond m carry zeros
/// and are not written back.
#[inline(always)]
fn solve_transpose_lanes_kernel(
    n: usize,
    a: &[f64],
    perm: &[usize],
    rs: &[f64],
    cs: &[f64],
    t: &mut [[f64; LANES]],
    b: &mut [f64],
) {
    let a = &a[..n * n];
    let (perm, rs, cs, t) = (&perm[..n], &rs[..n], &cs[..n], &mut t[..n]);
    if b.len() < LANES * n {
        t.fill([0.0; LANES]);
    }
    for (c, x) in (0..LANES).zip(b.chunks_exact(n)) {
        for i in 0..n {
            t[i][c] = x[i] * cs[i];
        }
    }
    // Unrolled (see [`unroll!`]): with a literal n every index below is a constant.
    unroll!(for i in 0..n => {
        let s = lanes_dot(a, n, i, 0..i, t);
        for (x, s) in t[i].iter_mut().zip(s) {
            *x -= s;
        }
    });
    // (D w from the unit-triangular solve, as in `solve_transpose_kernel`.)
    for i in 0..n {
        let d = a[i * n + i];
        for x in t[i].iter_mut() {
            *x *= d;
        }
    }
    unroll!(for k in 0..n => {
        let i = n - 1 - k;
        // (From the far end, as in `solve_transpose_kernel`.)
        let s = lanes_dot(a, n, i, (i + 1..n).rev(), t);
        for (x, s) in t[i].iter_mut().zip(s) {
            *x -= s;
        }
    });
    for (c, x) in (0..LANES).zip(b.chunks_exact_mut(n)) {
        for (ti, &p) in t.iter().zip(perm) {
            x[p] = ti[c] * rs[p];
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
    fn several_right_hand_sides_solve_as_one_at_a_time() {
        let a = sample();
        let mut lu = Lu::new(4);
        assert!(lu.factor(&a));
        let many: Vec<f64> = (0..12)
            .map(|i| (i as f64 * 0.7).sin() * 10f64.powi(i % 3))
            .collect();
        let mut together = many.clone();
        lu.solve_many(&mut together);
        for (k, x) in together.chunks(4).enumerate() {
            let mut one = DVector::from_column_slice(&many[4 * k..4 * k + 4]);
            lu.solve(&mut one);
            // Bit for bit: the same kernel on each.
            assert_eq!(x, one.as_slice(), "right-hand side {k}");
            let back = &a * DVector::from_column_slice(x);
            let b = DVector::from_column_slice(&many[4 * k..4 * k + 4]);
            assert!((back - b).amax() < 1e-9, "right-hand side {k}");
        }
    }

    #[test]
    fn transposed_solves_together_match_one_at_a_time() {
        // Sizes with and without the unrolled kernels; 1 to 9 right-hand sides (whole and partial
        // blocks of lanes), with zero entries as the sparse friction directions have.
        for n in [4, 9, 13] {
            let a = DMatrix::from_fn(n, n, |i, j| {
                ((i * 5 + j * 3) as f64 * 0.41).sin() * 10f64.powi((j % 3) as i32)
                    + (i == j) as u8 as f64
            });
            let mut lu = Lu::new(n);
            assert!(lu.factor(&a));
            for m in 1..=9 {
                let many: Vec<f64> = (0..n * m)
                    .map(|i| {
                        if i % 4 == 1 {
                            0.0
                        } else {
                            (i as f64 * 0.7).cos() * 10f64.powi(i as i32 % 3)
                        }
                    })
                    .collect();
                let mut together = many.clone();
                lu.solve_transpose_many(&mut together);
                for (k, x) in together.chunks(n).enumerate() {
                    let mut one = DVector::from_column_slice(&many[n * k..n * (k + 1)]);
                    lu.solve_transpose(&mut one);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(x),
                        bits(one.as_slice()),
                        "n = {n}, {m} sides, side {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn unrolled_elimination_factors_as_the_loop_does() {
        // n = 9 takes the unrolled steps, n = 13 the loop. With A in the leading block of
        // diag(A, I₄) the loop runs A's steps on A's entries (the identity rows have zeros in A's
        // columns, so they never pivot, and their unit row maxima leave A's scales alone).
        let a = DMatrix::from_fn(9, 9, |i, j| {
            let x = ((i * 7 + j * 3) as f64 * 0.37).sin();
            if (i + 2 * j) % 3 == 0 {
                0.0
            } else {
                x * 10f64.powi((i % 3) as i32)
            }
        });
        let mut big = DMatrix::identity(13, 13);
        big.view_mut((0, 0), (9, 9)).copy_from(&a);
        let (mut small_lu, mut big_lu) = (Lu::new(9), Lu::new(13));
        assert!(small_lu.factor(&a) && big_lu.factor(&big));
        for j in 0..9 {
            for i in 0..9 {
                assert_eq!(
                    small_lu.lu[(i, j)].to_bits(),
                    big_lu.lu[(i, j)].to_bits(),
                    "factor entry ({i}, {j})"
                );
            }
        }
        assert_eq!(small_lu.perm[..], big_lu.perm[..9]);
        assert_eq!(small_lu.row_scale[..], big_lu.row_scale[..9]);
        assert_eq!(small_lu.col_scale[..], big_lu.col_scale[..9]);
    }

    #[test]
    fn jacobian_factors_as_its_dense_matrix_across_patterns() {
        // Two patterns in turn (the second with an entry repeated in a row, whose values add),
        // each twice: the kept offsets are remade for a new pattern and reused for the same one.
        let n = 5;
        let pattern = |k: usize, repeated: bool| {
            let mut jac = Jacobian::new(n);
            for r in 0..n {
                for c in [r, (r + 2) % n, (r + 3 * k + 1) % n] {
                    jac.push(c, ((r * 5 + c * 3 + k) as f64 * 0.61).sin() + 0.1);
                }
                if repeated {
                    jac.push(r, -0.0);
                    jac.push(r, 0.25);
                }
                jac.end_row();
            }
            jac
        };
        let mut lu = Lu::new(n);
        for (k, repeated) in [(0, false), (0, false), (1, true), (1, true), (0, false)] {
            let jac = pattern(k, repeated);
            let mut dense = DMatrix::zeros(n, n);
            jac.to_dense(&mut dense);
            let mut reference = Lu::new(n);
            assert_eq!(lu.factor_jacobian(&jac), reference.factor(&dense));
            let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&lu.lu), bits(&reference.lu), "pattern {k}");
            assert_eq!(lu.perm, reference.perm);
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
