//! Solving the dynamic equations with friction for the multipliers λ.
//!
//! With the motion prescribed, the dynamics reduce to (design notes, fact 1)
//!
//! ```text
//! R(λ) = φ_qᵀ λ − b − Σₖ dₖ (hₖ(Lₖ λ) + cₖ) = 0,      b = Qᵉ + Q* − M q̈
//! ```
//!
//! with one term per joint with load-dependent friction: dₖ the generalized force of a unit
//! friction magnitude (its sign from the relative velocity), Lₖ the map from λ to the joint's load,
//! hₖ the law, cₖ the load-independent part. Three methods solve it:
//! `fixed_point.rs` (the conventional eq. 14), `paper.rs` (eq. 15, friction moved into the matrix
//! as a secant A(λ)), `newton.rs` (the exact tangent, quadratic also for non-homogeneous laws).

mod augmented;
mod fixed_point;
#[cfg(test)]
mod fixtures;
mod low_rank;
mod magnitudes;
mod newton;
mod paper;
mod residual;
pub mod tree;
pub mod uniqueness;

pub use residual::relative_residual;

use crate::constraints::{FrictionGeometry, Jacobian};
use crate::friction::LoadLaw;
use crate::linalg::Factorization;
use crate::model::JointId;
use nalgebra::{DMatrix, DVector};

/// A solution method (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Newton on the exact friction law, warm-started from the previous samples.
    Newton,
    /// The paper's eq. (15), started from the frictionless solution.
    Paper,
    /// The conventional eq. (14), started from the frictionless solution.
    FixedPoint,
}

impl Method {
    /// The `--method` spelling, as the report's `method` gives it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Newton => "newton",
            Method::Paper => "paper",
            Method::FixedPoint => "fixed-point",
        }
    }

    /// Parses a `--method` value; `fixed_point` and `conventional` are accepted for `fixed-point`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "newton" => Some(Method::Newton),
            "paper" => Some(Method::Paper),
            "fixed-point" | "fixed_point" | "conventional" => Some(Method::FixedPoint),
            _ => None,
        }
    }
}

/// When to stop iterating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Criterion {
    /// Relative residual (scale-free, see [`relative_residual`]) at most this.
    Relative(f64),
    /// The paper's |Xᵢ − Xᵢ₋₁| < tol on the multipliers, in SI units.
    AbsoluteStep(f64),
}

/// One joint's load-dependent friction term.
#[derive(Debug, Clone)]
pub struct FrictionTerm {
    /// The joint.
    pub joint: JointId,
    /// dₖ (the velocity sign included) and the rows of Lₖ.
    pub geometry: FrictionGeometry,
    /// hₖ: how the load vector becomes a friction magnitude.
    pub law: LoadLaw,
    /// cₖ: load-independent magnitude (preload and `<dynamics friction>`).
    pub constant: f64,
}

impl FrictionTerm {
    /// The joint's load vector y = Lₖλ into `y`.
    pub fn load(&self, lambda: &[f64], y: &mut [f64]) {
        for (r, row) in self.geometry.load.iter().enumerate() {
            y[r] = row.iter().map(|&(c, v)| v * lambda[c]).sum();
        }
    }

    /// y = Lₖλ into `y` and hₖ(y), this being term `k`: from `evaluated` (the last residual
    /// evaluation, when it was at this λ: [`Workspace::evaluated_at`]) or computed here.
    pub fn load_and_value(
        &self,
        k: usize,
        lambda: &[f64],
        evaluated: Option<&[Evaluated]>,
        y: &mut [f64; MAX_LOAD],
    ) -> f64 {
        match evaluated {
            Some(e) => {
                *y = e[k].load;
                e[k].h
            }
            None => {
                self.load(lambda, y);
                self.law.value(&y[..self.law.load_dim()])
            }
        }
    }

    /// fₖ(λ) = hₖ(Lₖλ) + cₖ.
    pub fn magnitude(&self, lambda: &[f64]) -> f64 {
        let mut y = [0.0; MAX_LOAD];
        self.load(lambda, &mut y);
        self.law.value(&y[..self.law.load_dim()]) + self.constant
    }
}

/// Longest load vector of any law.
pub const MAX_LOAD: usize = 6;

