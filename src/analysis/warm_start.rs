//! Newton's warm start: the friction of a sample predicted from the previous samples.
//!
//! The start is λ = φ_q⁻ᵀ(b + Σ dₖf̂ₖ), as the frictionless start is φ_q⁻ᵀb; everything here is
//! about the predicted magnitudes f̂ₖ. [`LoadHistory`] records what each converged sample leaves
//! (loads, magnitudes, the couplings between the joints' friction and loads); [`Predicted`]
//! solves the next sample's equations with those couplings extrapolated.

use crate::linalg::{solve_small, Factorization, Lu, SMALL_SOLVE_MAX};
use crate::solve::{Evaluated, FrictionTerm, MAX_LOAD};
use nalgebra::{DMatrix, DVector};

/// Samples used by the warm-start extrapolation (a polynomial of degree HISTORY − 1).
const HISTORY: usize = 4;

/// The load vectors yₖ = Lₖλ of the joints with load-dependent friction over the last [`HISTORY`]
/// samples, in a ring allocated once, for the warm start: it extrapolates the loads (smooth,
/// signed) rather than the magnitudes (a guide's |N| has a kink where N changes sign) or λ (whose
/// friction part also moves with the geometry, which the start takes exactly from this sample's
/// φ_q and dₖ).
///
/// The applied forces can change much faster than the geometry (a combustion pressure rises and
/// falls within a few steps), and a polynomial through the loads cannot follow them. So each
/// recorded sample also keeps the couplings Bₖⱼ = Lₖφ_q⁻ᵀdⱼ, joint k's load per unit friction
/// magnitude at joint j (the columns φ_q⁻ᵀdⱼ are those the solver's low-rank form computed; dⱼ
/// without its velocity sign, so that a reversal does not break the polynomial). A sample's loads
/// are yₖ = Lₖλ₀ + Σⱼ Bₖⱼfⱼ with λ₀ = φ_q⁻ᵀb its frictionless solution, so they are predicted
/// with this sample's λ₀ (exact: it carries the fast applied forces) and the extrapolated
/// couplings B̂ₖⱼ (with this sample's signs), and the magnitudes solve these predicted equations
/// ([`Predicted`]): only the slowly turning geometry is left to the polynomial. The couplings are
/// kept for mechanisms of at most [`COUPLED_JOINTS_MAX`] joints whose solves take the low-rank
/// form; elsewhere the loads themselves are extrapolated.
#[derive(Debug, Clone)]
pub(super) struct LoadHistory {
    /// Sample time of each slot.
    time: [f64; HISTORY],
    /// Per slot and joint (slot-major): the load vector and friction magnitude, where the joint
    /// had a term or was at rest in that sample ([`Self::count`]).
    load: Vec<[f64; MAX_LOAD]>,
    /// The friction magnitudes, laid out as `load`.
    magnitude: Vec<f64>,
    /// Per joint: the number of the last sample that recorded it and how many consecutive samples
    /// up to that one did (at most HISTORY), so that the counts need no per-slot flags.
    run: Vec<(u64, usize)>,
    /// Samples recorded so far (numbering `run`).
    samples: u64,
    /// Joints of the mechanism when the couplings are kept, else 0.
    joints: usize,
    /// Per slot: whether it has the couplings.
    coupled: [bool; HISTORY],
    /// Per slot, joint k, load row r and joint j (slot-major): Bₖⱼ's row r as recorded, which
    /// `unsign` times makes it Bₖⱼ with dⱼ unsigned. A row's entries are contiguous in each slot,
    /// so that the extrapolation runs along them.
    coupling: Vec<f64>,
    /// Per slot and joint j: the factor 1/s of column j in `coupling` that removes the velocity
    /// sign s (the solver's couplings are recorded as they are, in one copy a row).
    unsign: Vec<f64>,
    /// The unsigned columns φ_q⁻ᵀdⱼ of the joints recorded in a sample (n each), scratch.
    columns: Vec<f64>,
    /// One column being solved (a joint at rest has none from the solver).
    column: DVector<f64>,
    /// Scratch of the predicted equations ([`Predicted`]), sized once.
    predicted: Predicted,
    /// Slots filled (at most HISTORY); the newest is `newest`.
    len: usize,
    newest: usize,
}

/// Largest number of joints for which [`LoadHistory`] keeps the couplings (their storage grows
/// with its square).
const COUPLED_JOINTS_MAX: usize = 64;

/// What a solve in the magnitude form leaves for [`LoadHistory::record`]: W = φ_q⁻ᵀD of the
/// sample's terms (n × t, the directions with their signs), the couplings between the terms
/// (B = L W: term k's load row r at row `first_row[k] + r`, t entries each,
/// [`crate::solve::Workspace::couplings`]) and the LU of φ_q (for the columns of joints at rest,
/// which have no term).
pub(super) struct Columns<'a> {
    pub w: &'a DMatrix<f64>,
    pub coupling: &'a [f64],
    pub first_row: &'a [usize],
    pub lu: &'a mut Factorization,
}

