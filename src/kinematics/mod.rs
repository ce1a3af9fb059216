//! Kinematics along the trajectory: position (Newton on φ(q, t) = 0), velocity (eq. 3) and
//! acceleration (eq. 4), for a mechanism whose every degree of freedom is driven.
//!
//! With all freedoms driven φ_q is square and regular away from singular positions, so kinematics
//! needs no dynamics (design notes, fact 1). One LU of φ_q per sample serves the velocity and the
//! acceleration solves, and later the frictionless multipliers through its transpose.
//!
//! Redundant constraints (m > nv rows of rank nv, e.g. a planar linkage built from spatial
//! joints) are handled by a thin QR factorisation φ_q = Q R: positions, velocities and
//! accelerations are the least-squares solutions R⁻¹Qᵀ(…) of the consistent systems, and the
//! multipliers are sought in the range of φ_q, λ = Q μ, which makes the dynamic equations
//! Rᵀμ = … square again ([`Reduction`]). Without friction that is the minimum-norm λ.

use crate::constraints::{ConstraintEval, EvalParts, Jacobian, Model, SparseVec};
use crate::linalg::{Factorization, Lu};
use nalgebra::{DMatrix, DVector};

/// The thin QR of a redundant φ_q (m > nv): λ = Q μ, and the square R stands in for φ_q.
#[derive(Debug, Clone)]
pub struct Reduction {
    /// Q, m × nv with orthonormal columns.
    pub q: DMatrix<f64>,
    /// R, nv × nv, as a Jacobian (its transpose is the matrix of the reduced dynamic equations).
    pub r: Jacobian,
}

impl Reduction {
    /// λ = Q μ.
    pub fn expand(&self, mu: &DVector<f64>) -> DVector<f64> {
        &self.q * mu
    }

    /// A row over λ (length m) as a row over μ: row·Q.
    pub fn reduce_row(&self, row: &SparseVec) -> SparseVec {
        (0..self.q.ncols())
            .map(|j| (j, row.iter().map(|&(i, v)| v * self.q[(i, j)]).sum::<f64>()))
            .filter(|&(_, v)| v != 0.0)
            .collect()
    }
}

/// dst ← src, as one slice copy: nalgebra's `copy_from` walks the entries one by one through its
/// strided iterators, which costs more than everything else around the copies of the hot loop.
fn copy(dst: &mut DVector<f64>, src: &DVector<f64>) {
    dst.as_mut_slice().copy_from_slice(src.as_slice());
}

/// Prescribed positions, velocities and accelerations of the drivers at one sample.
#[derive(Debug, Clone, Default)]
pub struct DriveTargets {
    /// Driver positions, rad or m, in the model's driver order.
    pub position: Vec<f64>,
    /// Driver velocities, rad/s or m/s.
    pub velocity: Vec<f64>,
    /// Driver accelerations, rad/s² or m/s².
    pub acceleration: Vec<f64>,
}

/// Per-sample kinematic scratch and result.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// Positions (nq), the model's absolute coordinates.
    pub q: DVector<f64>,
    /// Velocities (nv).
    pub v: DVector<f64>,
    /// Accelerations (nv).
    pub vdot: DVector<f64>,
    /// The constraint terms at `q` (and `v` after [`Self::solve_rates`]).
    pub eval: ConstraintEval,
    /// LU of φ_q (or of R, with [`Self::reduction`]) at the converged configuration.
    pub lu: Factorization,
    /// Set when the constraints are redundant (m > nv).
    pub reduction: Option<Reduction>,
    dense: DMatrix<f64>,
    step: DVector<f64>,
    dq: DVector<f64>,
    q_old: DVector<f64>,
    zero: DVector<f64>,
    /// Characteristic length of the mechanism, for scale-free position tolerances.
    pub length_scale: f64,
    /// How far the last [`Self::solve_position`] moved `q` from its guess: the sum of its steps'
    /// largest components, angles in rad and lengths over the length scale. Compared with the
    /// predicted move it tells a corrected prediction from a jump to another assembly branch.
    pub correction: f64,
    /// The accelerations of the sample before the last, and the time step between the two (0
    /// until there are two), for the third-order term of [`Self::predict`].
    vdot_before: DVector<f64>,
    dt_before: f64,
    /// The position and velocities of the sample before the last, for the fifth-order term of
    /// [`Self::predict`] (models whose positions are vectors).
    q_before: DVector<f64>,
    v_before: DVector<f64>,
    /// The position, velocities and accelerations of the sample before those, and the step
    /// between the two (0 until there are three samples), for the eighth-order prediction.
    q_before2: DVector<f64>,
    v_before2: DVector<f64>,
    vdot_before2: DVector<f64>,
    dt_before2: f64,
    /// The step ratios, the weights of the eighth-order prediction and those of its difference
    /// from the fifth-order one ([`hermite_weights`]), for `predict_octic`.
    octic: ([f64; 2], [f64; 9], [f64; 9]),
    /// Scratch of `predict_octic`: each coordinate's difference of the two orders' moves.
    octic_apart: Vec<f64>,
    /// `lu` holds the factorisation of φ_q at the last position solved, for the chord steps that
    /// start the next [`Self::solve_position`].
    lu_at_solution: bool,
    /// Whether [`Self::solve_position`] starts with chord steps (see [`Self::without_chord`]).
    chord: bool,
    /// [`Model::row_is_angle`] of every row and [`Model::velocity_is_angular`] of every velocity
    /// coordinate, asked once: the scale-free norms run at every Newton step.
    angle_rows: Vec<bool>,
    angular_velocities: Vec<bool>,
    /// What the scale-free norms divide each entry by, made once from [`Self::length_scale`]
    /// and the two lists above: a row of φ (1 for an angle row, the length scale for a length
    /// row: [`Self::scaled_residual`]), a velocity coordinate (1 or the length scale:
    /// `predict_octic`) and a step component (0.5 rad or half the length scale:
    /// [`Self::step_over_limit`]). A norm is then one division and one comparison an entry,
    /// which the compiler runs two entries at a time, rather than a choice by a flag (callgrind,
    /// the targets' slider-crank: 0.31k instructions a sample less). Dividing by 1 changes
    /// nothing, bit for bit, so the norms are those of the choice.
    row_units: Vec<f64>,
    velocity_units: Vec<f64>,
    step_limits: Vec<f64>,
    /// Whether the last [`Self::solve_position`] converged within tolerance of a singular
    /// position (see `singular_within_tolerance`): such a sample is refused.
    pub singular: bool,
    /// Scratch of [`Self::singular_within_tolerance`]: φ at the solution, φ on either side.
    phi_at: DVector<f64>,
    phi_side: DVector<f64>,
}

