//! The sample's equations in the friction magnitudes, where Newton iterates when the terms are few.
//!
//! Every λ(f) = λ₀ + W f, with λ₀ = φ_q⁻ᵀb and W = φ_q⁻ᵀD (the columns of `low_rank`), satisfies
//! the linear part of the equations, φ_qᵀλ = b + D f, and its joint loads are
//! Lₖλ(f) = Lₖλ₀ + Σⱼ Bₖⱼ fⱼ with the coupling B = L W (a term's load per unit magnitude of
//! each term). The sample's equations are then t equations in the t magnitudes,
//!
//! ```text
//! F(f) = f − h(Lλ₀ + B f) − c = 0,
//! ```
//!
//! and Newton on them takes the steps of Newton on R(λ) = 0: at λ = λ(f), R(λ) = D F(f), and with
//! K = φ_qᵀ − D ∇h L the identity K⁻¹D = W (I − ∇h B)⁻¹ makes the λ-step K⁻¹R equal to W times
//! the magnitude step (I − ∇h B)⁻¹F. Same iterates in exact arithmetic, same iteration counts;
//! per iteration this form needs no solve with φ_q (the new multipliers are λ₀ + W f, n·t
//! multiply-adds) and no products with the n-wide rows of G, only the t × t matrix I − ∇h B.
//! Its one-off cost is λ₀ (one solve) and B (a few multiply-adds per load entry), beside the W
//! the low-rank form computes anyway. The residual that decides convergence is still that of
//! the multipliers, R(λ) in full ([`super::relative_residual`]).

use super::{Evaluated, Problem, Workspace, MAX_LOAD};
use crate::linalg::{solve_equilibrated, Factorization, Lu, SMALL_SOLVE_MAX};
use nalgebra::{DMatrix, DVector};

/// B = L W for the terms of `p` from W (n × t column-major) into `coupling`: term k's load row r
/// at row `first_row[k] + r`, t entries each; and the frictionless loads Lλ₀ into `load0` (term
/// k's row r at `first_row[k] + r`), which the warm start's prediction needs and which cost one
/// more column in the same pass over the load rows, when `frictionless` gives λ₀ and their buffer
/// (the buffers keep their storage).
///
/// Column-group-major: each group of up to four columns is sliced out of W once and then runs
/// over all the load rows (slicing the columns again for every row, with its bounds checks, was
/// three quarters of the cost: callgrind, targets' slider-crank, 8 rows of 2 entries, 4 terms).
/// The last group takes λ₀ as one column more (up to five), so that a mechanism of at most four
/// terms runs over its load rows once.
pub(super) fn couplings(
    p: &Problem,
    w: &[f64],
    coupling: &mut Vec<f64>,
    first_row: &mut Vec<usize>,
    frictionless: Option<(&[f64], &mut Vec<f64>)>,
) {
    let (n, t) = (p.b.len(), p.terms.len());
    first_row.clear();
    let mut rows = 0;
    for term in &p.terms {
        first_row.push(rows);
        rows += term.law.load_dim();
    }
    // Every entry is written below.
    coupling.resize(rows * t, 0.0);
    let (w, out) = (&w[..n * t], &mut coupling[..rows * t]);
    // Whole groups of four, but the last columns with λ₀ when it is asked for.
    let last = if frictionless.is_some() { 5 } else { 4 };
    let mut j = 0;
    while t - j >= last {
        columns_times::<4, false>(p, (&w[j * n..], &[]), n, &mut out[j..], t, &mut []);
        j += 4;
    }
    let (w, out) = (&w[j * n..], &mut out[j..]);
    let Some((lambda0, load0)) = frictionless else {
        match t - j {
            1 => columns_times::<1, false>(p, (w, &[]), n, out, t, &mut []),
            2 => columns_times::<2, false>(p, (w, &[]), n, out, t, &mut []),
            3 => columns_times::<3, false>(p, (w, &[]), n, out, t, &mut []),
            _ => {}
        }
        return;
    };
    // The rest of W (0 to 4 columns) and λ₀.
    load0.resize(rows, 0.0);
    let (w, load0) = ((w, &lambda0[..n]), &mut load0[..rows]);
    match t - j {
        0 => columns_times::<1, true>(p, w, n, out, t, load0),
        1 => columns_times::<2, true>(p, w, n, out, t, load0),
        2 => columns_times::<3, true>(p, w, n, out, t, load0),
        3 => columns_times::<4, true>(p, w, n, out, t, load0),
        _ => columns_times::<5, true>(p, w, n, out, t, load0),
    }
}