impl LoadHistory {
    /// A history for `joints` joints.
    pub(super) fn new(joints: usize) -> Self {
        let coupled = if joints <= COUPLED_JOINTS_MAX {
            joints
        } else {
            0
        };
        Self {
            time: [0.0; HISTORY],
            load: vec![[0.0; MAX_LOAD]; HISTORY * joints],
            magnitude: vec![0.0; HISTORY * joints],
            run: vec![(0, 0); joints],
            samples: 0,
            joints: coupled,
            coupled: [false; HISTORY],
            coupling: vec![0.0; coupled * MAX_LOAD * coupled * HISTORY],
            unsign: vec![0.0; coupled * HISTORY],
            columns: Vec::new(),
            column: DVector::zeros(0),
            predicted: Predicted::new(joints),
            len: 0,
            newest: 0,
        }
    }

    pub(super) fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub(super) fn clear(&mut self) {
        self.len = 0;
    }

    /// Slot of the `age`-th newest sample (0 the newest).
    fn slot(&self, age: usize) -> usize {
        (self.newest + HISTORY - age) % HISTORY
    }

    /// Offset of Bₖⱼ's row r (k = `joint`, j = 0) in `slot` of [`Self::coupling`]; joint j's
    /// entry is j on.
    fn at(&self, slot: usize, joint: usize, r: usize) -> usize {
        (slot * self.joints * MAX_LOAD + joint * MAX_LOAD + r) * self.joints
    }

    /// Stores a joint's load vector and friction magnitude in `slot` (the newest) and counts it.
    fn store(&mut self, slot: usize, joint: usize, y: [f64; MAX_LOAD], magnitude: f64) {
        let at = self.recorded(slot, joint);
        self.load[at] = y;
        self.magnitude[at] = magnitude;
        let (last, run) = &mut self.run[joint];
        if *last != self.samples {
            *run = if *last + 1 == self.samples {
                (*run + 1).min(HISTORY)
            } else {
                1
            };
            *last = self.samples;
        }
    }