/// Why the position problem has no solution near the guess.
#[derive(Debug, Clone, PartialEq)]
pub enum AssemblyFailure {
    /// φ_q lost rank: a singular position (or an under-constrained mechanism).
    Singular {
        /// Smallest over largest pivot of the factorisation that failed.
        pivot_ratio: f64,
    },
    /// Newton did not reach the tolerance.
    NoConvergence {
        /// The scale-free residual where Newton stopped.
        residual: f64,
    },
}

/// Relative pivot size below which φ_q counts as singular.
pub const SINGULAR_PIVOT_RATIO: f64 = 1e-12;
/// Newton steps of a position solve; a solve that returns this count converged only loosely
/// (within 1e3 times the tolerance).
pub const MAX_NEWTON: usize = 50;
/// The eighth-order prediction is taken where it moves within this fraction of the move from the
/// fifth-order one (see `predict_octic`).
const OCTIC_AGREEMENT: f64 = 1e-5;
/// The weights of the eighth-order prediction are reused for step ratios within this relative
/// difference.
const WEIGHTS_REUSE: f64 = 1e-9;
/// Below this relative pivot of φ_q at a converged position [`Kinematics::solve_position`] asks
/// whether a singular position lies within the tolerance ([`Kinematics::singular_within_tolerance`]).
/// At a singular position the residual grows only quadratically with the distance from it, so a
/// residual within [`POSITION_TOL`] leaves the pivot anywhere up to about √[`POSITION_TOL`]: on
/// the flat parallelogram of tests/singular.rs the converged position landed with pivots between
/// 5e-12 and 1.2e-6, depending on the start.
const SINGULAR_CHECK_BELOW: f64 = 1e-4;
/// A singular position whose constraint residual is predicted within this many times
/// [`POSITION_TOL`] of the converged one counts as the solution: the tolerance cannot tell them
/// apart. A converged position next to a singular one is at most [`POSITION_TOL`] from it (the
/// singular one solves the equations), so the factor is the margin of the quadratic model.
const SINGULAR_WITHIN: f64 = 10.0;
/// Scale-free step (rad, or lengths over the length scale) along the near-null direction at which
/// [`Kinematics::singular_within_tolerance`] evaluates φ and φ_q's pivot on either side.
const CURVATURE_STEP: f64 = 1e-3;
/// Scale-free tolerance on the constraint residual (lengths over the length scale, angles in rad).
const POSITION_TOL: f64 = 1e-13;
/// At most this many chord steps with the last solution's factorisation start a position solve.
const MAX_CHORD: usize = 4;
/// A chord step must cut the residual by this factor at least, or Newton takes over.
const CHORD_CONTRACTION: f64 = 0.1;
/// A chord step from a residual at most this many times [`POSITION_TOL`] is expected to reach
/// it, and evaluates φ_q with φ (see `chord_steps`). On the shipped slider-crank a chord step cuts
/// the residual 100- to 1000-fold: from about 2e-9 (a prediction) it does not converge, from
/// about 1e-11 (one step later) it does.
const CHORD_EXPECTED: f64 = 1e3;
/// φ and φ_q together: the evaluation of a chord step that is expected to converge.
const PHI_AND_JACOBIAN: EvalParts = EvalParts {
    phi: true,
    jacobian: true,
    bias: false,
};

impl Kinematics {
    /// Scratch for `model`, starting at its URDF configuration `q0`.
    pub fn new(model: &dyn Model) -> Self {
        let (m, nv, l) = (model.m(), model.nv(), model.length_scale());
        Self {
            q: DVector::from_vec(model.q0()),
            v: DVector::zeros(nv),
            vdot: DVector::zeros(nv),
            eval: ConstraintEval::new(m, nv),
            // Redundant constraints take the dense QR path.
            lu: if m > nv {
                Factorization::Dense(Lu::new(nv))
            } else if let Some(blocks) = model.tree_blocks() {
                // A fully driven tree: O(n) block elimination (see `linalg::TreeLu`).
                Factorization::Tree(Box::new(crate::linalg::TreeLu::new(blocks, nv)))
            } else {
                Factorization::for_size(nv)
            },
            reduction: None,
            dense: DMatrix::zeros(if m > nv { m } else { 0 }, nv),
            step: DVector::zeros(m),
            dq: DVector::zeros(nv),
            q_old: DVector::zeros(model.nq()),
            zero: DVector::zeros(nv),
            length_scale: l,
            correction: 0.0,
            vdot_before: DVector::zeros(nv),
            dt_before: 0.0,
            q_before: DVector::zeros(model.nq()),
            v_before: DVector::zeros(nv),
            q_before2: DVector::zeros(model.nq()),
            v_before2: DVector::zeros(nv),
            vdot_before2: DVector::zeros(nv),
            dt_before2: 0.0,
            octic: ([0.0; 2], [0.0; 9], [0.0; 9]),
            octic_apart: vec![0.0; nv],
            lu_at_solution: false,
            chord: true,
            angle_rows: (0..m).map(|k| model.row_is_angle(k)).collect(),
            angular_velocities: (0..nv).map(|i| model.velocity_is_angular(i)).collect(),
            row_units: (0..m)
                .map(|k| if model.row_is_angle(k) { 1.0 } else { l })
                .collect(),
            velocity_units: (0..nv)
                .map(|i| if model.velocity_is_angular(i) { 1.0 } else { l })
                .collect(),
            step_limits: (0..nv)
                .map(|i| {
                    if model.velocity_is_angular(i) {
                        0.5
                    } else {
                        0.5 * l
                    }
                })
                .collect(),
            singular: false,
            phi_at: DVector::zeros(m),
            phi_side: DVector::zeros(m),
        }
    }