/// l·c for `G` columns c (n entries each: of `w`, or with `LOADS` the first `G` − 1 of `w` and
/// then λ₀) and every load row l of `p`'s terms, into the first `G` entries of each row of `out`
/// (rows `stride` apart), or with `LOADS` the last column (λ₀) into `load0` instead (one entry a
/// row): each sum in a register over the load row's entries in their order, the couplings' from
/// +0.0 and the loads' from −0.0, as `Iterator::sum` (which the warm start formed them with
/// before: bit for bit the same values); callgrind: a third of the instructions of the sums into
/// memory, a bounds check and a loop counter at every product.
#[inline(always)]
fn columns_times<const G: usize, const LOADS: bool>(
    p: &Problem,
    (w, lambda0): (&[f64], &[f64]),
    n: usize,
    out: &mut [f64],
    stride: usize,
    load0: &mut [f64],
) {
    let cols: [&[f64]; G] = std::array::from_fn(|j| {
        if LOADS && j == G - 1 {
            lambda0
        } else {
            &w[j * n..(j + 1) * n]
        }
    });
    let width = if LOADS { G - 1 } else { G };
    let mut start = [0.0; G];
    if LOADS {
        start[G - 1] = -0.0;
    }
    let mut first = 0;
    for term in &p.terms {
        let dim = term.law.load_dim();
        for (r, l) in term.geometry.load.iter().take(dim).enumerate() {
            let mut s = start;
            for &(c, v) in l {
                for (s, col) in s.iter_mut().zip(cols) {
                    *s += v * col[c];
                }
            }
            out[(first + r) * stride..][..width].copy_from_slice(&s[..width]);
            if LOADS {
                load0[first + r] = s[G - 1];
            }
        }
        first += dim;
    }
}

/// I − ∇h B into `c` (column-major t × t for the t terms of `p`) at the loads of `evaluated` from the
/// couplings of [`couplings`]: entry (k, j) = δₖⱼ − Σᵣ ∂hₖ/∂yᵣ Bₖᵣⱼ, the sum in the order of the
/// load rows; a term at h ≤ 0 (no friction) and zero gradient components add nothing.
fn jacobian_into(
    p: &Problem,
    evaluated: &[Evaluated],
    coupling: &[f64],
    first_row: &[usize],
    c: &mut [f64],
) {
    let t = p.terms.len();
    c.fill(0.0);
    for k in 0..t {
        c[k * t + k] = 1.0;
    }
    let mut grad = [0.0; MAX_LOAD];
    for (k, (term, e)) in p.terms.iter().zip(evaluated).enumerate() {
        if e.h <= 0.0 {
            continue;
        }
        let dim = term.law.load_dim();
        term.law.gradient(&e.load[..dim], &mut grad);
        for (r, &g) in grad[..dim].iter().enumerate() {
            if g == 0.0 {
                continue;
            }
            let b = &coupling[(first_row[k] + r) * t..][..t];
            for (j, bj) in b.iter().enumerate() {
                c[j * t + k] -= g * bj;
            }
        }
    }
}

