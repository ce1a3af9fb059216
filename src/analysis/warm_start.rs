//! Newton's warm start: the friction of a sample predicted from the previous samples.

use crate::linalg::Factorization;
use crate::solve::{FrictionTerm, Problem, MAX_LOAD};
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
/// and friction directions dⱼ (a reversal flips them) and the extrapolated sensitivity Ĝₖ and
/// magnitudes f̂ⱼ: only the slowly turning geometry and the change of the friction magnitudes
/// are left to the polynomial. The sensitivities are kept for small dense systems (at most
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
    /// One dense row lᵣ, solved in place; then b + Σ dⱼf̂ⱼ.
    row: DVector<f64>,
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
            row: DVector::zeros(n),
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
    /// sensitivities do not apply: a reduced or large system) their sensitivities.
    pub(super) fn record(
        &mut self,
        terms: &[FrictionTerm],
        resting: &[FrictionTerm],
        time: f64,
        lambda: &DVector<f64>,
        lu: Option<&mut Factorization>,
    ) {
        self.newest = (self.newest + 1) % HISTORY;
        self.len = (self.len + 1).min(HISTORY);
        let slot = self.newest;
        self.time[slot] = time;
        for l in &mut self.load {
            l[slot] = None;
        }
        for t in terms.iter().chain(resting) {
            let mut y = [0.0; MAX_LOAD];
            t.load(lambda.as_slice(), &mut y);
            let f = t.law.value(&y[..t.law.load_dim()]) + t.constant;
            self.load[t.joint][slot] = Some((y, f));
        }
        let n = self.n;
        self.sensitive[slot] = false;
        let Some(lu) = lu.filter(|_| n > 0 && lambda.len() == n) else {
            return;
        };
        for t in terms.iter().chain(resting) {
            for (r, row) in t.geometry.load.iter().enumerate().take(t.law.load_dim()) {
                self.row.fill(0.0);
                for &(c, v) in row {
                    self.row[c] += v;
                }
                lu.solve(&mut self.row);
                let at = self.at(t.joint, slot, r);
                self.sensitivity[at..at + n].copy_from_slice(self.row.as_slice());
            }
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
        let mut w = [1.0; HISTORY];
        for (i, w) in w.iter_mut().enumerate().take(count) {
            let ti = self.time[self.slot(i)];
            for j in (0..count).filter(|&j| j != i) {
                let tj = self.time[self.slot(j)];
                *w *= (time - tj) / (ti - tj);
            }
        }
        w
    }

    /// λ ← φ_q⁻ᵀ(b + Σ dₖ f̂ₖ) with `lu` (the LU of φ_q the kinematics left): with `warm`, Newton's
    /// warm start, one solve as the frictionless start is, with the magnitudes f̂ₖ at the loads
    /// predicted from the previous samples ([`Self::add_predicted_friction`]; nothing of this
    /// sample but b and the geometry goes into them); without, the frictionless solution.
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

    /// Adds Σ dₖ f̂ₖ to `rhs`: f̂ₖ = hₖ(ŷₖ) + cₖ with ŷₖ the predicted loads (see the type's doc),
    /// from the newest consecutive samples that had them (none: f̂ₖ = 0, the frictionless start
    /// for that term). `b` is this sample's right-hand side without the friction terms.
    fn add_predicted_friction(
        &mut self,
        terms: &[FrictionTerm],
        time: f64,
        b: &DVector<f64>,
        rhs: &mut DVector<f64>,
    ) {
        let n = self.n;
        let sensitive =
            n > 0 && b.len() == n && (0..self.len).all(|age| self.sensitive[self.slot(age)]);
        let mut moved = std::mem::take(&mut self.row);
        // Most terms have loads in every recorded sample: their weights are computed once.
        let full = self.weights(self.len, time);
        let weights = |count: usize| {
            if count == self.len {
                full
            } else {
                self.weights(count, time)
            }
        };
        if sensitive {
            // b + Σ dⱼf̂ⱼ with the magnitudes extrapolated.
            moved.copy_from(b);
            for t in terms {
                let count = self.count(t.joint);
                let w = weights(count);
                let f: f64 = (0..count)
                    .map(|i| w[i] * self.load[t.joint][self.slot(i)].map_or(0.0, |(_, f)| f))
                    .sum();
                for &(i, d) in &t.geometry.dir {
                    moved[i] += f * d;
                }
            }
        }
        let moved_slice = moved.as_slice();
        for t in terms {
            let count = self.count(t.joint);
            if count == 0 {
                continue;
            }
            let w = weights(count);
            let dim = t.law.load_dim();
            let mut y = [0.0; MAX_LOAD];
            for (i, &wi) in w.iter().enumerate().take(count) {
                let si = self.slot(i);
                if sensitive {
                    // The rows of this joint and slot are contiguous, n entries each.
                    let at = self.at(t.joint, si, 0);
                    let rows = &self.sensitivity[at..at + dim * n];
                    for (y, g) in y[..dim].iter_mut().zip(rows.chunks_exact(n)) {
                        *y += wi * dot(g, moved_slice);
                    }
                } else {
                    let (yi, _) = self.load[t.joint][si].as_ref().expect("counted above");
                    for (y, yi) in y[..dim].iter_mut().zip(yi) {
                        *y += wi * yi;
                    }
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
        self.row = moved;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::{FrictionGeometry, Jacobian};
    use crate::friction::LoadLaw;

    /// A journal (y = (F₁, F₂), f = r‖y‖) on 3 unknowns with a fixed φ_q: samples whose b jumps
    /// about (the load turns by a non-polynomial angle) while the friction magnitude is linear in
    /// time. Moved to the new b, the extrapolated loads are exact; as they are, far off.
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
            let (size, angle) = (10.0 + t, 7.0 * t * t);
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
                history.record(terms, &[], i as f64, &lambda, Some(lu));
            }
            let t = HISTORY as f64;
            let (_, b) = sample(t);
            let mut rhs = DVector::zeros(3);
            history.add_predicted_friction(terms, t, &b, &mut rhs);
            rhs[2]
        };
        let exact = arm * (10.0 + HISTORY as f64);
        let moved = predict(3, &mut lu);
        assert!((moved - exact).abs() < 1e-12 * exact, "{moved} vs {exact}");
        let plain = predict(0, &mut lu);
        assert!((plain - exact).abs() > 0.1 * exact, "{plain} vs {exact}");
    }
}