    /// Gives up the tree factorisation of a fully driven tree for the general one (dense or
    /// sparse LU), so that the dynamics take the general path too: for comparing the two paths.
    pub fn without_tree(&mut self) {
        if matches!(self.lu, Factorization::Tree(_)) {
            self.lu = Factorization::for_size(self.eval.jac.ncols);
            self.lu_at_solution = false;
        }
    }

    /// Starts every position solve with Newton rather than with chord steps from the last
    /// solution's factorisation: for comparing the two starts.
    pub fn without_chord(&mut self) {
        self.chord = false;
    }

    /// φ − target into `self.step`.
    fn residual_into_step(&mut self, model: &dyn Model, targets: &DriveTargets) {
        copy(&mut self.step, &self.eval.phi);
        for (d, t) in model.drivers().iter().zip(&targets.position) {
            self.step[d.row] -= t;
        }
    }

    /// Scale-free size of φ − target: length rows over the length scale, angle rows as they are.
    fn scaled_residual(&mut self, model: &dyn Model, targets: &DriveTargets) -> f64 {
        self.residual_into_step(model, targets);
        // (Over the slice: the matrix iterator of a DVector costs more than the arithmetic.)
        max_over(self.step.as_slice(), &self.row_units)
    }

    fn factor(&mut self) -> Result<(), AssemblyFailure> {
        let (m, nv) = (self.eval.jac.nrows(), self.eval.jac.ncols);
        let ok = if m == nv {
            self.lu.factor_jacobian(&self.eval.jac, false)
        } else {
            self.eval.jac.to_dense(&mut self.dense);
            let qr = self.dense.clone().qr();
            let r = qr.r();
            let mut rj = Jacobian::new(nv);
            for i in 0..nv {
                for j in i..nv {
                    if r[(i, j)] != 0.0 {
                        rj.push(j, r[(i, j)]);
                    }
                }
                rj.end_row();
            }
            self.reduction = Some(Reduction { q: qr.q(), r: rj });
            let lu = self
                .lu
                .dense_mut()
                .expect("redundant constraints use the dense path");
            lu.matrix_mut().copy_from(&r);
            lu.factor_in_place()
        };
        if !ok || self.lu.pivot_ratio() < SINGULAR_PIVOT_RATIO {
            return Err(AssemblyFailure::Singular {
                pivot_ratio: self.lu.pivot_ratio(),
            });
        }
        Ok(())
    }

    /// Solves φ_q x = `self.step` (m rows; least squares when redundant) into `self.dq`,
    /// consuming `step`: with as many rows as velocities the two buffers trade places rather than
    /// copy (four times a sample), and `step` is left holding whatever `dq` held. Every caller
    /// writes `step` in full before the next solve.
    fn solve_rows_from_step(&mut self) {
        match &self.reduction {
            None if self.step.len() == self.dq.len() => {
                std::mem::swap(&mut self.dq, &mut self.step)
            }
            None => copy(&mut self.dq, &self.step),
            Some(red) => red.q.tr_mul_to(&self.step, &mut self.dq),
        }
        self.lu.solve(&mut self.dq);
    }

    /// The matrix whose transpose is the dynamic equations' matrix: φ_q, or R when redundant.
    pub fn equations_jacobian(&self) -> &Jacobian {
        match &self.reduction {
            None => &self.eval.jac,
            Some(red) => &red.r,
        }
    }

    /// Newton on φ(q) = target from the current `q`, with a step limit and backtracking so that it
    /// stays on the branch nearest to the guess. Leaves φ and φ_q evaluated and φ_q factorised at
    /// the solution.
    ///
    /// The trial points of a step are checked on φ alone; φ_q is evaluated only where it is
    /// factorised. Along a trajectory the solve starts with chord steps (see
    /// `chord_steps`), which usually converge without a factorisation of their own, so
    /// that a sample costs one factorisation, the one at the solution that the rates and the
    /// dynamics need.
    pub fn solve_position(
        &mut self,
        model: &dyn Model,
        targets: &DriveTargets,
    ) -> Result<usize, AssemblyFailure> {
        assert!(
            model.m() >= model.nv(),
            "every freedom is driven (checked by the scene)"
        );
        // Cleared until a factorisation at a solution is in place again (a failed one is not).
        let chord = std::mem::replace(&mut self.lu_at_solution, false) && self.chord;
        self.singular = false;
        // A fully driven tree: forward kinematics satisfies the constraints at once (checked).
        if let Some(tree) = self.lu.tree() {
            if model.tree_positions(tree.blocks(), self.q.as_mut_slice(), &targets.position) {
                self.eval_at_q(model, EvalParts::PHI);
                if self.scaled_residual(model, targets) <= POSITION_TOL {
                    self.factor_at_q(model)?;
                    self.lu_at_solution = true;
                    return Ok(0);
                }
            }
        }
        self.eval_at_q(model, EvalParts::PHI);
        let mut res = self.scaled_residual(model, targets);
        self.correction = 0.0;
        let (first, mut jacobian_at_q) = if chord {
            self.chord_steps(model, targets, &mut res)
        } else {
            (0, false)
        };
        // After a full step that cut the residual by 1e3 or more, the next step reuses the LU (a
        // chord step: the Jacobian has hardly changed); the converged configuration always gets
        // its own factorisation, which the rates need.
        let mut reuse = false;
        for it in first..MAX_NEWTON {
            // (Only where the chord steps stopped: the Newton steps below move `q`.)
            if res <= POSITION_TOL {
                if std::mem::take(&mut jacobian_at_q) {
                    self.factor()?;
                } else {
                    self.factor_at_q(model)?;
                }
                self.lu_at_solution = true;
                self.singular = self.singular_within_tolerance(model);
                return Ok(it);
            }
            jacobian_at_q = false;
            if !reuse {
                self.factor_at_q(model)?;
            }
            self.residual_into_step(model, targets);
            self.solve_rows_from_step();
            // Limit the step: at most 0.5 rad in any angle, half the length scale in any position.
            let biggest = self.step_over_limit();
            let mut alpha = if biggest > 1.0 { 1.0 / biggest } else { 1.0 };
            self.q_old.copy_from(&self.q);
            loop {
                self.q.copy_from(&self.q_old);
                model.integrate(self.q.as_mut_slice(), self.dq.as_slice(), -alpha);
                self.eval_at_q(model, EvalParts::PHI);
                let new_res = self.scaled_residual(model, targets);
                if new_res < res || alpha < 1e-4 {
                    self.correction += 0.5 * alpha * biggest;
                    reuse = alpha == 1.0 && new_res < 1e-3 * res;
                    res = new_res;
                    break;
                }
                alpha *= 0.5;
            }
        }
        if res <= POSITION_TOL * 1e3 {
            self.factor_at_q(model)?;
            self.lu_at_solution = true;
            self.singular = self.singular_within_tolerance(model);
            return Ok(MAX_NEWTON);
        }
        Err(AssemblyFailure::NoConvergence { residual: res })
    }