/// One term's law evaluated at the λ of a residual evaluation: its load vector Lₖλ and hₖ(Lₖλ).
#[derive(Debug, Clone, Copy)]
pub struct Evaluated {
    /// y = Lₖλ (the first `load_dim` entries).
    pub load: [f64; MAX_LOAD],
    /// hₖ(y), without cₖ.
    pub h: f64,
}

/// The equations of one sample: φ_qᵀλ = b + Σ dₖ fₖ(λ).
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    /// φ_q (m × nv, square here); the equations use its transpose.
    pub jac: &'a Jacobian,
    /// Qᵉ + Q* − M v̇, with the friction that does not depend on the loads.
    pub b: DVector<f64>,
    /// One term per joint whose friction depends on the loads.
    pub terms: Vec<FrictionTerm>,
    /// Which rows of the equations are moments (N·m) rather than forces (N).
    pub moment_rows: &'a [bool],
    /// Set when the constraints are redundant and the unknowns are μ with λ = Qμ (`jac` is then R
    /// of φ_q = QR): the residual's scale is taken over φ_q's terms in λ, whose units are those of
    /// the joints, rather than over R's, which mix forces and moments (and so the length unit).
    pub unreduced: Option<Unreduced<'a>>,
}

/// φ_q and Q of a redundant φ_q = QR, for [`Problem::unreduced`].
#[derive(Debug, Clone, Copy)]
pub struct Unreduced<'a> {
    /// φ_q, m × nv.
    pub jac: &'a Jacobian,
    /// Q, m × nv with orthonormal columns: λ = Qμ.
    pub q: &'a nalgebra::DMatrix<f64>,
}

/// How a sample ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Friction iterations spent (0 without load-dependent friction).
    pub iterations: usize,
    /// The final relative residual ([`relative_residual`]).
    pub residual: f64,
}

/// Why a sample has no solution.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// φ_qᵀ itself is singular: a singular position.
    SingularPosition {
        /// Smallest over largest pivot of φ_q.
        pivot_ratio: f64,
    },
    /// The friction-augmented matrix is singular: self-locking, at these joints.
    SelfLocking {
        /// The joints whose friction makes the matrix singular.
        joints: Vec<JointId>,
        /// Smallest over largest pivot of the friction-augmented matrix.
        pivot_ratio: f64,
    },
    /// Newton finds no solution, but does without the friction of these joints: beyond
    /// self-locking, where the friction the motion demands exceeds what the loads allow.
    NoSolutionWithFriction {
        /// The joints to blame.
        joints: Vec<JointId>,
        /// `true`: each joint's friction alone has no solution; `false`: they lock together
        /// (see [`unsatisfiable_friction`]).
        alone: bool,
    },
    /// The iteration did not reach the tolerance.
    NoConvergence {
        /// Iterations spent.
        iterations: usize,
        /// The relative residual reached.
        residual: f64,
    },
    /// The iteration blew up (the conventional method beyond its contraction limit).
    Diverged {
        /// Iterations before it was stopped.
        iterations: usize,
    },
}

/// Relative pivot below which a matrix counts as singular.
pub const SINGULAR: f64 = 1e-12;

/// Relative pivot of φ_q below which a sample is refused as a singular position. Stricter than
/// [`SINGULAR`]: at a converged position on a dead centre or change point (where the position
/// Newton converges only linearly) φ_q's relative pivot lands around 1e-11, its velocities and
/// reactions are not determined (a parallelogram's coupler may turn either way), and a condition
/// number of 1e10 leaves no trustworthy digit at the report's 1e-10. Between this and 1e-8 the
/// sample is solved and flagged `near_singular_position`.
pub const SINGULAR_POSITION: f64 = 1e-10;