/// [`jacobian_into`] for T terms, as T columns: each row summed in registers over its load rows
/// (the same operations in the same order), then stored.
#[inline(always)]
fn jacobian_fixed<const T: usize>(
    p: &Problem,
    evaluated: &[Evaluated],
    coupling: &[f64],
    first_row: &[usize],
) -> [[f64; T]; T] {
    let mut c = [[0.0; T]; T];
    let mut grad = [0.0; MAX_LOAD];
    for (k, (term, e)) in p.terms[..T].iter().zip(&evaluated[..T]).enumerate() {
        let mut row = [0.0; T];
        row[k] = 1.0;
        if e.h > 0.0 {
            let dim = term.law.load_dim();
            term.law.gradient(&e.load[..dim], &mut grad);
            let rows = coupling[first_row[k] * T..][..dim * T].chunks_exact(T);
            for (&g, b) in grad[..dim].iter().zip(rows) {
                if g == 0.0 {
                    continue;
                }
                for (x, bj) in row.iter_mut().zip(b) {
                    *x -= g * bj;
                }
            }
        }
        for (col, x) in c.iter_mut().zip(row) {
            col[k] = x;
        }
    }
    c
}

/// λ₀, the coupling B and Newton's state on the magnitudes (sized once per number of terms).
#[derive(Debug, Clone, Default)]
pub struct Magnitudes {
    /// λ₀ = φ_q⁻ᵀ b, the frictionless solution.
    lambda0: DVector<f64>,
    /// B = L W: for each term k its load rows, t entries each, from `first_row[k]` (rows of t).
    coupling: Vec<f64>,
    /// Lλ₀: for each term k its frictionless loads, from `first_row[k]` (one entry a row).
    load0: Vec<f64>,
    /// Index of term k's first load row in `coupling` (in rows of t entries).
    first_row: Vec<usize>,
    /// The magnitudes f of the current iterate.
    f: Vec<f64>,
    /// Those of the iterate before.
    prev: Vec<f64>,
    /// F(f), then Newton's step (I − ∇h B)⁻¹F (a `Vec`, sized as `f` without giving back
    /// storage: a `DVector` of the friction ranges' extra term was reallocated each way).
    step: Vec<f64>,
    /// LU of I − ∇h B beyond [`SMALL_SOLVE_MAX`] terms (fewer are solved on the stack).
    jacobian: Option<Lu>,
    /// A second set of a residual evaluation's buffers, for the line search's start
    /// ([`swap_evaluation`]).
    other: Evaluation,
}

/// The buffers a residual evaluation ([`super::relative_residual`]) writes in the workspace: the
/// laws' magnitudes, loads and point, the residual and its scale, λ expanded.
#[derive(Debug, Clone, Default)]
struct Evaluation {
    f: Vec<f64>,
    evaluated: Vec<Evaluated>,
    lambda: Vec<f64>,
    r: DVector<f64>,
    scale: Vec<f64>,
    expanded: DVector<f64>,
}

/// Exchanges the workspace's residual evaluation with the second set kept by its magnitudes
/// (sized as the workspace's on first use): between two exchanges, a residual evaluated at
/// another point leaves the workspace's last evaluation as it was, without evaluating it again.
pub(super) fn swap_evaluation(ws: &mut Workspace) {
    let Workspace {
        magnitudes,
        f,
        evaluated,
        evaluated_lambda,
        r,
        scale,
        expanded,
        ..
    } = ws;
    let o = &mut magnitudes.other;
    if o.r.len() != r.len() {
        o.r = DVector::zeros(r.len());
    }
    o.scale.resize(scale.len(), 0.0);
    std::mem::swap(f, &mut o.f);
    std::mem::swap(evaluated, &mut o.evaluated);
    std::mem::swap(evaluated_lambda, &mut o.lambda);
    std::mem::swap(r, &mut o.r);
    std::mem::swap(scale, &mut o.scale);
    std::mem::swap(expanded, &mut o.expanded);
}