    /// Whether a position where φ_q is singular satisfies the constraints as well as the
    /// converged `q` does, to [`SINGULAR_WITHIN`] × [`POSITION_TOL`]: then the tolerance cannot
    /// tell the solution from a singular position, whatever φ_q's pivot at `q`, which depends on
    /// where Newton stopped (near a singular root the residual is quadratic in the distance, the
    /// pivot linear). Asked only where the pivot is below [`SINGULAR_CHECK_BELOW`] (a few
    /// samples near singular positions; four evaluations and three factorisations); expects φ
    /// and φ_q evaluated and φ_q factorised at `q`, and leaves them so.
    ///
    /// In scale-free units (angle rows and coordinates as they are, lengths over the length scale):
    /// two steps of inverse iteration with the LU give the near-null direction n (|n| = 1). Near a
    /// singular position at q + t₀n the pivot is a·|t − t₀| along q + t n (a simple loss of
    /// rank), so that the pivots p± at q ± s n give a = (p₊ + p₋)/2s when |t₀| < s, and
    /// |t₀| = p₀/a; φ there differs from φ at `q` by h t₀²/2 (h: φ's second difference along n;
    /// the first-order change lies in the range of φ_q, which the other coordinates make up). At a
    /// regular position with a small pivot that does not vanish along n, p± ≈ p₀ and |t₀| ≈ s,
    /// far beyond the tolerance.
    fn singular_within_tolerance(&mut self, model: &dyn Model) -> bool {
        if self.lu.pivot_ratio() >= SINGULAR_CHECK_BELOW || self.reduction.is_some() {
            return false;
        }
        let l = self.length_scale;
        let nv = self.dq.len();
        // Row and coordinate scales: scaled = value × scale.
        let row_scale = |k: usize, rows: &[bool]| if rows[k] { 1.0 } else { 1.0 / l };
        // u: a unit start in scaled rows, then the direction the LU brings out.
        let mut u = DVector::from_fn(nv, |k, _| 1.0 + 0.5 * ((k * 7 % 5) as f64 - 2.0) / 2.0);
        for _ in 0..2 {
            // (Not zero: the start, then a solution checked below.)
            let norm = u.norm();
            u /= norm;
            // x = φ_q⁻¹ (u in model rows), then in scaled coordinates.
            for (k, v) in u.iter_mut().enumerate() {
                *v /= row_scale(k, &self.angle_rows);
            }
            self.lu.solve(&mut u);
            for (k, v) in u.iter_mut().enumerate() {
                *v *= row_scale(k, &self.angular_velocities);
            }
            let size = u.norm();
            if !(size.is_finite() && size > 0.0) {
                return false;
            }
            // n = x / |x| (scaled); σ = 1 / |x|.
            self.dq.copy_from(&(&u / size));
        }
        // φ and the pivot at q ± s n.
        let p0 = self.lu.pivot_ratio();
        self.phi_at.copy_from(&self.eval.phi);
        copy(&mut self.q_old, &self.q);
        let s = CURVATURE_STEP;
        let mut step = self.dq.clone();
        for (k, v) in step.iter_mut().enumerate() {
            *v /= row_scale(k, &self.angular_velocities);
        }
        let mut pivots = 0.0;
        for side in [1.0, -1.0] {
            copy(&mut self.q, &self.q_old);
            model.integrate(self.q.as_mut_slice(), step.as_slice(), side * s);
            self.eval_at_q(model, PHI_AND_JACOBIAN);
            // (A failed factorisation counts as a zero pivot.)
            if self.lu.factor_jacobian(&self.eval.jac, false) {
                pivots += self.lu.pivot_ratio();
            }
            if side > 0.0 {
                self.phi_side.copy_from(&self.eval.phi);
            }
        }
        // h = (φ₊ + φ₋ − 2φ) / s², its largest scaled row.
        let h = (0..self.phi_at.len()).fold(0.0f64, |m, k| {
            let d = self.phi_side[k] + self.eval.phi[k] - 2.0 * self.phi_at[k];
            m.max((d / (s * s) * row_scale(k, &self.angle_rows)).abs())
        });
        // Back to `q`, its φ, φ_q and factorisation.
        copy(&mut self.q, &self.q_old);
        copy(&mut self.eval.phi, &self.phi_at);
        self.eval_at_q(model, EvalParts::JACOBIAN);
        let refactored = self.lu.factor_jacobian(&self.eval.jac, false);
        debug_assert!(
            refactored && self.lu.pivot_ratio() == p0,
            "the same factorisation"
        );
        // Near a singular position at t₀ along n the pivot is a·|t − t₀|; from q ± s n with
        // |t₀| < s, a = (p₊ + p₋) / 2s, and |t₀| = p₀ / a. φ there differs by h t₀² / 2.
        let slope = pivots / (2.0 * s);
        if slope.is_nan() || slope <= 0.0 {
            return false;
        }
        let t0 = p0 / slope;
        t0 < s && 0.5 * h * t0 * t0 <= SINGULAR_WITHIN * POSITION_TOL
    }