/// Scratch space for a solve, allocated once per scene.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// LU of the friction-augmented matrix (paper, Newton).
    pub lu_aug: Factorization,
    /// R(λ), the residual of the last evaluation (nv).
    pub r: DVector<f64>,
    /// The previous iterate λ.
    pub prev: DVector<f64>,
    /// The last step (Newton).
    pub step: DVector<f64>,
    /// The friction magnitudes fₖ of the last evaluation.
    pub f: Vec<f64>,
    /// Per-row scale of the residual: the size of the terms that cancel in it.
    pub scale: Vec<f64>,
    /// Each term's load and law value at the last residual evaluation ([`Self::evaluated_at`]).
    evaluated: Vec<Evaluated>,
    /// The λ of that evaluation.
    evaluated_lambda: Vec<f64>,
    /// λ = Qμ when the problem is reduced ([`Problem::unreduced`]).
    pub expanded: DVector<f64>,
    /// The friction-augmented matrix as a low-rank update of φ_qᵀ (few terms).
    low_rank: low_rank::LowRank,
    use_low_rank: bool,
    /// Newton's form on the friction magnitudes (with the low-rank form).
    magnitudes: magnitudes::Magnitudes,
    /// Whether the last [`prepare`] made the magnitude form (Newton, few terms).
    magnitudes_ready: bool,
    /// W = φ_q⁻ᵀD, n × t column-major, for [`uniqueness`] when the solve did not build the
    /// low-rank form (its storage grows to the largest t once, so samples allocate nothing).
    uniqueness_w: Vec<f64>,
    /// One column of it.
    uniqueness_y: DVector<f64>,
    /// The couplings B = L W formed from it, and each term's first row in them.
    uniqueness_b: Vec<f64>,
    uniqueness_rows: Vec<usize>,
    /// The positive vector of the last spectral bound [`uniqueness`] made: the next sample's
    /// start (its loads' directions change little, so one step from it usually holds).
    uniqueness_x: Vec<f64>,
}

impl Workspace {
    /// Scratch for equations with `n` unknowns.
    pub fn new(n: usize) -> Self {
        Self {
            lu_aug: Factorization::for_size(n),
            r: DVector::zeros(n),
            prev: DVector::zeros(n),
            step: DVector::zeros(n),
            f: Vec::new(),
            scale: vec![0.0; n],
            evaluated: Vec::new(),
            evaluated_lambda: Vec::new(),
            expanded: DVector::zeros(0),
            low_rank: Default::default(),
            use_low_rank: false,
            magnitudes: Default::default(),
            magnitudes_ready: false,
            uniqueness_w: Vec::new(),
            uniqueness_y: DVector::zeros(n),
            uniqueness_b: Vec::new(),
            uniqueness_rows: Vec::new(),
            uniqueness_x: Vec::new(),
        }
    }
}

impl Workspace {
    /// The terms' loads and law values of the last residual evaluation ([`relative_residual`]),
    /// if it was at exactly this `lambda` with `terms` terms: the Newton step's factorisation,
    /// the uniqueness test and the per-joint friction then read them instead of evaluating the
    /// laws again (same numbers: the same arithmetic at the same λ). The caller answers for the
    /// problem being the one last evaluated (each solve starts with a residual of its own).
    pub fn evaluated_at(&self, lambda: &DVector<f64>, terms: usize) -> Option<&[Evaluated]> {
        evaluated_at(&self.evaluated, &self.evaluated_lambda, lambda, terms)
    }

    /// λ₀ = φ_q⁻ᵀb, the frictionless solution, of the problem last [`prepare`]d when Newton
    /// takes the magnitude form there (few terms); the warm start predicts from it.
    pub fn frictionless(&self) -> Option<&DVector<f64>> {
        self.magnitudes_ready.then(|| self.magnitudes.lambda0())
    }

    /// The frictionless loads Lλ₀ of the problem last [`prepare`]d when Newton takes the magnitude
    /// form there, as (Lλ₀, first_row): term k's load row r at `first_row[k] + r` (formed with
    /// the couplings, [`Self::couplings`]); the warm start predicts from them.
    pub fn frictionless_loads(&self) -> Option<(&[f64], &[usize])> {
        self.magnitudes_ready.then(|| self.magnitudes.load0())
    }

    /// W = φ_q⁻ᵀD (n × t, the friction directions with their signs) of the problem last
    /// [`prepare`]d, when Newton takes the magnitude form there; the warm start records the
    /// couplings from it.
    pub fn directions(&self) -> Option<&DMatrix<f64>> {
        self.magnitudes_ready.then(|| self.low_rank.w())
    }

    /// The friction magnitudes of the last Newton iterate in the magnitude form of the problem
    /// last [`prepare`]d (its solution, after a solve that converged): λ = λ₀ + W f.
    pub fn magnitudes(&self) -> Option<&[f64]> {
        self.magnitudes_ready.then(|| self.magnitudes.current())
    }