impl Magnitudes {
    /// λ₀ and B for this sample's problem; `w` is W = φ_q⁻ᵀD (n × t, [`super::low_rank`]);
    /// `frictionless`, λ₀ when the caller has it (else one solve here).
    pub fn prepare(
        &mut self,
        p: &Problem,
        jlu: &mut Factorization,
        w: &DMatrix<f64>,
        frictionless: Option<&DVector<f64>>,
    ) {
        let (n, t) = (p.b.len(), p.terms.len());
        if self.lambda0.len() != n {
            self.lambda0 = DVector::zeros(n);
        }
        // Sized to the terms without giving back storage (a joint at rest adds a term to the
        // friction-range problems of a sample, and the next sample drops it again).
        self.f.resize(t, 0.0);
        self.prev.resize(t, 0.0);
        self.step.resize(t, 0.0);
        if t > SMALL_SOLVE_MAX && self.jacobian.as_ref().is_none_or(|lu| lu.dim() != t) {
            self.jacobian = Some(Lu::new(t));
        }
        match frictionless.filter(|l| l.len() == n) {
            Some(l) => self.lambda0.copy_from(l),
            None => {
                self.lambda0.copy_from(&p.b);
                jlu.solve_transpose(&mut self.lambda0);
            }
        }
        let loads = Some((self.lambda0.as_slice(), &mut self.load0));
        couplings(
            p,
            w.as_slice(),
            &mut self.coupling,
            &mut self.first_row,
            loads,
        );
    }

    /// The magnitudes to start from: `start` (one per term), or none (the frictionless λ₀).
    pub fn start(&mut self, start: Option<&[f64]>) {
        match start {
            Some(s) => self.f.copy_from_slice(s),
            None => self.f.fill(0.0),
        }
    }

    /// λ ← λ₀ + W f at the current magnitudes.
    pub fn multipliers(&self, w: &DMatrix<f64>, lambda: &mut DVector<f64>) {
        let n = self.lambda0.len();
        let l = &mut lambda.as_mut_slice()[..n];
        match self.f.len() {
            1 => self.multipliers_fixed::<1>(w.as_slice(), l),
            2 => self.multipliers_fixed::<2>(w.as_slice(), l),
            3 => self.multipliers_fixed::<3>(w.as_slice(), l),
            4 => self.multipliers_fixed::<4>(w.as_slice(), l),
            _ => self.multipliers_by_columns(w.as_slice(), l),
        }
    }

    /// [`Self::multipliers`] for any number of terms: λ₀ plus W's columns one by one.
    fn multipliers_by_columns(&self, w: &[f64], l: &mut [f64]) {
        l.copy_from_slice(self.lambda0.as_slice());
        for (&fj, wj) in self.f.iter().zip(w.chunks_exact(l.len())) {
            for (li, wi) in l.iter_mut().zip(wj) {
                *li += wi * fj;
            }
        }
    }

    /// [`Self::multipliers`] for T terms: each λᵢ = λ₀ᵢ + Wᵢ₀f₀ + Wᵢ₁f₁ + … summed in a register
    /// in the order of the columns (as the column-by-column updates do), in one pass over λ, two
    /// entries at a time (in one vector register: a third of the instructions of one at a time).
    #[inline(always)]
    fn multipliers_fixed<const T: usize>(&self, w: &[f64], l: &mut [f64]) {
        let n = l.len();
        let f: &[f64; T] = self.f[..T].try_into().expect("T terms");
        let cols: [&[f64]; T] = std::array::from_fn(|j| &w[j * n..(j + 1) * n]);
        let l0 = &self.lambda0.as_slice()[..n];
        let pairs = n / 2 * 2;
        for i in (0..pairs).step_by(2) {
            let mut s = [l0[i], l0[i + 1]];
            for (col, fj) in cols.iter().zip(f) {
                let c = &col[i..i + 2];
                s[0] += c[0] * fj;
                s[1] += c[1] * fj;
            }
            l[i..i + 2].copy_from_slice(&s);
        }
        for i in pairs..n {
            let mut s = l0[i];
            for (col, fj) in cols.iter().zip(f) {
                s += col[i] * fj;
            }
            l[i] = s;
        }
    }