    /// Chord steps from `q`, whose `res` [`Self::scaled_residual`] has just computed, with the
    /// factorisation of φ_q at the last solution, while each cuts
    /// the residual `res` by [`CHORD_CONTRACTION`] or more, at most [`MAX_CHORD`] of them; returns
    /// how many were taken. Along a trajectory the last solution is one sample back and its φ_q
    /// is close to the one here: on the shipped slider-crank a chord step cuts the residual of the
    /// prediction about 300-fold, so that two or three steps reach the tolerance, which costs less
    /// than the factorisation a Newton step would need first. A step that contracts less (a
    /// stale factorisation, a long move, a singular position near) is undone, and Newton goes on
    /// from where the chord steps got to; the solution they reach is the same, φ(q) = target to
    /// the tolerance, and it gets its own factorisation.
    ///
    /// A step expected to converge ([`CHORD_EXPECTED`]) evaluates φ_q with φ, as the solution's
    /// factorisation will need it: one evaluation of the body states and one walk of the rows
    /// less a sample, at the price of an unused φ_q where the expectation fails. Also returns
    /// whether φ_q is so evaluated at the final `q`.
    fn chord_steps(
        &mut self,
        model: &dyn Model,
        targets: &DriveTargets,
        res: &mut f64,
    ) -> (usize, bool) {
        let mut taken = 0;
        let mut jacobian_at_q = false;
        // `step` holds φ − target at `q`: [`Self::scaled_residual`] left it there, before the
        // first step (in the caller) and after each step taken.
        while *res > POSITION_TOL && taken < MAX_CHORD {
            self.solve_rows_from_step();
            let biggest = self.step_over_limit();
            // (NaN included: a broken factorisation.)
            if biggest.is_nan() || biggest > 1.0 {
                break;
            }
            copy(&mut self.q_old, &self.q);
            model.integrate(self.q.as_mut_slice(), self.dq.as_slice(), -1.0);
            jacobian_at_q = *res <= CHORD_EXPECTED * POSITION_TOL;
            self.eval_at_q(
                model,
                if jacobian_at_q {
                    PHI_AND_JACOBIAN
                } else {
                    EvalParts::PHI
                },
            );
            let new_res = self.scaled_residual(model, targets);
            if new_res.is_nan() || new_res > CHORD_CONTRACTION * *res {
                self.q.copy_from(&self.q_old);
                self.eval_at_q(model, EvalParts::PHI);
                jacobian_at_q = false;
                break;
            }
            self.correction += 0.5 * biggest;
            *res = new_res;
            taken += 1;
        }
        (taken, jacobian_at_q)
    }

    /// The largest component of the step `dq` over its limit: 0.5 rad in any angle, half the
    /// length scale in any position.
    fn step_over_limit(&self) -> f64 {
        max_over(self.dq.as_slice(), &self.step_limits)
    }

    /// Brings `parts` of the constraint terms at `q` (with zero velocities) up to date.
    fn eval_at_q(&mut self, model: &dyn Model, parts: EvalParts) {
        model.eval_parts(
            self.q.as_slice(),
            self.zero.as_slice(),
            parts,
            &mut self.eval,
        );
    }

    /// Evaluates φ_q at `q`, whose φ is already evaluated, and factorises it.
    fn factor_at_q(&mut self, model: &dyn Model) -> Result<(), AssemblyFailure> {
        self.eval_at_q(model, EvalParts::JACOBIAN);
        self.factor()
    }

    /// Velocities (eq. 3) and accelerations (eq. 4) at the solved position. Evaluates the bias
    /// φ̇_q v for γ; φ and φ_q at the position are already evaluated and φ_q is factorised by
    /// [`Self::solve_position`].
    pub fn solve_rates(&mut self, model: &dyn Model, targets: &DriveTargets) {
        self.step.as_mut_slice().fill(0.0);
        for (d, v) in model.drivers().iter().zip(&targets.velocity) {
            self.step[d.row] = *v;
        }
        self.solve_rows_from_step();
        // (Trading buffers: `dq` is scratch.)
        std::mem::swap(&mut self.v, &mut self.dq);
        model.eval_parts(
            self.q.as_slice(),
            self.v.as_slice(),
            EvalParts::BIAS,
            &mut self.eval,
        );
        for (s, b) in self
            .step
            .as_mut_slice()
            .iter_mut()
            .zip(self.eval.bias.as_slice())
        {
            *s = -b;
        }
        for (d, a) in model.drivers().iter().zip(&targets.acceleration) {
            self.step[d.row] += *a;
        }
        self.solve_rows_from_step();
        std::mem::swap(&mut self.vdot, &mut self.dq);
    }

