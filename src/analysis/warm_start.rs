//! Newton's warm start: the friction of a sample predicted from the previous samples.
//!
//! The start is one solve with this sample's φ_q, as the frictionless start is, of
//! φ_qᵀλ = b + Σ dₖf̂ₖ; everything here is about the predicted magnitudes f̂ₖ. [`LoadHistory`]
//! records what each converged sample leaves (loads, magnitudes, load sensitivities);
//! [`Predicted`] solves the next sample's equations with those sensitivities extrapolated.

use crate::linalg::{solve_small, Factorization, Lu, SMALL_SOLVE_MAX};
use crate::solve::{Evaluated, FrictionTerm, Problem, MAX_LOAD};
use nalgebra::DVector;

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
/// recorded sample also keeps its load sensitivity Gₖ = Lₖφ_q⁻ᵀ (the rows φ_q⁻¹lᵣ: one solve of
/// a load row, no friction in it, with that sample's factorisation). A converged sample has
/// yₖ = Gₖ(b + Σ dⱼfⱼ), so the loads are predicted as ŷₖ = Ĝₖ(b + Σ dⱼf̂ⱼ) with this sample's b
/// and friction directions dⱼ (a reversal flips them) and the extrapolated sensitivity Ĝₖ, and
/// the magnitudes solve these predicted equations ([`Predicted`]): only the slowly turning
/// geometry is left to the polynomial. The sensitivities are kept for small dense systems (at most
/// [`SENSITIVITY_MAX`] unknowns: the rows cost a solve each) without redundant constraints (whose
/// reduced unknowns are not comparable between samples); elsewhere the loads themselves are
/// extrapolated.
#[derive(Debug, Clone)]
pub(super) struct LoadHistory {
    /// Sample time of each slot.
    time: [f64; HISTORY],
    /// Per joint and slot: the load vector and friction magnitude, when the joint had a term or
    /// was at rest.
    load: Vec<[Option<Recorded>; HISTORY]>,
    /// Unknowns of the equations when the sensitivities are kept, else 0.
    n: usize,
    /// Per slot: whether it has the sensitivities.
    sensitive: [bool; HISTORY],
    /// Per joint, slot and load row: φ_q⁻¹lᵣ, n entries each (joint-major, then slot, then row).
    sensitivity: Vec<f64>,
    /// Scratch of the predicted equations ([`Predicted`]), sized once.
    predicted: Predicted,
    /// Slots filled (at most HISTORY); the newest is `newest`.
    len: usize,
    newest: usize,
}

/// a·b over a's length (a plain loop: the compiler keeps it free of bounds checks).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let b = &b[..a.len()];
    let mut sum = 0.0;
    for i in 0..a.len() {
        sum += a[i] * b[i];
    }
    sum
}

/// A joint's load vector and friction magnitude in one recorded sample.
type Recorded = ([f64; MAX_LOAD], f64);

/// Largest number of unknowns for which [`LoadHistory`] keeps the load sensitivities.
const SENSITIVITY_MAX: usize = 40;