    /// The couplings B = L W of the magnitude form of the problem last [`prepare`]d (see
    /// [`Self::directions`]): term k's load row r at row `first_row[k] + r`, t entries each,
    /// as (B, first_row).
    pub fn couplings(&self) -> Option<(&[f64], &[usize])> {
        self.magnitudes_ready.then(|| self.magnitudes.coupling())
    }

    /// Readies the friction-augmented matrix of this sample's problem for `method`: the low-rank
    /// form when there are few terms ([`low_rank::MAX_TERMS`]), else the full matrix at every
    /// factorisation.
    ///
    /// Newton takes the low-rank form even for a small dense system such as the slider-crank's
    /// (n = 9, t = 4): its one-off cost, W = φ_q⁻ᵀD (t solves with the kinematics' LU), is paid
    /// anyway by the uniqueness test after the solve ([`uniqueness::orientation`] reuses it), and
    /// then each iteration factorises a t × t matrix instead of an n × n one (callgrind, targets'
    /// slider-crank: about 3.5k instructions per iteration against 6.7k for the assembled 9 × 9).
    /// The paper's method keeps the full matrix there when it is cheaper by the operation count
    /// (about 2tn² for W against n³/3 per factorisation: n < 6t): its linear convergence stops
    /// within the tolerance at an iterate that depends on the rounding of each step, and the
    /// report's values stay those of the full factorisation.
    ///
    /// `kept`: the first terms of `p` that are those of the problem last prepared in the low-rank
    /// form (their columns of W are kept, see [`low_rank::LowRank::prepare`]).
    fn prepare(
        &mut self,
        p: &Problem,
        method: Method,
        jlu: &mut Factorization,
        frictionless: Option<&DVector<f64>>,
        kept: usize,
    ) {
        let (n, t) = (p.b.len(), p.terms.len());
        self.magnitudes_ready = false;
        let small_dense =
            method == Method::Paper && matches!(self.lu_aug, Factorization::Dense(_)) && n < 6 * t;
        if t <= low_rank::MAX_TERMS && !small_dense {
            self.low_rank.prepare(p, jlu, kept);
            if method == Method::Newton {
                self.magnitudes
                    .prepare(p, jlu, self.low_rank.w(), frictionless);
                self.magnitudes_ready = true;
            }
            self.use_low_rank = true;
        } else {
            self.use_low_rank = false;
        }
    }

    /// Factorises the friction-augmented matrix at `lambda` (Newton's tangent or the paper's
    /// secant); Err with the relative pivot when it is singular.
    fn factor_augmented(
        &mut self,
        p: &Problem,
        lambda: &DVector<f64>,
        secant: bool,
    ) -> Result<(), f64> {
        let (ok, ratio) = if self.use_low_rank {
            let mut ratio = 0.0;
            let evaluated = evaluated_at(
                &self.evaluated,
                &self.evaluated_lambda,
                lambda,
                p.terms.len(),
            );
            let ok = self
                .low_rank
                .factor(p, lambda, evaluated, secant, &mut ratio);
            (ok, ratio)
        } else {
            let ok = augmented::assemble(p, lambda, None, secant, &mut self.lu_aug);
            (ok, self.lu_aug.pivot_ratio())
        };
        if ok && ratio >= SINGULAR {
            Ok(())
        } else {
            Err(ratio)
        }
    }

    /// x ← K⁻¹x with the last [`Self::factor_augmented`].
    fn solve_augmented(&mut self, jlu: &mut Factorization, x: &mut DVector<f64>) {
        if self.use_low_rank {
            self.low_rank.solve(jlu, x);
        } else {
            self.lu_aug.solve(x);
        }
    }
}

/// [`Workspace::evaluated_at`] over the workspace's fields (bit for bit the same λ).
fn evaluated_at<'a>(
    evaluated: &'a [Evaluated],
    at: &[f64],
    lambda: &DVector<f64>,
    terms: usize,
) -> Option<&'a [Evaluated]> {
    let same = at.len() == lambda.len()
        && at
            .iter()
            .zip(lambda.as_slice())
            .all(|(a, l)| a.to_bits() == l.to_bits());
    (evaluated.len() == terms && same).then_some(evaluated)
}