    /// Taylor prediction of the next configuration, `dt` later, so that the position solve
    /// starts close: to third order, the jerk from the last two samples' accelerations; where
    /// positions are vectors ([`Model::positions_are_vectors`]) and the step is about the last
    /// one, to fifth order, the quintic through position, velocity and acceleration at both
    /// samples. On the shipped slider-crank the fifth order cuts the prediction's error about
    /// 30-fold, which saves one of the three chord steps of [`Self::solve_position`]. With a
    /// third sample of history at about the same step, to eighth order (`predict_octic`), where
    /// it agrees with the fifth: about fifty times closer again on the slider-crank, which saves
    /// another chord step on most samples. Returns the size of the predicted move, measured as
    /// [`Self::correction`] is.
    pub fn predict(&mut self, model: &dyn Model, dt: f64) -> f64 {
        let ratio = dt / self.dt_before;
        let ratio2 = self.dt_before2 / self.dt_before;
        let vectors = model.positions_are_vectors();
        if self.dt_before2 > 0.0
            && vectors
            && (0.5..=2.0).contains(&ratio)
            && (0.5..=2.0).contains(&ratio2)
        {
            if let Some(moved) = self.predict_octic(dt) {
                self.dt_before2 = self.dt_before;
                self.dt_before = dt;
                return moved * dt.abs();
            }
        }
        // The history moves on by a sample: before → before the last.
        self.q_before2.copy_from(&self.q_before);
        self.v_before2.copy_from(&self.v_before);
        self.vdot_before2.copy_from(&self.vdot_before);
        self.dt_before2 = self.dt_before;
        if self.dt_before > 0.0 && vectors && (0.5..=2.0).contains(&ratio) {
            let moved = self.predict_quintic(dt);
            self.dt_before = dt;
            return moved * dt.abs();
        } else {
            self.dq.copy_from(&self.v);
            self.dq.axpy(0.5 * dt, &self.vdot, 1.0);
            if self.dt_before > 0.0 {
                // + dt²/6 · (v̇ − v̇_before)/dt_before
                let c = dt * dt / (6.0 * self.dt_before);
                self.dq.axpy(c, &self.vdot, 1.0);
                self.dq.axpy(-c, &self.vdot_before, 1.0);
            }
            self.q_before.copy_from(&self.q);
            self.v_before.copy_from(&self.v);
            self.vdot_before.copy_from(&self.vdot);
        }
        self.dt_before = dt;
        model.integrate(self.q.as_mut_slice(), self.dq.as_slice(), dt);
        self.scaled_norm(model, &self.dq) * dt.abs()
    }

    /// The predicted rate `dq` (the move over `dt`) of the polynomial p(τ) = q + vτ + aτ²/2 +
    /// c₃τ³ + c₄τ⁴ + c₅τ⁵ that also takes the position, velocity and acceleration of the sample
    /// before, at τ = h = −dt_before; and the history moved on by a sample (this one's q, v, v̇
    /// become the "before" of the next). With yₖ = cₖhᵏ and the misfits R₀ = q_b − (q + vh +
    /// ah²/2), R₁ = v_b − (v + ah), R₂ = a_b − a, the three conditions at h are y₃ + y₄ + y₅ = R₀,
    /// 3y₃ + 4y₄ + 5y₅ = R₁h, 6y₃ + 12y₄ + 20y₅ = R₂h², and the terms at τ = dt are Σ yₖ (dt/h)ᵏ.
    ///
    /// One pass over the coordinates (positions are vectors here, nq = nv, and
    /// [`Model::integrate`] is plain addition), without index checks: it runs at every sample.
    /// The same pass moves `q` by dt·dq and returns [`Self::scaled_norm`] of `dq`, the same
    /// arithmetic as the integration and the norm after it.
    fn predict_quintic(&mut self, dt: f64) -> f64 {
        let h = -self.dt_before;
        let r = dt / h;
        let (r3, r4, r5) = (r * r * r, r * r * r * r, r * r * r * r * r);
        // (Over slices: the matrix iterators of a DVector cost more than the arithmetic here.)
        let l = self.length_scale;
        let mut norm = 0.0f64;
        let coordinates = self
            .q
            .as_mut_slice()
            .iter_mut()
            .zip(self.v.as_slice())
            .zip(self.vdot.as_slice())
            .zip(self.q_before.as_mut_slice())
            .zip(self.v_before.as_mut_slice())
            .zip(self.vdot_before.as_mut_slice())
            .zip(self.dq.as_mut_slice())
            .zip(&self.angular_velocities);
        for (((((((qi, &v), &a), qb), vb), ab), dq), &angular) in coordinates {
            let q = *qi;
            // v + (dt/2)·a, as `axpy` adds it.
            let mut d = 0.5 * dt * a + v;
            let r0 = *qb - (q + v * h + 0.5 * a * h * h);
            let r1 = (*vb - (v + a * h)) * h;
            let r2 = (*ab - a) * h * h;
            let y3 = 10.0 * r0 - 4.0 * r1 + 0.5 * r2;
            let y4 = -15.0 * r0 + 7.0 * r1 - r2;
            let y5 = 6.0 * r0 - 3.0 * r1 + 0.5 * r2;
            d += (y3 * r3 + y4 * r4 + y5 * r5) / dt;
            *dq = d;
            (*qb, *vb, *ab) = (q, v, a);
            *qi += dt * d;
            norm = norm.max(if angular { d.abs() } else { d.abs() / l });
        }
        norm
    }