    /// Factorises ∂F/∂f = I − ∇h B at the loads of `evaluated` (the residual's evaluation at the
    /// current multipliers) and solves for the step (I − ∇h B)⁻¹F with F = f − `f_of_lambda`
    /// (the magnitudes hₖ + cₖ of that evaluation). False if the matrix is singular, with its
    /// pivot ratio in `pivot_ratio` (det K = det φ_qᵀ · det(I − ∇h B): self-locking).
    pub fn newton_step(
        &mut self,
        p: &Problem,
        evaluated: &[Evaluated],
        f_of_lambda: &[f64],
        pivot_ratio: &mut f64,
    ) -> bool {
        let solved = match self.f.len() {
            1 => self.small_step::<1>(p, evaluated, f_of_lambda),
            2 => self.small_step::<2>(p, evaluated, f_of_lambda),
            3 => self.small_step::<3>(p, evaluated, f_of_lambda),
            4 => self.small_step::<4>(p, evaluated, f_of_lambda),
            _ => {
                let lu = self.jacobian.as_mut().expect("prepared");
                jacobian_into(
                    p,
                    evaluated,
                    &self.coupling,
                    &self.first_row,
                    lu.matrix_mut().as_mut_slice(),
                );
                let ok = lu.factor_in_place();
                *pivot_ratio = lu.pivot_ratio;
                if !ok {
                    return false;
                }
                for ((s, f), fl) in self.step.iter_mut().zip(&self.f).zip(f_of_lambda) {
                    *s = f - fl;
                }
                // (One right-hand side: the arithmetic of `Lu::solve`.)
                lu.solve_many(&mut self.step);
                self.prev.copy_from_slice(&self.f);
                Some(lu.pivot_ratio)
            }
        };
        *pivot_ratio = solved.unwrap_or(0.0);
        solved.is_some()
    }

    /// [`Self::newton_step`] for T ≤ [`SMALL_SOLVE_MAX`] terms: the matrix formed in registers
    /// ([`jacobian_fixed`]) and solved by the equilibrated elimination for T unknowns, with the
    /// pivot ratio (None: singular). Compiled for each T: at four terms the runtime-sized forming
    /// wrote each entry through a strided, bounds-checked index.
    fn small_step<const T: usize>(
        &mut self,
        p: &Problem,
        evaluated: &[Evaluated],
        f_of_lambda: &[f64],
    ) -> Option<f64> {
        let mut c = jacobian_fixed::<T>(p, evaluated, &self.coupling, &self.first_row);
        let (f, fl) = (&self.f[..T], &f_of_lambda[..T]);
        let mut x: [f64; T] = std::array::from_fn(|k| f[k] - fl[k]);
        let ratio = solve_equilibrated::<T>(c.as_flattened_mut(), &mut x)?;
        self.step[..T].copy_from_slice(&x);
        // (A copy of T entries, not a call to memcpy.)
        self.prev[..T].copy_from_slice(&self.f[..T]);
        Some(ratio)
    }

    /// Whether the current iterate may meet the relative criterion `tol`, from the laws alone
    /// (`f_of_lambda`, the magnitudes hₖ + cₖ at its λ): the residual there is R = D(f − f(λ))
    /// to rounding, and every row's scale is at least |bᵢ| and |(b + D f)ᵢ| (= |(φ_qᵀλ)ᵢ|), so
    /// where max|Rᵢ| exceeds 10·tol times the largest of those, taken over force rows and moment
    /// rows apart as the residual takes them, the criterion is all but certainly not met and its
    /// full evaluation is spared. (A wrong "no" costs one iteration, not a wrong result: the
    /// criterion is still decided on the full residual.)
    pub fn may_meet(&self, p: &Problem, f_of_lambda: &[f64], tol: f64) -> bool {
        let (b, moment) = (p.b.as_slice(), &p.moment_rows[..p.b.len()]);
        let (mut rf, mut rm, mut sf, mut sm) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (b, &m) in b.iter().zip(moment) {
            let v = b.abs();
            if m {
                sm = if v > sm { v } else { sm };
            } else {
                sf = if v > sf { v } else { sf };
            }
        }
        for (t, (&f, &fl)) in p.terms.iter().zip(self.f.iter().zip(f_of_lambda)) {
            for &(i, d) in &t.geometry.dir {
                let (ri, si) = ((d * (f - fl)).abs(), (b[i] + d * f).abs());
                let (r, s) = if moment[i] {
                    (&mut rm, &mut sm)
                } else {
                    (&mut rf, &mut sf)
                };
                *r = if ri > *r { ri } else { *r };
                *s = if si > *s { si } else { *s };
            }
        }
        let (r, s) = ([rf, rm], [sf, sm]);
        (0..2).all(|g| r[g] <= 10.0 * tol * s[g])
    }