/// Solves the frictionless equations φ_qᵀ λ = b into `lambda` with the LU of φ_q.
pub fn frictionless(p: &Problem, jlu: &mut Factorization, lambda: &mut DVector<f64>) {
    lambda.copy_from(&p.b);
    jlu.solve_transpose(lambda);
}

/// Where Newton starts (the other methods start from the frictionless solution).
#[derive(Debug, Clone, Copy)]
pub enum Start<'a> {
    /// The frictionless solution φ_q⁻ᵀb.
    Frictionless,
    /// The multipliers in `lambda` on entry.
    Multipliers,
    /// Predicted friction magnitudes f̂, one per term: λ = φ_q⁻ᵀ(b + Σ dₖf̂ₖ).
    Magnitudes(&'a [f64]),
}

/// Solves one sample. `jlu` is the LU of φ_q (left by the kinematics); `lambda` holds the
/// solution on exit (and the start on entry with [`Start::Multipliers`]). Samples without
/// load-dependent friction take one linear solve and 0 iterations.
pub fn solve(
    p: &Problem,
    method: Method,
    criterion: Criterion,
    start: Start,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<Solution, Failure> {
    prepare(p, method, jlu, ws, None);
    solve_prepared(p, method, criterion, start, jlu, ws, lambda)
}

/// The part of [`solve`] that is fixed for the sample before the iteration starts: with the
/// paper's method or Newton and few terms the low-rank form (W = φ_q⁻ᵀD), with Newton also
/// λ₀ = φ_q⁻ᵀb and the couplings of the magnitude form, which the warm start reads
/// ([`Workspace::frictionless`]) before [`solve_prepared`] iterates. `frictionless`: φ_q⁻ᵀb when
/// the caller has solved it already with `jlu` (else it is solved here).
pub fn prepare(
    p: &Problem,
    method: Method,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    frictionless: Option<&DVector<f64>>,
) {
    prepare_keeping(p, method, jlu, ws, frictionless, 0);
}

/// [`prepare`] for Newton, of a problem whose terms are those of the problem `ws` last prepared
/// for Newton in the magnitude form ([`Workspace::magnitudes`] is `Some` then), on the same φ_q,
/// with terms appended or the appended ones changed: the columns φ_q⁻ᵀdₖ of the first `kept`
/// terms are taken from there instead of solved again. The friction ranges at a joint at rest
/// solve the sample's problem with the resting joint's term appended, on either side.
pub fn prepare_appended(
    p: &Problem,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    frictionless: Option<&DVector<f64>>,
    kept: usize,
) {
    let kept = if ws.magnitudes_ready { kept } else { 0 };
    prepare_keeping(p, Method::Newton, jlu, ws, frictionless, kept);
}

/// [`prepare`] and [`prepare_appended`]: `kept` columns of W taken from the last preparation.
fn prepare_keeping(
    p: &Problem,
    method: Method,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    frictionless: Option<&DVector<f64>>,
    kept: usize,
) {
    ws.magnitudes_ready = false;
    if jlu.pivot_ratio() < SINGULAR_POSITION || p.terms.is_empty() {
        return;
    }
    if method != Method::FixedPoint {
        ws.prepare(p, method, jlu, frictionless, kept);
    }
}

/// [`solve`] after [`prepare`] of the same problem and method.
pub fn solve_prepared(
    p: &Problem,
    method: Method,
    criterion: Criterion,
    start: Start,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<Solution, Failure> {
    if jlu.pivot_ratio() < SINGULAR_POSITION {
        return Err(Failure::SingularPosition {
            pivot_ratio: jlu.pivot_ratio(),
        });
    }
    if p.terms.is_empty() {
        frictionless(p, jlu, lambda);
        let residual = relative_residual(p, lambda, ws);
        return Ok(Solution {
            iterations: 0,
            residual,
        });
    }
    match method {
        Method::FixedPoint => {
            frictionless(p, jlu, lambda);
            fixed_point::iterate(p, criterion, jlu, ws, lambda)
        }
        Method::Paper => {
            frictionless(p, jlu, lambda);
            paper::iterate(p, criterion, jlu, ws, lambda)
        }
        Method::Newton => {
            let mut spent = 0;
            // With few terms Newton runs on the magnitudes (`magnitudes`), from a prediction of
            // them or from zero; otherwise on λ.
            let in_magnitudes = ws.magnitudes_ready;
            let guess = match start {
                Start::Frictionless => None,
                Start::Multipliers => {
                    Some(newton::iterate_from_guess(p, criterion, jlu, ws, lambda))
                }
                Start::Magnitudes(f) if in_magnitudes => Some(newton::iterate_magnitudes(
                    p,
                    criterion,
                    ws,
                    Some(f),
                    lambda,
                    true,
                )),
                Start::Magnitudes(f) => {
                    lambda.copy_from(&p.b);
                    for (t, &fk) in p.terms.iter().zip(f) {
                        for &(i, d) in &t.geometry.dir {
                            lambda[i] += fk * d;
                        }
                    }
                    jlu.solve_transpose(lambda);
                    Some(newton::iterate_from_guess(p, criterion, jlu, ws, lambda))
                }
            };
            if let Some(guess) = guess {
                match guess {
                    Ok(s) => return Ok(s),
                    // A poor extrapolation (e.g. across a velocity reversal): start afresh, and
                    // count what the failed attempt cost.
                    Err(Failure::NoConvergence { iterations, .. })
                    | Err(Failure::Diverged { iterations }) => spent = iterations,
                    Err(_) => spent = 1,
                }
            }
            let mut s = if in_magnitudes {
                newton::iterate_magnitudes(p, criterion, ws, None, lambda, false)?
            } else {
                frictionless(p, jlu, lambda);
                newton::iterate(p, criterion, jlu, ws, lambda)?
            };
            s.iterations += spent;
            Ok(s)
        }
    }
}

/// Friction magnitudes fₖ = hₖ(Lₖλ) + cₖ into `out`.
pub fn magnitudes(p: &Problem, lambda: &DVector<f64>, out: &mut Vec<f64>) {
    out.clear();
    out.extend(p.terms.iter().map(|t| t.magnitude(lambda.as_slice())));
}

/// Which terms make the friction-augmented matrix singular: each whose removal makes it regular.
fn locking_joints(
    p: &Problem,
    lambda: &DVector<f64>,
    secant: bool,
    ws: &mut Workspace,
) -> Vec<JointId> {
    let mut culprits = Vec::new();
    for k in 0..p.terms.len() {
        if augmented::assemble(p, lambda, Some(k), secant, &mut ws.lu_aug)
            && ws.lu_aug.pivot_ratio() >= SINGULAR
        {
            culprits.push(p.terms[k].joint);
        }
    }
    if culprits.is_empty() {
        culprits = p.terms.iter().map(|t| t.joint).collect();
    }
    culprits
}

/// After a failed solve: the joints whose friction makes the equations unsolvable. Empty at once
/// when Newton from the frictionless start solves the full set (the failed method merely gave up:
/// no self-locking). Then those whose friction alone (the other terms removed) already has no
/// solution (`true`); if there is none, those without whose friction Newton (from the
/// frictionless start) converges (`false`: they lock together). Empty when neither test singles a
/// joint out (then the failure is not a clear self-locking).
pub fn unsatisfiable_friction(
    p: &Problem,
    jlu: &mut Factorization,
    ws: &mut Workspace,
) -> (Vec<JointId>, bool) {
    let mut lambda = DVector::zeros(p.b.len());
    let mut solves = |terms: Vec<FrictionTerm>, ws: &mut Workspace| {
        let reduced = Problem { terms, ..p.clone() };
        frictionless(&reduced, jlu, &mut lambda);
        ws.prepare(&reduced, Method::Newton, jlu, None, 0);
        reduced.terms.is_empty()
            || newton::iterate(&reduced, Criterion::Relative(1e-10), jlu, ws, &mut lambda).is_ok()
    };
    if solves(p.terms.clone(), ws) {
        return (Vec::new(), false);
    }
    let alone: Vec<JointId> = (0..p.terms.len())
        .filter(|&k| !solves(vec![p.terms[k].clone()], ws))
        .map(|k| p.terms[k].joint)
        .collect();
    if !alone.is_empty() {
        return (alone, true);
    }
    let together = (0..p.terms.len())
        .filter(|&k| {
            let mut rest = p.terms.clone();
            rest.remove(k);
            solves(rest, ws)
        })
        .map(|k| p.terms[k].joint)
        .collect();
    (together, false)
}