    /// Records the converged loads and magnitudes of this sample's terms and of the joints at rest
    /// (`resting`: their friction is not in the solution, but their loads are, and the next
    /// samples' terms continue them), and with `columns` (None where the solve did not take the
    /// low-rank form) the couplings between all of them. `signs`: each joint's velocity sign, as
    /// in the terms' directions. `evaluated`: the solver's last residual evaluation of `terms`
    /// when it was at `lambda`
    /// ([`Workspace::evaluated_at`](crate::solve::Workspace::evaluated_at)), whose loads and law
    /// values are then taken as they are (the same arithmetic at the same λ).
    // Not inlined: one call a sample, and callgrind then reports it apart from `solve_sample`.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record(
        &mut self,
        terms: &[FrictionTerm],
        resting: &[FrictionTerm],
        signs: &[f64],
        time: f64,
        lambda: &DVector<f64>,
        evaluated: Option<&[Evaluated]>,
        columns: Option<Columns>,
    ) {
        self.newest = (self.newest + 1) % HISTORY;
        self.len = (self.len + 1).min(HISTORY);
        let slot = self.newest;
        self.time[slot] = time;
        self.samples += 1;
        let evaluated = evaluated.filter(|e| e.len() == terms.len());
        for (k, t) in terms.iter().enumerate() {
            let mut y = [0.0; MAX_LOAD];
            let h = t.load_and_value(k, lambda.as_slice(), evaluated, &mut y);
            self.store(slot, t.joint, y, h + t.constant);
        }
        for t in resting {
            let mut y = [0.0; MAX_LOAD];
            let h = t.load_and_value(0, lambda.as_slice(), None, &mut y);
            self.store(slot, t.joint, y, h + t.constant);
        }
        self.coupled[slot] = false;
        let n = lambda.len();
        let Some(columns) =
            columns.filter(|c| self.joints > 0 && c.w.nrows() == n && c.w.ncols() == terms.len())
        else {
            return;
        };
        if resting.is_empty() {
            // The solver's couplings, unsigned (its directions carry the velocity signs: ±1, or
            // a stiction ramp's fraction, which the factor 1/s undoes as well).
            let (coupling, first_row) = (columns.coupling, columns.first_row);
            let (nt, jn) = (terms.len(), self.joints);
            // A term on every joint, in order: each term's rows are copied as they are.
            let in_order = nt == jn && terms.iter().enumerate().all(|(j, t)| t.joint == j);
            for (k, tk) in terms.iter().enumerate() {
                let dim = tk.law.load_dim();
                let at = self.at(slot, tk.joint, 0);
                let from = &coupling[first_row[k] * nt..][..dim * nt];
                if in_order {
                    self.coupling[at..][..dim * nt].copy_from_slice(from);
                    continue;
                }
                for (to, from) in self.coupling[at..][..dim * jn]
                    .chunks_exact_mut(jn)
                    .zip(from.chunks_exact(nt))
                {
                    for (t, b) in terms.iter().zip(from) {
                        to[t.joint] = *b;
                    }
                }
            }
            let unsign = &mut self.unsign[slot * jn..][..jn];
            for t in terms {
                unsign[t.joint] = 1.0 / signs[t.joint];
            }
            self.coupled[slot] = true;
            return;
        }
        // With joints at rest: the unsigned columns, the terms' from W (divided by their signs), the
        // resting joints' (whose directions are unsigned) solved here, and Bₖⱼ = Lₖ · column j
        // for every recorded pair.
        let (w, lu) = (columns.w, columns.lu);
        let recorded = terms.len() + resting.len();
        self.columns.clear();
        self.columns.resize(recorded * n, 0.0);
        for (k, t) in terms.iter().enumerate() {
            let s = signs[t.joint];
            let (to, from) = (
                &mut self.columns[k * n..(k + 1) * n],
                &w.as_slice()[k * n..],
            );
            for (c, wc) in to.iter_mut().zip(from) {
                *c = wc / s;
            }
        }
        if self.column.len() != n {
            self.column = DVector::zeros(n);
        }
        for (k, t) in resting.iter().enumerate() {
            self.column.fill(0.0);
            for &(i, d) in &t.geometry.dir {
                self.column[i] += d;
            }
            lu.solve_transpose(&mut self.column);
            let at = (terms.len() + k) * n;
            self.columns[at..at + n].copy_from_slice(self.column.as_slice());
        }
        for tk in terms.iter().chain(resting) {
            for (r, row) in tk.geometry.load.iter().enumerate().take(tk.law.load_dim()) {
                let at = self.at(slot, tk.joint, r);
                for (tj, col) in terms
                    .iter()
                    .chain(resting)
                    .zip(self.columns.chunks_exact(n))
                {
                    let mut sum = 0.0;
                    for &(c, v) in row {
                        sum += v * col[c];
                    }
                    self.coupling[at + tj.joint] = sum;
                }
            }
        }
        for t in terms.iter().chain(resting) {
            self.unsign[slot * self.joints + t.joint] = 1.0;
        }
        self.coupled[slot] = true;
    }

    /// Newest consecutive samples that recorded `joint`'s loads.
    fn count(&self, joint: usize) -> usize {
        match self.run[joint] {
            (last, run) if last == self.samples => run.min(self.len),
            _ => 0,
        }
    }

    /// Offset of `joint` in `slot` of [`Self::load`] and [`Self::magnitude`].
    fn recorded(&self, slot: usize, joint: usize) -> usize {
        slot * self.run.len() + joint
    }

    /// Lagrange weights at `time` of the `count` newest samples (a polynomial through them).
    fn weights(&self, count: usize, time: f64) -> [f64; HISTORY] {
        let mut slots = [0; HISTORY];
        for (age, s) in slots.iter_mut().enumerate() {
            *s = self.slot(age);
        }
        weights_at(&self.time, &slots, count, time)
    }

    /// Newton's warm start: the friction magnitudes f̂ₖ of this sample's terms predicted from the
    /// newest consecutive samples that had term k's loads (none: f̂ₖ = 0, the frictionless start
    /// for that term); nothing of this sample but its frictionless solution λ₀ = φ_q⁻ᵀb, the
    /// friction directions and their `signs` goes into them. With the couplings (and
    /// `frictionless`, its loads Lλ₀ with each term's first row,
    /// [`crate::solve::Workspace::frictionless_loads`]): the magnitudes that solve the predicted
    /// equations ([`Predicted`]);
    /// else hₖ at the extrapolated loads. The solver starts from λ = φ_q⁻ᵀ(b + Σ dₖ f̂ₖ)
    /// ([`crate::solve::Start::Magnitudes`]).
    pub(super) fn predict(
        &mut self,
        terms: &[FrictionTerm],
        signs: &[f64],
        time: f64,
        frictionless: Option<(&[f64], &[usize])>,
    ) -> &[f64] {
        let coupled = (0..self.len).all(|age| self.coupled[self.slot(age)]);
        let frictionless = frictionless.filter(|(_, first)| first.len() == terms.len());
        if let Some(loads) = frictionless.filter(|_| coupled && self.joints > 0) {
            self.predict_magnitudes(terms, signs, time, loads);
            return &self.predicted.magnitude;
        }
        let guess = &mut self.predicted.magnitude;
        guess.clear();
        guess.resize(terms.len(), 0.0);
        // Most terms have loads in every recorded sample: their weights are computed once.
        let full = self.weights(self.len, time);
        for (k, t) in terms.iter().enumerate() {
            let count = self.count(t.joint);
            if count == 0 {
                continue;
            }
            let w = if count == self.len {
                full
            } else {
                self.weights(count, time)
            };
            let dim = t.law.load_dim();
            let mut y = [0.0; MAX_LOAD];
            for (i, &wi) in w.iter().enumerate().take(count) {
                let yi = &self.load[self.recorded(self.slot(i), t.joint)];
                for (y, yi) in y[..dim].iter_mut().zip(yi) {
                    *y += wi * yi;
                }
            }
            if !y.iter().all(|v| v.is_finite()) {
                continue;
            }
            self.predicted.magnitude[k] = t.law.value(&y[..dim]) + t.constant;
        }
        &self.predicted.magnitude
    }

    /// Solves the predicted equations of this sample for the friction magnitudes into
    /// `self.predicted.magnitude` (see [`Predicted`]).
    #[inline(never)]
    fn predict_magnitudes(
        &mut self,
        terms: &[FrictionTerm],
        signs: &[f64],
        time: f64,
        (load0, first_row): (&[f64], &[usize]),
    ) {
        let len = self.len;
        let mut slots = [0; HISTORY];
        for (age, s) in slots.iter_mut().enumerate() {
            *s = self.slot(age);
        }
        let nt = terms.len();
        self.predicted.count.clear();
        for t in terms {
            let count = self.count(t.joint);
            self.predicted.count.push(count);
        }
        // The weights of all samples (the common case) once, of fewer where a term has fewer.
        let full = weights_at(&self.time, &slots, len, time);
        let times = &self.time;
        let weights = |c: usize| {
            if c == len {
                full
            } else {
                weights_at(times, &slots, c, time)
            }
        };
        let nj = self.run.len();
        let p = &mut self.predicted;
        // Sized to the terms, not cleared: every entry the solve reads is written below (a term
        // without history has its magnitude and single pass 0, and its loads are not read; a pair
        // with it has coupling 0).
        p.magnitude.resize(nt, 0.0);
        p.first.resize(nt, 0.0);
        p.coupling.resize(nt * MAX_LOAD * nt, 0.0);
        p.active.clear();
        for (k, t) in terms.iter().enumerate() {
            let count = p.count[k];
            p.active.push(count > 0);
            p.first[k] = 0.0;
            if count == 0 {
                p.magnitude[k] = 0.0;
                continue;
            }
            // f̂ₖ extrapolated: the first guess.
            let w = weights(count);
            let mut guess = 0.0;
            // (Over all of 0..HISTORY with the count as a condition: unrolled.)
            for i in 0..HISTORY {
                if i < count {
                    guess += w[i] * self.magnitude[slots[i] * nj + t.joint];
                }
            }
            p.magnitude[k] = guess;
        }
        // B̂ₖⱼ over the samples the two joints have in common, with this sample's sign of j. The
        // common case, both with every sample of a full ring, weighs the ring's slots in place.
        let mut by_slot = [0.0; HISTORY];
        for (age, &s) in slots.iter().enumerate().take(len) {
            by_slot[s] = full[age];
        }
        let every = len == HISTORY && p.count.iter().all(|&c| c == HISTORY);
        if every && nt == self.joints && terms.iter().enumerate().all(|(j, t)| t.joint == j) {
            // A term on every joint, in order: each slot's couplings are laid out as B̂.
            extrapolate(
                &mut p.coupling,
                (&self.coupling, &self.unsign),
                terms,
                &signs[..nt],
                &by_slot,
            );
            p.solve(terms, (load0, first_row));
            return;
        }
        // Each term's joint and sign, read once (not through the terms in the pair loop).
        p.joint_sign.clear();
        p.joint_sign
            .extend(terms.iter().map(|t| (t.joint, signs[t.joint])));
        let block = self.joints * MAX_LOAD * self.joints;
        for (k, tk) in terms.iter().enumerate() {
            if p.count[k] == 0 {
                continue;
            }
            for r in 0..tk.law.load_dim().min(MAX_LOAD) {
                let row = &mut p.coupling[(k * MAX_LOAD + r) * nt..][..nt];
                let at = (tk.joint * MAX_LOAD + r) * self.joints;
                let entry = |s: usize, joint: usize| {
                    self.unsign[s * self.joints + joint] * self.coupling[s * block + at + joint]
                };
                for (j, (x, &(joint, sign))) in row.iter_mut().zip(&p.joint_sign).enumerate() {
                    let count = p.count[k].min(p.count[j]);
                    if count == 0 {
                        *x = 0.0;
                        continue;
                    }
                    let sum: f64 = if count == HISTORY {
                        (0..HISTORY).map(|s| by_slot[s] * entry(s, joint)).sum()
                    } else {
                        let w = weights(count);
                        (0..count).map(|i| w[i] * entry(slots[i], joint)).sum()
                    };
                    *x = sign * sum;
                }
            }
        }
        p.solve(terms, (load0, first_row));
    }
}