impl LoadHistory {
    /// A history for `joints` joints and equations of `n` unknowns.
    pub(super) fn new(joints: usize, n: usize) -> Self {
        let n = if n <= SENSITIVITY_MAX { n } else { 0 };
        Self {
            time: [0.0; HISTORY],
            load: vec![[None; HISTORY]; joints],
            n,
            sensitive: [false; HISTORY],
            sensitivity: vec![0.0; joints * HISTORY * MAX_LOAD * n],
            predicted: Predicted::new(joints, n),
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

    /// Offset of φ_q⁻¹lᵣ of `joint`'s load row `r` in `slot` in [`Self::sensitivity`].
    fn at(&self, joint: usize, slot: usize, r: usize) -> usize {
        ((joint * HISTORY + slot) * MAX_LOAD + r) * self.n
    }

    /// Records the converged loads and magnitudes of this sample's terms and of the joints at rest
    /// (`resting`: their friction is not in the solution, but their loads are, and the next
    /// samples' terms continue them), and with `lu` (the LU of this sample's φ_q; None where the
    /// sensitivities do not apply: a reduced or large system) their sensitivities. `evaluated`:
    /// the solver's last residual evaluation of `terms` when it was at `lambda`
    /// ([`Workspace::evaluated_at`](crate::solve::Workspace::evaluated_at)), whose loads and law
    /// values are then taken as they are (the same arithmetic at the same λ).
    // Not inlined: one call a sample, and callgrind then reports it apart from `solve_sample`.
    #[inline(never)]
    pub(super) fn record(
        &mut self,
        terms: &[FrictionTerm],
        resting: &[FrictionTerm],
        time: f64,
        lambda: &DVector<f64>,
        evaluated: Option<&[Evaluated]>,
        lu: Option<&mut Factorization>,
    ) {
        self.newest = (self.newest + 1) % HISTORY;
        self.len = (self.len + 1).min(HISTORY);
        let slot = self.newest;
        self.time[slot] = time;
        for l in &mut self.load {
            l[slot] = None;
        }
        let evaluated = evaluated.filter(|e| e.len() == terms.len());
        for (k, t) in terms.iter().enumerate() {
            let mut y = [0.0; MAX_LOAD];
            let h = t.load_and_value(k, lambda.as_slice(), evaluated, &mut y);
            self.load[t.joint][slot] = Some((y, h + t.constant));
        }
        for t in resting {
            let mut y = [0.0; MAX_LOAD];
            let h = t.load_and_value(0, lambda.as_slice(), None, &mut y);
            self.load[t.joint][slot] = Some((y, h + t.constant));
        }
        let n = self.n;
        self.sensitive[slot] = false;
        let Some(lu) = lu
            .and_then(Factorization::dense_mut)
            .filter(|lu| n > 0 && lambda.len() == n && lu.dim() == n)
        else {
            return;
        };
        // Each term's load rows lᵣ, written where their sensitivities φ_q⁻¹lᵣ are kept (one after
        // another), and solved there in one sweep.
        for t in terms.iter().chain(resting) {
            let dim = t.law.load_dim();
            let at = self.at(t.joint, slot, 0);
            let rows = &mut self.sensitivity[at..at + dim * n];
            rows.fill(0.0);
            for (r, row) in t.geometry.load.iter().enumerate().take(dim) {
                for &(c, v) in row {
                    rows[r * n + c] += v;
                }
            }
            lu.solve_many(rows);
        }
        self.sensitive[slot] = true;
    }

    /// Newest consecutive samples that recorded `joint`'s loads.
    fn count(&self, joint: usize) -> usize {
        (0..self.len)
            .take_while(|&age| self.load[joint][self.slot(age)].is_some())
            .count()
    }

    /// Lagrange weights at `time` of the `count` newest samples (a polynomial through them).
    fn weights(&self, count: usize, time: f64) -> [f64; HISTORY] {
        let mut slots = [0; HISTORY];
        for (age, s) in slots.iter_mut().enumerate() {
            *s = self.slot(age);
        }
        weights_at(&self.time, &slots, count, time)
    }

    /// λ ← φ_q⁻ᵀ(b + Σ dₖ f̂ₖ) with `lu` (the LU of φ_q the kinematics left): with `warm`, Newton's
    /// warm start, one solve as the frictionless start is, with the magnitudes f̂ₖ predicted from
    /// the previous samples ([`Self::add_predicted_friction`]; nothing of this sample but b and
    /// the friction directions goes into them); without, the frictionless solution.
    pub(super) fn start(
        &mut self,
        p: &Problem,
        warm: bool,
        time: f64,
        lu: &mut Factorization,
        lambda: &mut DVector<f64>,
    ) {
        lambda.copy_from(&p.b);
        if warm {
            self.add_predicted_friction(&p.terms, time, &p.b, lambda);
        }
        lu.solve_transpose(lambda);
    }

    /// Adds Σ dₖ f̂ₖ to `rhs`, with f̂ₖ the friction magnitudes predicted from the newest
    /// consecutive samples that had term k's loads (none: f̂ₖ = 0, the frictionless start for
    /// that term). `b` is this sample's right-hand side without the friction terms. With the
    /// sensitivities: the magnitudes that solve the predicted equations ([`Predicted`]); else
    /// hₖ at the extrapolated loads.
    pub(super) fn add_predicted_friction(
        &mut self,
        terms: &[FrictionTerm],
        time: f64,
        b: &DVector<f64>,
        rhs: &mut DVector<f64>,
    ) {
        let n = self.n;
        let sensitive =
            n > 0 && b.len() == n && (0..self.len).all(|age| self.sensitive[self.slot(age)]);
        if sensitive {
            self.predict_magnitudes(terms, time, b);
            for (t, &f) in terms.iter().zip(&self.predicted.magnitude) {
                for &(i, d) in &t.geometry.dir {
                    rhs[i] += f * d;
                }
            }
            return;
        }
        // Most terms have loads in every recorded sample: their weights are computed once.
        let full = self.weights(self.len, time);
        for t in terms {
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
                let (yi, _) = self.load[t.joint][self.slot(i)]
                    .as_ref()
                    .expect("counted above");
                for (y, yi) in y[..dim].iter_mut().zip(yi) {
                    *y += wi * yi;
                }
            }
            if !y.iter().all(|v| v.is_finite()) {
                continue;
            }
            let f = t.law.value(&y[..dim]) + t.constant;
            for &(i, d) in &t.geometry.dir {
                rhs[i] += f * d;
            }
        }
    }

    /// Solves the predicted equations of this sample for the friction magnitudes into
    /// `self.predicted.magnitude` (see [`Predicted`]).
    #[inline(never)]
    fn predict_magnitudes(&mut self, terms: &[FrictionTerm], time: f64, b: &DVector<f64>) {
        let (n, len) = (self.n, self.len);
        let full = self.weights(len, time);
        let mut slots = [0; HISTORY];
        for (age, s) in slots.iter_mut().enumerate() {
            *s = self.slot(age);
        }
        // The ring's fields are read while the scratch is written (disjoint borrows).
        let (load, sensitivity) = (&self.load, &self.sensitivity);
        let p = &mut self.predicted;
        let nt = terms.len();
        p.magnitude.clear();
        p.magnitude.resize(nt, 0.0);
        p.active.clear();
        p.first.clear();
        p.coupling.clear();
        p.coupling.resize(nt * MAX_LOAD * nt, 0.0);
        p.base.clear();
        p.base.resize(nt, [0.0; MAX_LOAD]);
        let b = b.as_slice();
        for (k, t) in terms.iter().enumerate() {
            let recorded = &load[t.joint];
            let count = (0..len.min(HISTORY))
                .take_while(|&age| recorded[slots[age]].is_some())
                .count();
            p.active.push(count > 0);
            if count == 0 {
                continue;
            }
            let w = if count == len {
                full
            } else {
                weights_at(&self.time, &slots, count, time)
            };
            // f̂ₖ extrapolated: the first guess.
            let mut guess = 0.0;
            for i in 0..count {
                guess += w[i] * recorded[slots[i]].map_or(0.0, |(_, f)| f);
            }
            p.magnitude[k] = guess;
            // Ĝₖ = Σᵢ wᵢGₖ,ᵢ over the samples and ŷₖ = Ĝₖb + Σⱼ (Ĝₖdⱼ) fⱼ: the base and the
            // coupling coefficients, row by row. (Bounds the compiler can see: fewer checks.)
            let dim = t.law.load_dim().min(MAX_LOAD);
            let mut from: [&[f64]; HISTORY] = [&[]; HISTORY];
            for i in 0..count {
                let at = ((t.joint * HISTORY + slots[i]) * MAX_LOAD) * n;
                from[i] = &sensitivity[at..at + dim * n];
            }
            let rows = &mut p.rows[..dim * n];
            combine(&w, &from, count, rows);
            for r in 0..dim {
                let g = &rows[r * n..(r + 1) * n];
                p.base[k][r] = dot(g, b);
                let coupling = &mut p.coupling[(k * MAX_LOAD + r) * nt..][..nt];
                for j in 0..nt {
                    let mut sum = 0.0;
                    for &(i, d) in &terms[j].geometry.dir {
                        sum += g[i] * d;
                    }
                    coupling[j] = sum;
                }
            }
        }
        p.solve(terms);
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

/// g ← Σᵢ wᵢ·from[i] over the first `count` samples, in one pass (a sample's rows of a term are
/// contiguous, so this is a few element-wise multiply-adds the compiler vectorises), with the sums
/// in the order of one axpy a sample: ((w₀s₀ + w₁s₁) + w₂s₂) + w₃s₃.
fn combine(w: &[f64; HISTORY], from: &[&[f64]; HISTORY], count: usize, g: &mut [f64]) {
    let n = g.len();
    let s0 = &from[0][..n];
    if count == HISTORY {
        let (s1, s2, s3) = (&from[1][..n], &from[2][..n], &from[3][..n]);
        for x in 0..n {
            g[x] = w[0] * s0[x] + w[1] * s1[x] + w[2] * s2[x] + w[3] * s3[x];
        }
        return;
    }
    for x in 0..n {
        g[x] = w[0] * s0[x];
    }
    for (&wi, si) in w.iter().zip(from).take(count).skip(1) {
        axpy(wi, &si[..n], g);
    }
}

/// y ← y + a·x (a plain loop: the compiler keeps it free of bounds checks).
fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    let x = &x[..y.len()];
    for i in 0..y.len() {
        y[i] += a * x[i];
    }
}

/// The predicted equations of a sample: ŷₖ = Ĝₖ(b + Σⱼ dⱼfⱼ) and fₖ = hₖ(ŷₖ) + cₖ, with Ĝₖ the
/// load sensitivities extrapolated from the previous samples and this sample's b and friction
/// directions dⱼ. They are the sample's own equations with its solution operator replaced by a
/// prediction: no solve of this sample enters them, so solving them is part of the warm start and
/// not an iteration (which is a solve of the sample's own equations), as a predictor-corrector's
/// predictor is not a corrector step. A single pass (f at the loads of the extrapolated
/// magnitudes) leaves an error that grows with μ: where the friction moments shift a small
/// normal force by a comparable amount, Newton then needs a second step. Solved, only the error
/// of Ĝ is left, and Newton's count no longer grows with μ.
///
/// They are solved by Newton on the magnitudes, F(f) = f − h(Ĝ(b + Df)) − c = 0: a system of
/// one unknown per friction term, on coefficients computed once (a fixed point contracts only
/// at a rate near μ and needs tens of passes). Where it does not converge (a kink of a law, or
/// friction near self-locking in the prediction) the single pass is kept.
#[derive(Debug, Clone)]
struct Predicted {
    /// Ĝₖ of one term: its load rows, n entries each.
    rows: Vec<f64>,
    /// Per term: Ĝₖb.
    base: Vec<[f64; MAX_LOAD]>,
    /// Per term, load row and term j: Ĝₖdⱼ (term-major, then row, then j).
    coupling: Vec<f64>,
    /// Per term: whether it has history (without, fₖ = 0: the frictionless start for it).
    active: Vec<bool>,
    /// Per term: the predicted magnitude.
    magnitude: Vec<f64>,
    /// The single pass's magnitudes (the fallback).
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
/// does not improve the start: the prediction's own error (that of Ĝ) is larger. Measured on the
/// slider-crank (`examples/profile_targets --samples MU`): the iteration counts for μ = 0.05 …
/// 0.5 are the same for every tolerance from 1e-13 to 1e-4; at 1e-3 one sample more iterates.
const PREDICTION_TOL: f64 = 1e-6;

impl Predicted {
    fn new(joints: usize, n: usize) -> Self {
        Self {
            rows: vec![0.0; MAX_LOAD * n],
            base: Vec::with_capacity(joints),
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
    #[inline(never)]
    fn solve(&mut self, terms: &[FrictionTerm]) {
        // Compiled for each small number of terms (constant loop bounds: unrolled, free of bounds
        // checks), generic beyond. Callgrind, targets' slider-crank (4 terms, 1.3 Newton steps a
        // sample): 4.8k instructions a sample with size-generic loops, 2.5k so.
        match terms.len() {
            1 => self.solve_sized::<1>(terms),
            2 => self.solve_sized::<2>(terms),
            3 => self.solve_sized::<3>(terms),
            4 => self.solve_sized::<4>(terms),
            _ => self.solve_sized::<0>(terms),
        }
    }

    /// [`Self::solve`] for NT terms (0: any number).
    #[inline(always)]
    fn solve_sized<const NT: usize>(&mut self, terms: &[FrictionTerm]) {
        let nt = if NT > 0 { NT } else { terms.len() };
        let terms = &terms[..nt];
        debug_assert!(nt <= self.lu.dim(), "at most one term a joint");
        let Self {
            base,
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
        let (base, load) = (&base[..nt], &mut load[..nt]);
        let coupling = &coupling[..nt * MAX_LOAD * nt];
        for iteration in 0..=PREDICTION_STEPS {
            // F(f) into `step`, with each term's predicted loads kept for the matrix. Each term is
            // measured against its own magnitude: moments and forces mix in F, and a common scale
            // would make the stop depend on the length unit.
            let (mut converged, mut finite) = (true, true);
            let f = &mut step.as_mut_slice()[..];
            f.fill(0.0);
            for (k, t) in terms.iter().enumerate() {
                if !active[k] {
                    continue;
                }
                // ŷₖ = Ĝₖb + Σⱼ (Ĝₖdⱼ) fⱼ, kept for the matrix.
                let dim = t.law.load_dim().min(MAX_LOAD);
                let y = &mut load[k];
                *y = base[k];
                for r in 0..dim {
                    let c = &coupling[(k * MAX_LOAD + r) * nt..][..nt];
                    let mut sum = y[r];
                    for j in 0..nt {
                        sum += c[j] * magnitude[j];
                    }
                    y[r] = sum;
                }
                let h = t.law.value(&y[..dim]) + t.constant;
                if iteration == 0 {
                    // The single pass: h at the extrapolated magnitudes' loads.
                    first.push(h);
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
            // ∂F/∂f = I − ∇hₖ(ŷₖ)·Ĝₖdⱼ, column-major.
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
        let mut first = self.first.iter();
        for (f, &a) in self.magnitude.iter_mut().zip(&self.active) {
            *f = match (a, all_finite) {
                (true, true) => *first.next().expect("one per active term"),
                _ => 0.0,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::{FrictionGeometry, Jacobian};
    use crate::friction::LoadLaw;

    /// A journal (y = (F₁, F₂), f = r‖y‖) on 3 unknowns with a fixed φ_q (so the sensitivities
    /// extrapolate exactly): samples whose b jumps about (the load turns by a non-polynomial
    /// angle) and whose load size, and so the friction magnitude, is not a polynomial in time
    /// either, with the friction moment feeding back into the load (φ_q couples them). Solved
    /// through the sensitivities, the predicted equations give the magnitude exactly; the loads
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
        let mut lu = Factorization::for_size(3);
        assert!(lu.factor_jacobian(&jac, false));
        // Sample i: λ with the load y = (λ₀ + λ₁/2, λ₁) of size 10 + t (f linear in t) at the
        // angle 7t², λ₂ jumping too, and the b that makes it the solution: φ_qᵀλ = b + d f.
        let sample = |t: f64| {
            let (size, angle) = (10.0 + 3.0 * (2.3 * t).sin(), 7.0 * t * t);
            let y1 = size * angle.sin();
            let lambda = DVector::from_vec(vec![
                size * angle.cos() - 0.5 * y1,
                y1,
                30.0 * (3.0 * t).cos(),
            ]);
            let mut b = DVector::zeros(3);
            jac.mul_transpose(1.0, lambda.as_slice(), 0.0, b.as_mut_slice());
            b[2] -= arm * size;
            (lambda, b)
        };
        let terms = std::slice::from_ref(&term);
        let predict = |n: usize, lu: &mut Factorization| {
            let mut history = LoadHistory::new(1, n);
            for i in 0..HISTORY {
                let (lambda, _) = sample(i as f64);
                history.record(terms, &[], i as f64, &lambda, None, Some(lu));
            }
            let t = HISTORY as f64;
            let (_, b) = sample(t);
            let mut rhs = DVector::zeros(3);
            history.add_predicted_friction(terms, t, &b, &mut rhs);
            rhs[2]
        };
        let exact = arm * (10.0 + 3.0 * (2.3 * HISTORY as f64).sin());
        let moved = predict(3, &mut lu);
        assert!((moved - exact).abs() < 1e-12 * exact, "{moved} vs {exact}");
        let plain = predict(0, &mut lu);
        assert!((plain - exact).abs() > 0.1 * exact, "{plain} vs {exact}");
    }

    /// As above with six journals on twelve unknowns, every friction moment feeding the other
    /// joints' loads: more terms than the fixed-size Newton of the predicted equations takes, so
    /// the general one (the dense `Lu`) solves them. With exact sensitivities the only error left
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
        let mut lu = Factorization::for_size(n);
        assert!(lu.factor_jacobian(&jac, false));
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
            (lambda, b)
        };
        let mut history = LoadHistory::new(joints, n);
        for i in 0..HISTORY {
            let (lambda, _) = sample(i as f64);
            history.record(&terms, &[], i as f64, &lambda, None, Some(&mut lu));
        }
        let t = HISTORY as f64;
        let (_, b) = sample(t);
        let mut rhs = DVector::zeros(n);
        history.add_predicted_friction(&terms, t, &b, &mut rhs);
        let mut exact = DVector::zeros(n);
        for (k, term) in terms.iter().enumerate() {
            for &(i, d) in &term.geometry.dir {
                exact[i] += d * arm * size(k, t);
            }
        }
        let err = (&rhs - &exact).amax() / exact.amax();
        assert!(err < 1e-10, "{rhs} vs {exact}: {err:e}");
    }
}