    /// f ← f_prev − α·step: a point on the last Newton step.
    pub fn along_step(&mut self, alpha: f64) {
        for ((f, p), s) in self.f.iter_mut().zip(&self.prev).zip(self.step.iter()) {
            *f = p - alpha * s;
        }
    }

    /// B = L W of the last [`Self::prepare`]: term k's load row r at row `first_row[k] + r` of t
    /// entries (the couplings with each term, its direction's sign included).
    pub fn coupling(&self) -> (&[f64], &[usize]) {
        (&self.coupling, &self.first_row)
    }

    /// Lλ₀ of the last [`Self::prepare`]: term k's frictionless load row r at `first_row[k] + r`
    /// (as [`Self::coupling`]'s rows).
    pub fn load0(&self) -> (&[f64], &[usize]) {
        (&self.load0, &self.first_row)
    }

    /// The magnitudes of the current iterate.
    pub fn current(&self) -> &[f64] {
        &self.f
    }

    /// λ₀ = φ_q⁻ᵀb of the last [`Self::prepare`].
    pub fn lambda0(&self) -> &DVector<f64> {
        &self.lambda0
    }
}

#[cfg(test)]
mod tests {
    use super::super::{newton, prepare, relative_residual, Criterion, Method, Workspace};
    use crate::linalg::Factorization;
    use nalgebra::DVector;