/// B̂ = Σₛ wₛBₛ (`w` by slot, Bₛ the recorded couplings times their `unsign`) with this sample's
/// `sign` of each column into `out`, for a term on every joint, in order: each slot's block of
/// `coupling` is then laid out as B̂ (row r of term k at row k·MAX_LOAD + r), and the rows past a
/// term's load are skipped. Summed over the slots in order, as the pair loop sums.
fn extrapolate(
    out: &mut [f64],
    (coupling, unsign): (&[f64], &[f64]),
    terms: &[FrictionTerm],
    sign: &[f64],
    w: &[f64; HISTORY],
) {
    // Compiled for each small number of terms (constant bounds: unrolled, free of bounds
    // checks), generic beyond.
    match terms.len() {
        1 => extrapolate_sized::<1>(out, (coupling, unsign), terms, sign, w),
        2 => extrapolate_sized::<2>(out, (coupling, unsign), terms, sign, w),
        3 => extrapolate_sized::<3>(out, (coupling, unsign), terms, sign, w),
        4 => extrapolate_sized::<4>(out, (coupling, unsign), terms, sign, w),
        _ => extrapolate_sized::<0>(out, (coupling, unsign), terms, sign, w),
    }
}

/// [`extrapolate`] for NT terms (0: any number).
#[inline(always)]
fn extrapolate_sized<const NT: usize>(
    out: &mut [f64],
    (coupling, unsign): (&[f64], &[f64]),
    terms: &[FrictionTerm],
    sign: &[f64],
    w: &[f64; HISTORY],
) {
    let nt = if NT > 0 { NT } else { terms.len() };
    let block = nt * MAX_LOAD * nt;
    let c: [&[f64]; HISTORY] = std::array::from_fn(|s| &coupling[s * block..][..block]);
    // For a fixed size, the unsigning factors in a fixed-size array (the constant bounds then
    // reach the loop below: unrolled).
    let mut small = [[0.0; SMALL_SOLVE_MAX]; HISTORY];
    if NT > 0 {
        for (s, u) in small.iter_mut().enumerate() {
            u[..NT].copy_from_slice(&unsign[s * NT..][..NT]);
        }
    }
    let u = |s: usize, j: usize| {
        if NT > 0 {
            small[s][j]
        } else {
            unsign[s * nt + j]
        }
    };
    let (out, sign) = (&mut out[..block], &sign[..nt]);
    for (k, t) in terms[..nt].iter().enumerate() {
        for r in 0..t.law.load_dim().min(MAX_LOAD) {
            let at = (k * MAX_LOAD + r) * nt;
            let row = &mut out[at..][..nt];
            let rows: [&[f64]; HISTORY] = std::array::from_fn(|s| &c[s][at..][..nt]);
            for j in 0..nt {
                let mut sum = 0.0;
                for s in 0..HISTORY {
                    sum += w[s] * (u(s, j) * rows[s][j]);
                }
                row[j] = sign[j] * sum;
            }
        }
    }
}