    /// The predicted rate `dq` of the polynomial of degree 8 through position, velocity and
    /// acceleration at this sample and the two before (Hermite interpolation, extrapolated one
    /// step), with the history moved on by a sample, `q` moved by dt·dq; returns
    /// [`Self::scaled_norm`] of `dq`, as [`Self::predict_quintic`] does. The prediction is a
    /// fixed combination of the nine values ([`hermite_weights`], computed once for a step
    /// pattern). On the shipped slider-crank it lands closer than the fifth order, which saves
    /// one of the chord steps of [`Self::solve_position`].
    fn predict_octic(&mut self, dt: f64) -> Option<f64> {
        let (r1, r2) = (self.dt_before / dt, self.dt_before2 / dt);
        // (The steps are differences of sample times, equal up to rounding: the weights for
        // nearly the same ratios serve, the prediction being only the solve's start.)
        let [c1, c2] = self.octic.0;
        if (r1 - c1).abs() > WEIGHTS_REUSE * r1 || (r2 - c2).abs() > WEIGHTS_REUSE * r2 {
            let octic: [f64; 9] = hermite_weights(&[0.0, -r1, -(r1 + r2)]);
            let fifth: [f64; 6] = hermite_weights(&[0.0, -r1]);
            // (The fifth order's values in the octic's order: q₀ q₁ q̇₀ q̇₁ q̈₀ q̈₁ at 0 1 3 4 6 7.)
            let mut apart = octic;
            for (k, i) in [0, 1, 3, 4, 6, 7].into_iter().enumerate() {
                apart[i] -= fifth[k];
            }
            self.octic = ([r1, r2], octic, apart);
        }
        let (w, apart_w) = (&self.octic.1, &self.octic.2);
        let n = self.dq.len();
        let history = OcticHistory {
            q: &self.q.as_slice()[..n],
            v: &self.v.as_slice()[..n],
            a: &self.vdot.as_slice()[..n],
            qb: &self.q_before.as_slice()[..n],
            vb: &self.v_before.as_slice()[..n],
            ab: &self.vdot_before.as_slice()[..n],
            qb2: &self.q_before2.as_slice()[..n],
            vb2: &self.v_before2.as_slice()[..n],
            ab2: &self.vdot_before2.as_slice()[..n],
        };
        let (dq, offs) = (self.dq.as_mut_slice(), &mut self.octic_apart[..n]);
        octic_moves(w, apart_w, dt, &history, dq, offs);
        // The largest scaled |dq| and difference. (By comparisons: the maxima start at 0 and take
        // only what compares greater, so that a NaN leaves them as `f64::max` would, at half its
        // instructions.)
        let (mut norm, mut apart) = (0.0f64, 0.0f64);
        for ((d, off), &unit) in dq.iter().zip(offs.iter()).zip(&self.velocity_units) {
            let (d, off) = (d.abs() / unit, off.abs() / unit);
            if d > norm {
                norm = d;
            }
            if off > apart {
                apart = off;
            }
        }
        // Where the two orders disagree (a sharp turn of the path, near a change point) the
        // higher one is no safer: the fifth order, whose steps stay on the branch, is taken.
        if apart > OCTIC_AGREEMENT * norm * dt.abs() {
            return None;
        }
        // The history moves on by a sample (buffers traded, then this sample's copied in).
        std::mem::swap(&mut self.q_before2, &mut self.q_before);
        std::mem::swap(&mut self.v_before2, &mut self.v_before);
        std::mem::swap(&mut self.vdot_before2, &mut self.vdot_before);
        copy(&mut self.q_before, &self.q);
        copy(&mut self.v_before, &self.v);
        copy(&mut self.vdot_before, &self.vdot);
        for (qi, &d) in self.q.as_mut_slice().iter_mut().zip(self.dq.as_slice()) {
            *qi += dt * d;
        }
        Some(norm)
    }

    /// Drops the acceleration history of [`Self::predict`]'s third-order term: the next prediction
    /// is second order (after a move that was not one sample step, e.g. a continuation).
    pub fn forget_predictor(&mut self) {
        self.dt_before = 0.0;
        self.dt_before2 = 0.0;
    }

    /// Largest component of a velocity-space vector, angles as they are and lengths over the length
    /// scale.
    pub fn scaled_norm(&self, model: &dyn Model, dv: &DVector<f64>) -> f64 {
        debug_assert_eq!(
            model.nv(),
            self.angular_velocities.len(),
            "the model of `self`"
        );
        // (Over the slice: the matrix iterator of a DVector costs more than the arithmetic here.)
        dv.as_slice()
            .iter()
            .zip(&self.angular_velocities)
            .fold(0.0f64, |b, (v, &angular)| {
                b.max(if angular {
                    v.abs()
                } else {
                    v.abs() / self.length_scale
                })
            })
    }
}

/// The largest |xᵢ| / unitᵢ, from 0: by comparisons, which skip a NaN as `f64::max` does (the
/// maximum starts at 0 and takes only what compares greater), at fewer instructions.
fn max_over(x: &[f64], unit: &[f64]) -> f64 {
    x.iter().zip(unit).fold(0.0f64, |m, (v, &u)| {
        let v = v.abs() / u;
        if v > m {
            v
        } else {
            m
        }
    })
}

/// The values `predict_octic` combines, coordinate by coordinate: this sample's position,
/// velocities and accelerations, and those of the two samples before.
struct OcticHistory<'a> {
    q: &'a [f64],
    v: &'a [f64],
    a: &'a [f64],
    qb: &'a [f64],
    vb: &'a [f64],
    ab: &'a [f64],
    qb2: &'a [f64],
    vb2: &'a [f64],
    ab2: &'a [f64],
}

/// `predict_octic`'s rates dq = (Σ wᵢ yᵢ)/dt and the differences of the two orders' moves
/// Σ (apart)ᵢ yᵢ, coordinate by coordinate. A loop of its own, with no reduction in it and its
/// outputs `&mut` parameters (so that they overlap no input), which the compiler runs two
/// coordinates at a time (the same operations on each, so the same values): with the maxima in
/// the loop it ran one coordinate at a time (callgrind, slider-crank: 1.07k instructions a
/// prediction then, 1.00k with this loop and the maxima after it by comparisons).
#[inline(never)]
fn octic_moves(
    w: &[f64; 9],
    apart_w: &[f64; 9],
    dt: f64,
    h: &OcticHistory,
    dq: &mut [f64],
    offs: &mut [f64],
) {
    let n = dq.len();
    let dt2 = dt * dt;
    let (q, v, a) = (&h.q[..n], &h.v[..n], &h.a[..n]);
    let (qb, vb, ab) = (&h.qb[..n], &h.vb[..n], &h.ab[..n]);
    let (qb2, vb2, ab2) = (&h.qb2[..n], &h.vb2[..n], &h.ab2[..n]);
    let offs = &mut offs[..n];
    for i in 0..n {
        // The moves as combinations of the nine values: the weights of the positions sum to 1
        // (to 0 for the difference of the two orders), so q itself drops out.
        let (d1, d2) = (qb[i] - q[i], qb2[i] - q[i]);
        let (v, vb, vb2) = (dt * v[i], dt * vb[i], dt * vb2[i]);
        let (a, ab, ab2) = (dt2 * a[i], dt2 * ab[i], dt2 * ab2[i]);
        let moved = w[1] * d1
            + w[2] * d2
            + w[3] * v
            + w[4] * vb
            + w[5] * vb2
            + w[6] * a
            + w[7] * ab
            + w[8] * ab2;
        offs[i] = apart_w[1] * d1
            + apart_w[2] * d2
            + apart_w[3] * v
            + apart_w[4] * vb
            + apart_w[5] * vb2
            + apart_w[6] * a
            + apart_w[7] * ab
            + apart_w[8] * ab2;
        dq[i] = moved / dt;
    }
}