    /// B = L W summed four columns at a time and then the rest together (with λ₀) is the plain sum
    /// over the load rows' entries into zeroed rows, and Lλ₀ the warm start's `Iterator::sum`,
    /// bit for bit, for 1 to 9 terms (whole and partial blocks).
    #[test]
    fn couplings_match_the_plain_sums() {
        let fixture = super::super::fixtures::two_journals(0.3);
        let base = fixture.problem();
        let n = base.b.len();
        for t in 1..=9 {
            let mut p = base.clone();
            p.terms = (0..t).map(|k| base.terms[k % 2].clone()).collect();
            let w: Vec<f64> = (0..n * t).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
            // A λ₀ of −0.0 at every load row's first entry: a row whose products are all −0.0
            // then sums to −0.0 or +0.0 by its start, which the warm start's sums fixed (−0.0).
            let l0: Vec<f64> = (0..n).map(|i| (i as f64 * 0.71).cos() * 1e2).collect();
            let mut l0 = l0;
            for term in &p.terms {
                for l in &term.geometry.load {
                    l0[l[0].0] = -0.0;
                }
            }
            let (mut b, mut loads, mut rows) = (vec![f64::NAN; 3], vec![f64::NAN; 2], Vec::new());
            let mut apart = vec![f64::NAN; 3];
            super::couplings(&p, &w, &mut apart, &mut Vec::new(), None);
            super::couplings(&p, &w, &mut b, &mut rows, Some((&l0, &mut loads)));
            let (mut plain, mut plain_loads) = (Vec::new(), Vec::new());
            for term in &p.terms {
                for l in term.geometry.load.iter().take(term.law.load_dim()) {
                    let mut row = vec![0.0; t];
                    for &(c, v) in l {
                        for (j, bj) in row.iter_mut().enumerate() {
                            *bj += v * w[j * n + c];
                        }
                    }
                    plain.extend(row);
                    plain_loads.push(l.iter().map(|&(c, v)| v * l0[c]).sum::<f64>());
                }
            }
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&b), bits(&plain), "{t} terms");
            assert_eq!(bits(&loads), bits(&plain_loads), "{t} terms");
            assert_eq!(bits(&apart), bits(&plain), "{t} terms, without λ₀");
            assert_eq!(rows.len(), t);
        }
    }

    /// I − ∇h B formed in registers for 1 to 4 terms is the runtime-sized forming bit for bit,
    /// with terms at rest (h = 0) and a load at the journal's kink (zero gradient) among them.
    #[test]
    fn fixed_size_jacobian_matches_the_general_forming() {
        let fixture = super::super::fixtures::two_journals(0.3);
        let base = fixture.problem();
        let n = base.b.len();
        for t in 1..=super::SMALL_SOLVE_MAX {
            let mut p = base.clone();
            p.terms = (0..t).map(|k| base.terms[k % 2].clone()).collect();
            let w: Vec<f64> = (0..n * t).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
            let (mut b, mut rows) = (Vec::new(), Vec::new());
            super::couplings(&p, &w, &mut b, &mut rows, None);
            // Some case has friction terms with a nonzero gradient.
            let mut coupled = false;
            for case in 0..3 {
                let evaluated: Vec<super::Evaluated> = (0..t)
                    .map(|k| {
                        let mut load = [0.0; super::MAX_LOAD];
                        if (k + case) % 3 != 2 {
                            for (r, y) in load.iter_mut().enumerate() {
                                *y = ((k * 7 + r * 3 + case) as f64 * 0.91).cos() * 50.0;
                            }
                        }
                        let dim = p.terms[k].law.load_dim();
                        let h = if (k + case) % 4 == 1 {
                            0.0
                        } else {
                            p.terms[k].law.value(&load[..dim])
                        };
                        super::Evaluated { load, h }
                    })
                    .collect();
                let mut general = vec![f64::NAN; t * t];
                super::jacobian_into(&p, &evaluated, &b, &rows, &mut general);
                let fixed: Vec<f64> = match t {
                    1 => super::jacobian_fixed::<1>(&p, &evaluated, &b, &rows)
                        .as_flattened()
                        .to_vec(),
                    2 => super::jacobian_fixed::<2>(&p, &evaluated, &b, &rows)
                        .as_flattened()
                        .to_vec(),
                    3 => super::jacobian_fixed::<3>(&p, &evaluated, &b, &rows)
                        .as_flattened()
                        .to_vec(),
                    _ => super::jacobian_fixed::<4>(&p, &evaluated, &b, &rows)
                        .as_flattened()
                        .to_vec(),
                };
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fixed), bits(&general), "{t} terms, case {case}");
                coupled |= general.iter().any(|&x| x != 0.0 && x != 1.0);
            }
            assert!(coupled, "{t} terms");
        }
    }

    /// λ₀ + W f summed entry by entry for 1 to 4 terms is the column-by-column sum bit for bit.
    #[test]
    fn fixed_size_multipliers_match_the_column_sums() {
        let n = 7;
        for t in 1..=super::SMALL_SOLVE_MAX {
            let m = super::Magnitudes {
                lambda0: nalgebra::DVector::from_fn(n, |i, _| (i as f64 * 1.3).cos() * 1e2),
                f: (0..t)
                    .map(|j| (j as f64 * 2.1).sin() * 30.0 + 0.1)
                    .collect(),
                ..Default::default()
            };
            let w: Vec<f64> = (0..n * t).map(|i| (i as f64 * 0.53).sin() * 1e3).collect();
            let (mut fixed, mut plain) = (
                nalgebra::DVector::from_element(n, f64::NAN),
                vec![f64::NAN; n],
            );
            m.multipliers(&nalgebra::DMatrix::from_column_slice(n, t, &w), &mut fixed);
            m.multipliers_by_columns(&w, &mut plain);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(fixed.as_slice()), bits(&plain), "{t} terms");
        }
    }

    /// Newton on the magnitudes takes Newton's steps on λ: from the frictionless start both reach
    /// the same solution in the same number of iterations, on a 4 × 4 φ_q with two journals
    /// whose friction feeds each other's loads.
    #[test]
    fn newton_on_the_magnitudes_takes_the_steps_of_newton_on_the_multipliers() {
        let fixture = super::super::fixtures::two_journals(0.3);
        let (jac, p) = (&fixture.jac, fixture.problem());
        let mut jlu = Factorization::for_size(4);
        assert!(jlu.factor_jacobian(jac, false));
        let criterion = Criterion::Relative(1e-14);
        let mut ws = Workspace::new(4);
        prepare(&p, Method::Newton, &mut jlu, &mut ws, None);
        let mut on_lambda = DVector::zeros(4);
        super::super::frictionless(&p, &mut jlu, &mut on_lambda);
        let a = newton::iterate(&p, criterion, &mut jlu, &mut ws, &mut on_lambda).unwrap();
        let mut on_f = DVector::zeros(4);
        let b = newton::iterate_magnitudes(&p, criterion, &mut ws, None, &mut on_f, false).unwrap();
        assert!(a.iterations >= 3, "a problem that takes a few steps");
        assert_eq!(a.iterations, b.iterations);
        assert!((&on_lambda - &on_f).amax() < 1e-12, "{on_lambda} vs {on_f}");
        assert!(relative_residual(&p, &on_f, &mut ws) <= 1e-14);
    }

    /// A residual evaluated between two [`super::swap_evaluation`]s leaves the workspace's
    /// evaluation (laws, residual, scale) as it was, the same bits as evaluating it again, and
    /// the second set holds the other point's evaluation.
    #[test]
    fn an_evaluation_between_two_swaps_leaves_the_last_one() {
        let fixture = super::super::fixtures::two_journals(0.3);
        let p = fixture.problem();
        let mut ws = Workspace::new(4);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let state = |ws: &Workspace| {
            let loads = ws
                .evaluated
                .iter()
                .flat_map(|e| e.load.iter().chain([&e.h]));
            let loads: Vec<f64> = loads.copied().collect();
            let at = &ws.evaluated_lambda;
            [
                bits(&ws.f),
                bits(&loads),
                bits(ws.r.as_slice()),
                bits(&ws.scale),
                bits(at),
            ]
        };
        let (a, b) = (
            DVector::from_vec(vec![3.0, -40.0, 7.5, 120.0]),
            DVector::from_vec(vec![-9.0, 25.0, 1.5, -60.0]),
        );
        relative_residual(&p, &b, &mut ws);
        let at_b = state(&ws);
        relative_residual(&p, &a, &mut ws);
        let at_a = state(&ws);
        assert_ne!(at_a, at_b);
        super::swap_evaluation(&mut ws);
        relative_residual(&p, &b, &mut ws);
        super::swap_evaluation(&mut ws);
        assert_eq!(state(&ws), at_a);
        super::swap_evaluation(&mut ws);
        assert_eq!(state(&ws), at_b);
    }

    /// A start that already meets the criterion takes no iteration (the laws say it may, the
    /// residual confirms it); one slightly off takes one.
    #[test]
    fn a_start_that_meets_the_criterion_takes_no_iteration() {
        let fixture = super::super::fixtures::two_journals(0.3);
        let (jac, p) = (&fixture.jac, fixture.problem());
        let mut jlu = Factorization::for_size(4);
        assert!(jlu.factor_jacobian(jac, false));
        let mut ws = Workspace::new(4);
        prepare(&p, Method::Newton, &mut jlu, &mut ws, None);
        let mut lambda = DVector::zeros(4);
        let exact = Criterion::Relative(1e-14);
        newton::iterate_magnitudes(&p, exact, &mut ws, None, &mut lambda, false).unwrap();
        let solved = ws.magnitudes.current().to_vec();
        let criterion = Criterion::Relative(1e-10);
        let again =
            newton::iterate_magnitudes(&p, criterion, &mut ws, Some(&solved), &mut lambda, true);
        assert_eq!(again.unwrap().iterations, 0);
        let off: Vec<f64> = solved.iter().map(|f| f * (1.0 + 1e-6)).collect();
        let off = newton::iterate_magnitudes(&p, criterion, &mut ws, Some(&off), &mut lambda, true);
        assert_eq!(off.unwrap().iterations, 1);
    }
}