/// Lagrange weights at `at` of the `count` newest samples, whose slots by age are `slots` (a
/// polynomial through them).
fn weights_at(
    time: &[f64; HISTORY],
    slots: &[usize; HISTORY],
    count: usize,
    at: f64,
) -> [f64; HISTORY] {
    // The times by age first: the products below then index a plain array.
    let mut t = [0.0; HISTORY];
    for (t, &s) in t.iter_mut().zip(slots) {
        *t = time[s];
    }
    let count = count.min(HISTORY);
    let mut w = [1.0; HISTORY];
    for i in 0..count {
        for j in 0..count {
            if j != i {
                w[i] *= (at - t[j]) / (t[i] - t[j]);
            }
        }
    }
    w
}

/// The predicted equations of a sample: ŷₖ = Lₖλ₀ + Σⱼ B̂ₖⱼfⱼ and fₖ = hₖ(ŷₖ) + cₖ, with B̂ₖⱼ
/// the couplings extrapolated from the previous samples (with this sample's friction signs) and
/// λ₀ = φ_q⁻ᵀb this sample's frictionless solution. They are the sample's own equations
/// (`solve::magnitudes`) with the couplings Bₖⱼ = Lₖφ_q⁻ᵀdⱼ replaced by a prediction: no
/// friction enters a solve of this sample for them, so solving them is part of the warm start and
/// not an iteration (which is a solve of the sample's own equations), as a predictor-corrector's
/// predictor is not a corrector step. A single pass (f at the loads of the extrapolated
/// magnitudes) leaves an error that grows with μ: where the friction moments shift a small
/// normal force by a comparable amount, Newton then needs a second step. Solved, only the error
/// of B̂ is left, and Newton's count no longer grows with μ.
///
/// They are solved by Newton on the magnitudes, F(f) = f − h(Lλ₀ + B̂f) − c = 0: a system of
/// one unknown per friction term, on coefficients computed once (a fixed point contracts only
/// at a rate near μ and needs tens of passes). Where it does not converge (a kink of a law, or
/// friction near self-locking in the prediction) the single pass is kept.
#[derive(Debug, Clone)]
struct Predicted {
    /// Per term: the newest consecutive samples with its loads.
    count: Vec<usize>,
    /// Per term: its joint and that joint's velocity sign.
    joint_sign: Vec<(usize, f64)>,
    /// Per term, load row and term j: B̂ₖⱼ (term-major, then row, then j).
    coupling: Vec<f64>,
    /// Per term: whether it has history (without, fₖ = 0: the frictionless start for it).
    active: Vec<bool>,
    /// Per term: the predicted magnitude.
    magnitude: Vec<f64>,
    /// Per term: the single pass's magnitude (the fallback; 0 for a term without history).
    first: Vec<f64>,
    /// Per term: the predicted loads at the current magnitudes.
    load: Vec<[f64; MAX_LOAD]>,
    /// Newton's matrix ∂F/∂f, padded with the identity to the number of joints (the most terms
    /// a sample can have), so that one factorisation object serves every sample.
    lu: Lu,
    /// F(f), then Newton's step.
    step: DVector<f64>,
}