/// The weights of the Hermite extrapolation one step ahead through position, rate and
/// acceleration at the `nodes` (τ in units of the step; 0 and the samples before, negative):
/// p(1) = Σ wᵢ yᵢ for the values y = (the positions at the nodes, then the rates times the step,
/// then the accelerations times its square), p of degree 3·nodes − 1. The weights solve Vᵀw = e
/// for the confluent Vandermonde matrix V of those conditions on the monomials τᵏ, and e = (1ᵏ).
///
/// Fixed-size (M = 3·nodes conditions), so that no sample allocates (tests/allocation.rs).
fn hermite_weights<const M: usize>(nodes: &[f64]) -> [f64; M] {
    let n = nodes.len();
    debug_assert_eq!(3 * n, M, "three conditions a node");
    // a = Vᵀ, row-major: a[k][row] is V's entry (row, k).
    let mut a = [[0.0; M]; M];
    for (i, &t) in nodes.iter().enumerate() {
        for d in 0..3 {
            for (k, ak) in a.iter_mut().enumerate().skip(d) {
                // d-th derivative of τᵏ: k!/(k−d)! τ^(k−d).
                let falling: f64 = (0..d).map(|j| (k - j) as f64).product();
                ak[d * n + i] = falling * t.powi((k - d) as i32);
            }
        }
    }
    // Gaussian elimination with partial pivoting, once for a step pattern.
    let mut w = [1.0; M];
    for c in 0..M {
        let p = (c..M)
            .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
            .expect("rows left");
        assert!(
            a[p][c] != 0.0,
            "distinct nodes: the confluent Vandermonde matrix is regular"
        );
        a.swap(c, p);
        w.swap(c, p);
        let (done, below) = a.split_at_mut(c + 1);
        let pivot_row = &done[c];
        for (r, row) in below.iter_mut().enumerate() {
            let f = row[c] / pivot_row[c];
            for (x, &y) in row[c..].iter_mut().zip(&pivot_row[c..]) {
                *x -= f * y;
            }
            w[c + 1 + r] -= f * w[c];
        }
    }
    for c in (0..M).rev() {
        let tail: f64 = (c + 1..M).map(|j| a[c][j] * w[j]).sum();
        w[c] = (w[c] - tail) / a[c][c];
    }
    w
}

#[cfg(test)]
mod tests {
    use super::{hermite_weights, max_over};

    /// The norms by units are the norms by flags they replace, bit for bit: f64::max over the
    /// entries as they are (angles) or over the length scale (lengths), NaN and signed zeros
    /// among them.
    #[test]
    fn norms_by_units_are_the_norms_by_flags() {
        let l = 0.37;
        for seed in 0..50u32 {
            let x: Vec<f64> = (0..11u32)
                .map(|i| match (seed * 7 + i * 5) % 13 {
                    0 => f64::NAN,
                    1 => -0.0,
                    2 => 0.0,
                    k => ((seed * 11 + i * 3) as f64 * 0.77).sin() * 10f64.powi(k as i32 % 5 - 2),
                })
                .collect();
            let angle: Vec<bool> = (0..11u32).map(|i| (seed + i) % 3 == 0).collect();
            // As `scaled_residual` chose: the angle rows as they are, the others over l.
            let units: Vec<f64> = angle.iter().map(|&a| if a { 1.0 } else { l }).collect();
            let by_flags = x.iter().zip(&angle).fold(0.0f64, |r, (v, &a)| {
                let v = v.abs();
                r.max(if a { v } else { v / l })
            });
            assert_eq!(max_over(&x, &units).to_bits(), by_flags.to_bits());
            // As `step_over_limit` chose: over 0.5, or over half of l.
            let limits: Vec<f64> = angle
                .iter()
                .map(|&a| if a { 0.5 } else { 0.5 * l })
                .collect();
            let by_flags = x.iter().zip(&angle).fold(0.0f64, |b, (v, &a)| {
                b.max(if a {
                    v.abs() / 0.5
                } else {
                    v.abs() / (0.5 * l)
                })
            });
            assert_eq!(max_over(&x, &limits).to_bits(), by_flags.to_bits());
        }
    }

    /// The eighth-order weights extrapolate every polynomial of degree 8 or less exactly: p(1)
    /// from p, p′, p″ at 0, −r₁, −(r₁ + r₂), for even and uneven steps; and not one of degree 9.
    #[test]
    fn octic_weights_are_exact_to_degree_eight() {
        for (r1, r2) in [(1.0, 1.0), (0.7, 1.3), (1.9, 0.6)] {
            let w: [f64; 9] = hermite_weights(&[0.0, -r1, -(r1 + r2)]);
            let nodes = [0.0, -r1, -(r1 + r2)];
            let mut miss = 0.0f64;
            for k in 0..=9i32 {
                let kf = k as f64;
                let p = |t: f64| t.powi(k);
                let dp = |t: f64| if k >= 1 { kf * t.powi(k - 1) } else { 0.0 };
                let ddp = |t: f64| {
                    if k >= 2 {
                        kf * (kf - 1.0) * t.powi(k - 2)
                    } else {
                        0.0
                    }
                };
                let predicted: f64 = (0..3)
                    .map(|i| {
                        w[i] * p(nodes[i]) + w[3 + i] * dp(nodes[i]) + w[6 + i] * ddp(nodes[i])
                    })
                    .sum();
                if k <= 8 {
                    assert!(
                        (predicted - 1.0).abs() < 1e-9,
                        "r = ({r1}, {r2}), degree {k}: {predicted}"
                    );
                } else {
                    miss = (predicted - 1.0).abs();
                }
            }
            assert!(miss > 1e-3, "degree 9 reproduced too: {miss}");
        }
    }
}