/// Up to this many terms Newton's matrix on the predicted equations is a fixed-size one.
const SMALL: usize = SMALL_SOLVE_MAX;
/// Most Newton steps on the predicted equations (from the extrapolated magnitudes it mostly
/// needs one).
const PREDICTION_STEPS: usize = 6;
/// Relative size of F at which Newton on the predicted equations stops. Solving them further
/// does not improve the start: the prediction's own error (that of B̂) is larger. Measured on the
/// slider-crank (`examples/profile_targets --samples MU`): the iteration counts for μ = 0.05 …
/// 0.5 are the same for every tolerance from 1e-13 to 1e-4; at 1e-3 one sample more iterates.
const PREDICTION_TOL: f64 = 1e-6;

impl Predicted {
    fn new(joints: usize) -> Self {
        Self {
            count: Vec::with_capacity(joints),
            joint_sign: Vec::with_capacity(joints),
            coupling: Vec::with_capacity(joints * MAX_LOAD * joints),
            active: Vec::with_capacity(joints),
            magnitude: Vec::with_capacity(joints),
            first: Vec::with_capacity(joints),
            load: vec![[0.0; MAX_LOAD]; joints],
            lu: Lu::new(joints),
            step: DVector::zeros(joints),
        }
    }

    /// Solves from the extrapolated magnitudes in `self.magnitude`, or keeps the single pass.
    /// `frictionless`: the loads Lλ₀, term k's row r at `first_row[k] + r` (as the solver formed
    /// them, [`crate::solve::Workspace::frictionless_loads`]).
    #[inline(never)]
    fn solve(&mut self, terms: &[FrictionTerm], frictionless: (&[f64], &[usize])) {
        // Compiled for each small number of terms (constant loop bounds: unrolled, free of bounds
        // checks), generic beyond. Callgrind, targets' slider-crank (4 terms, 1.3 Newton steps a
        // sample): 4.8k instructions a sample with size-generic loops, 2.5k so.
        match terms.len() {
            1 => self.solve_sized::<1>(terms, frictionless),
            2 => self.solve_sized::<2>(terms, frictionless),
            3 => self.solve_sized::<3>(terms, frictionless),
            4 => self.solve_sized::<4>(terms, frictionless),
            _ => self.solve_sized::<0>(terms, frictionless),
        }
    }

    /// [`Self::solve`] for NT terms (0: any number).
    #[inline(always)]
    fn solve_sized<const NT: usize>(
        &mut self,
        terms: &[FrictionTerm],
        (load0, first_row): (&[f64], &[usize]),
    ) {
        let nt = if NT > 0 { NT } else { terms.len() };
        let terms = &terms[..nt];
        debug_assert!(nt <= self.lu.dim(), "at most one term a joint");
        let Self {
            coupling,
            active,
            magnitude,
            first,
            load,
            lu,
            step,
            ..
        } = self;
        let (active, magnitude) = (&active[..nt], &mut magnitude[..nt]);
        let (load, first) = (&mut load[..nt], &mut first[..nt]);
        let first_row = &first_row[..nt];
        let coupling = &coupling[..nt * MAX_LOAD * nt];
        // F's entries (past the terms, the dense matrix's identity padding is zero).
        let len = if nt <= SMALL { nt } else { step.len() };
        for iteration in 0..=PREDICTION_STEPS {
            // F(f) into `step`, with each term's predicted loads kept for the matrix. Each term is
            // measured against its own magnitude: moments and forces mix in F, and a common scale
            // would make the stop depend on the length unit.
            let (mut converged, mut finite) = (true, true);
            let f = &mut step.as_mut_slice()[..len];
            f.fill(0.0);
            for (k, t) in terms.iter().enumerate() {
                if !active[k] {
                    continue;
                }
                // ŷₖ = Lₖλ₀ + Σⱼ B̂ₖⱼ fⱼ, kept for the matrix (its first `dim` entries: the
                // rest is read by nothing).
                let dim = t.law.load_dim().min(MAX_LOAD);
                let (y, b) = (&mut load[k], &load0[first_row[k]..][..dim]);
                for r in 0..dim {
                    let c = &coupling[(k * MAX_LOAD + r) * nt..][..nt];
                    let mut sum = b[r];
                    for j in 0..nt {
                        sum += c[j] * magnitude[j];
                    }
                    y[r] = sum;
                }
                let h = t.law.value(&y[..dim]) + t.constant;
                if iteration == 0 {
                    // The single pass: h at the extrapolated magnitudes' loads.
                    first[k] = h;
                }
                f[k] = magnitude[k] - h;
                if !h.is_finite() {
                    finite = false;
                    break;
                }
                converged &= f[k].abs() <= PREDICTION_TOL * h.abs();
            }
            if !finite || iteration == PREDICTION_STEPS {
                break;
            }
            if converged {
                // f ← h(ŷ(f)): one pass more (at the first step, the single pass).
                for k in 0..nt {
                    magnitude[k] -= f[k];
                }
                return;
            }
            // ∂F/∂f = I − ∇hₖ(ŷₖ)·B̂ₖⱼ, column-major.
            let small = nt <= SMALL;
            let m = if small { nt } else { lu.dim() };
            let mut fixed = [0.0; SMALL * SMALL];
            let a = if small {
                for k in 0..nt {
                    fixed[k * nt + k] = 1.0;
                }
                &mut fixed[..nt * nt]
            } else {
                let a = lu.matrix_mut();
                a.fill_with_identity();
                a.as_mut_slice()
            };
            let mut grad = [0.0; MAX_LOAD];
            for (k, t) in terms.iter().enumerate() {
                if !active[k] {
                    continue;
                }
                let dim = t.law.load_dim().min(MAX_LOAD);
                t.law.gradient(&load[k][..dim], &mut grad);
                for r in 0..dim {
                    let (g, c) = (grad[r], &coupling[(k * MAX_LOAD + r) * nt..][..nt]);
                    for j in 0..nt {
                        a[j * m + k] -= g * c[j];
                    }
                }
            }
            if small {
                if !solve_small(&mut fixed[..nt * nt], &mut f[..nt]) {
                    break;
                }
            } else {
                if !lu.factor_in_place() {
                    break;
                }
                lu.solve(step);
            }
            let f = step.as_slice();
            for k in 0..nt {
                magnitude[k] -= f[k];
            }
        }
        // Not converged: the single pass (the frictionless start where even it is not finite).
        let all_finite = self.first.iter().all(|f| f.is_finite());
        for ((f, &a), &first) in self.magnitude.iter_mut().zip(&self.active).zip(&self.first) {
            *f = if a && all_finite { first } else { 0.0 };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::{FrictionGeometry, Jacobian};
    use crate::friction::LoadLaw;
    use crate::solve::{self, Method, Problem, Workspace};

    /// Records `samples` (each time, λ, b and the velocity sign of the friction, ±1) of `terms`
    /// (directions unsigned) on φ_q = `jac` into a history, with the couplings the solver's
    /// magnitude form computes (`coupled`) or without, and predicts the magnitudes at `at` (time,
    /// b, sign).
    fn predict_after(
        jac: &Jacobian,
        terms: &[FrictionTerm],
        samples: &[(f64, DVector<f64>, DVector<f64>, f64)],
        at: (f64, DVector<f64>, f64),
        coupled: bool,
    ) -> Vec<f64> {
        let n = jac.nrows();
        let mut lu = Factorization::for_size(n);
        assert!(lu.factor_jacobian(jac, false));
        let joints = terms.iter().map(|t| t.joint + 1).max().unwrap_or(0);
        let moment_rows = vec![false; n];
        let problem = |b: DVector<f64>, s: f64| Problem {
            jac,
            b,
            terms: terms
                .iter()
                .map(|t| {
                    let mut t = t.clone();
                    for e in &mut t.geometry.dir {
                        e.1 *= s;
                    }
                    t
                })
                .collect(),
            moment_rows: &moment_rows,
            unreduced: None,
        };
        let mut ws = Workspace::new(n);
        let mut history = LoadHistory::new(joints);
        for (time, lambda, b, s) in samples {
            let p = problem(b.clone(), *s);
            let signs = vec![*s; joints];
            solve::prepare(&p, Method::Newton, &mut lu, &mut ws, None);
            let columns = ws.directions().zip(ws.couplings()).filter(|_| coupled).map(
                |(w, (coupling, first_row))| Columns {
                    w,
                    coupling,
                    first_row,
                    lu: &mut lu,
                },
            );
            history.record(&p.terms, &[], &signs, *time, lambda, None, columns);
        }
        let p = problem(at.1, at.2);
        solve::prepare(&p, Method::Newton, &mut lu, &mut ws, None);
        history
            .predict(&p.terms, &vec![at.2; joints], at.0, ws.frictionless_loads())
            .to_vec()
    }

    /// A journal (y = (F₁, F₂), f = r‖y‖) on 3 unknowns with a fixed φ_q (so the couplings
    /// extrapolate exactly): samples whose b jumps about (the load turns by a non-polynomial
    /// angle) and whose load size, and so the friction magnitude, is not a polynomial in time
    /// either, with the friction moment feeding back into the load (φ_q couples them). Solved
    /// through the couplings, the predicted equations give the magnitude exactly; the loads
    /// extrapolated as they are, far off.
    #[test]
    fn warm_start_follows_a_jumping_load_through_the_sensitivities() {
        let arm = 0.2;
        let term = FrictionTerm {
            joint: 0,
            geometry: FrictionGeometry {
                dir: vec![(2, 1.0)],
                load: vec![vec![(0, 1.0), (1, 0.5)], vec![(1, 1.0)]],
            },
            law: LoadLaw::Journal { arm },
            constant: 0.0,
        };
        let mut jac = Jacobian::new(3);
        for row in [[2.0, 0.3, -0.1], [0.4, 1.5, 0.2], [-0.2, 0.1, 1.0]] {
            for (c, v) in row.into_iter().enumerate() {
                jac.push(c, v);
            }
            jac.end_row();
        }
        // Sample t: λ with the load y = (λ₀ + λ₁/2, λ₁) of size 10 + 3 sin 2.3t at the angle 7t²,
        // λ₂ jumping too, and the b that makes it the solution with the friction's sign `s`:
        // φ_qᵀλ = b + s d f.
        let sample = |t: f64, s: f64| {
            let (size, angle) = (10.0 + 3.0 * (2.3 * t).sin(), 7.0 * t * t);
            let y1 = size * angle.sin();
            let lambda = DVector::from_vec(vec![
                size * angle.cos() - 0.5 * y1,
                y1,
                30.0 * (3.0 * t).cos(),
            ]);
            let mut b = DVector::zeros(3);
            jac.mul_transpose(1.0, lambda.as_slice(), 0.0, b.as_mut_slice());
            b[2] -= s * arm * size;
            (t, lambda, b, s)
        };
        let terms = std::slice::from_ref(&term);
        let t = HISTORY as f64;
        let exact = arm * (10.0 + 3.0 * (2.3 * t).sin());
        // The friction turning one way throughout, and reversing between the recorded samples
        // and again at the predicted one: the couplings are kept without the sign.
        // A stiction ramp's fractional signs too: the couplings are divided by them, not
        // multiplied (which only undoes ±1).
        for signs in [
            [1.0; HISTORY + 1],
            [1.0, 1.0, -1.0, -1.0, 1.0],
            [0.5; HISTORY + 1],
            [0.5, 0.8, -0.3, 1.0, 0.6],
        ] {
            let samples: Vec<_> = (0..HISTORY).map(|i| sample(i as f64, signs[i])).collect();
            let (_, _, b, s) = sample(t, signs[HISTORY]);
            let moved = predict_after(&jac, terms, &samples, (t, b.clone(), s), true)[0];
            assert!(
                (moved - exact).abs() < 1e-12 * exact,
                "{signs:?}: {moved} vs {exact}"
            );
            // The journal as the second of two joints: recorded and extrapolated by the loops
            // over the pairs of joints (not those for a term on every joint), the same start.
            let second = FrictionTerm {
                joint: 1,
                ..term.clone()
            };
            let at = (t, b.clone(), s);
            let apart = predict_after(&jac, std::slice::from_ref(&second), &samples, at, true)[0];
            assert_eq!(apart.to_bits(), moved.to_bits(), "{apart} vs {moved}");
            let plain = predict_after(&jac, terms, &samples, (t, b, s), false)[0];
            assert!((plain - exact).abs() > 0.1 * exact, "{plain} vs {exact}");
        }
    }

    /// As above with six journals on twelve unknowns, every friction moment feeding the other
    /// joints' loads: more terms than the fixed-size Newton of the predicted equations takes, so
    /// the general one (the dense `Lu`) solves them. With exact couplings the only error left
    /// is the stop (|fₖ − hₖ| ≤ 1e-6·|hₖ|, reached by Newton's quadratic steps, then one more
    /// pass): far below 1e-10 here (2e-12), where one pass is 1.5 % off.
    #[test]
    fn the_predicted_equations_of_many_terms_are_solved_exactly() {
        let (n, joints, arm) = (12, 6, 0.05);
        let terms: Vec<FrictionTerm> = (0..joints)
            .map(|k| FrictionTerm {
                joint: k,
                geometry: FrictionGeometry {
                    dir: vec![((2 * k + 3) % n, 1.0), ((2 * k + 6) % n, -0.4)],
                    load: vec![vec![(2 * k, 1.0)], vec![(2 * k + 1, 1.0)]],
                },
                law: LoadLaw::Journal { arm },
                constant: 0.0,
            })
            .collect();
        let mut jac = Jacobian::new(n);
        for r in 0..n {
            for c in 0..n {
                let v = if r == c {
                    3.0
                } else {
                    0.3 * (((7 * r + 3 * c) % 11) as f64 / 11.0 - 0.5)
                };
                jac.push(c, v);
            }
            jac.end_row();
        }
        let size = |k: usize, t: f64| 10.0 + k as f64 + 3.0 * (2.3 * t + k as f64).sin();
        // Sample t: each joint's load of `size` at a jumping angle, and the b that makes λ the
        // solution: φ_qᵀλ = b + Σ dₖ r|yₖ|.
        let sample = |t: f64| {
            let mut lambda = DVector::zeros(n);
            let mut b = DVector::zeros(n);
            for (k, term) in terms.iter().enumerate() {
                let angle = 7.0 * t * t + k as f64;
                lambda[2 * k] = size(k, t) * angle.cos();
                lambda[2 * k + 1] = size(k, t) * angle.sin();
                for &(i, d) in &term.geometry.dir {
                    b[i] -= d * arm * size(k, t);
                }
            }
            jac.mul_transpose(1.0, lambda.as_slice(), 1.0, b.as_mut_slice());
            (t, lambda, b, 1.0)
        };
        let samples: Vec<_> = (0..HISTORY).map(|i| sample(i as f64)).collect();
        let t = HISTORY as f64;
        let predicted = predict_after(&jac, &terms, &samples, (t, sample(t).2, 1.0), true);
        let mut err: f64 = 0.0;
        for (k, f) in predicted.iter().enumerate() {
            let exact = arm * size(k, t);
            err = err.max((f - exact).abs() / exact);
        }
        assert!(err < 1e-10, "{predicted:?}: {err:e}");
    }
}
