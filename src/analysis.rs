//! The analysis loop: every sample of the schedule through kinematics, dynamics and friction.
//!
//! [`Analysis`] is the per-scene workspace (Pinocchio's `Data` to the scene's `Model`): it holds
//! the kinematic state, the factorisations and the multiplier history used for warm starts, so
//! that a sample reuses what the previous one computed.

use crate::constraints::Model;
use crate::error::{Error, Result};
use crate::kinematics::{AssemblyFailure, DriveTargets, Kinematics};
use crate::model::JointKind;
use crate::report::{Dynamics, JointResult, LinkState, Report, Step, Summary};
use crate::scene::{Scene, Warning};
use crate::solve::{self, Criterion, Failure, FrictionTerm, Method, Problem};
use equations::Equations;
use nalgebra::DVector;
use std::time::Instant;
use warm_start::LoadHistory;

mod equations;
mod warm_start;

/// How to analyse.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// The friction method.
    pub method: Method,
    /// When to stop the friction iteration.
    pub criterion: Criterion,
    /// Add each moving link's centre-of-mass motion to every step (report extension).
    pub link_states: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            method: Method::Newton,
            criterion: Criterion::Relative(1e-10),
            link_states: false,
        }
    }
}

/// Relative speed below which a joint counts as at rest (sign(0) = 0).
const ZERO_SPEED: f64 = 1e-10;
/// Largest change of a driven angle (rad) taken in one assembly step; longer moves are split.
const MAX_ANGLE_STEP: f64 = 0.2;
/// A Newton correction longer than this times the predicted move counts as a jump to another
/// assembly branch (a prediction on the branch is wrong by a small fraction of its move).
const BRANCH_JUMP: f64 = 0.5;
/// Correction (rad, or length over the length scale) always accepted, for moves near zero.
const ASSEMBLY_FLOOR: f64 = 1e-6;
/// Smallest continuation step, as a fraction of the first (the path then crosses a singular
/// position, or the drive position is out of reach).
const MIN_PIECE: f64 = 1e-3;
/// Bound on the continuation steps tried for one sample.
const MAX_ATTEMPTS: usize = 10_000;
/// Pivot ratio of φ_q below which a sample is flagged as near a singular position.
const NEAR_SINGULAR: f64 = 1e-8;

/// What one sample computed, before it becomes a report row.
#[derive(Debug, Clone)]
pub struct SampleResult {
    /// The multipliers λ (the reactions in the model's coordinates).
    pub lambda: DVector<f64>,
    /// Friction iterations spent.
    pub iterations: usize,
    /// Final relative residual of the dynamic equations.
    pub residual: f64,
    /// The report's flags for this sample.
    pub flags: Vec<String>,
    /// Friction on the child about/along the axis, per mechanism joint.
    pub friction: Vec<f64>,
    /// Child relative to parent about/along the axis (rad/s or m/s), per mechanism joint.
    pub relative_velocity: Vec<f64>,
    /// Drive efforts of the same motion without any friction (for comparison and plots).
    pub frictionless_efforts: Vec<f64>,
    /// For joints at rest (sign(0) = 0): the range [min, max] of friction the sample admits.
    pub friction_range: Vec<Option<[f64; 2]>>,
}

/// Buffers of the hot loop, reused from one sample to the next so that a sample allocates nothing
/// once the first has sized them (issue 4, item 5).
struct Scratch {
    /// The equations' buffers between samples.
    equations: Equations,
    /// The state before the sample, restored when it fails (its configuration also when the
    /// position prediction's correction fails).
    saved: (DVector<f64>, DVector<f64>, DVector<f64>),
    /// Drive positions the assembly starts from.
    from: Vec<f64>,
    /// The multipliers (μ when the constraints are redundant).
    lambda: DVector<f64>,
    /// The frictionless multipliers.
    pure: DVector<f64>,
    /// The friction range's problem at a joint at rest: its terms, b and multipliers.
    range: (Vec<FrictionTerm>, DVector<f64>, DVector<f64>),
    /// Its start: f(0), the sample's friction magnitudes and the resting joint's at the sample's
    /// loads (see `solve_sample`), then for the second side the extrapolation from the first.
    range_start: Vec<f64>,
    /// f(0) kept while `range_start` holds the second side's start.
    range_middle: Vec<f64>,
}

/// `terms` ← `from` followed by `rest` with its friction on `side` (±1), over the storage `terms`
/// already holds (the geometry's vectors are overwritten in place, not reallocated).
fn copy_terms(
    from: &[FrictionTerm],
    rest: &FrictionTerm,
    side: f64,
    terms: &mut Vec<FrictionTerm>,
) {
    terms.truncate(from.len() + 1);
    for (k, src) in from.iter().chain([rest]).enumerate() {
        if k == terms.len() {
            terms.push(src.clone());
        }
        let dst = &mut terms[k];
        (dst.joint, dst.law, dst.constant) = (src.joint, src.law, src.constant);
        dst.geometry.dir.clone_from(&src.geometry.dir);
        dst.geometry.load.clone_from(&src.geometry.load);
    }
    for e in &mut terms[from.len()].geometry.dir {
        e.1 *= side;
    }
}

/// `efforts` ← the drive efforts −λ[row] of `model`'s drivers at multipliers `lambda`, over the
/// storage when it has their number (a `clear` and `extend` cost more for the usual one or two).
fn drive_efforts(model: &dyn Model, lambda: &[f64], efforts: &mut Vec<f64>) {
    let drivers = model.drivers();
    if efforts.len() != drivers.len() {
        efforts.clear();
        efforts.resize(drivers.len(), 0.0);
    }
    for (e, d) in efforts.iter_mut().zip(drivers) {
        *e = -lambda[d.row];
    }
}

/// Sets `v` to `n` zeros, reusing its storage when it already has that length (nalgebra's
/// `clone_from` allocates anew).
fn zeros(v: &mut DVector<f64>, n: usize) {
    if v.len() == n {
        // Over the slice: nalgebra's `fill` walks the matrix by strides, several times slower.
        v.as_mut_slice().fill(0.0);
    } else {
        *v = DVector::zeros(n);
    }
}

impl SampleResult {
    /// A result to pass to [`Analysis::sample_into`], which sizes it.
    pub fn empty() -> Self {
        Self {
            lambda: DVector::zeros(0),
            iterations: 0,
            residual: 0.0,
            flags: Vec::new(),
            friction: Vec::new(),
            relative_velocity: Vec::new(),
            frictionless_efforts: Vec::new(),
            friction_range: Vec::new(),
        }
    }
}

/// Per-scene workspace.
///
/// The [`Scene`] holds what every sample shares; an `Analysis` holds what one sample computes and
/// the next reuses: the assembled configuration (the starting guess of the next assembly), the
/// factorisations, and the multipliers of the last samples, extrapolated into Newton's warm start.
/// Build one per thread with [`Analysis::new`] and consume it with [`Analysis::run`]; the
/// [`Scene::new`] example compares the three methods.
pub struct Analysis<'s> {
    scene: &'s Scene,
    /// Kinematic state of the last sample solved: positions, velocities, accelerations, φ_q.
    pub kin: Kinematics,
    solver: solve::Workspace,
    /// The friction loads of the last samples, for the warm start.
    history: LoadHistory,
    /// The last sample solved, whose state `kin` holds (None before the first).
    last_solved: Option<usize>,
    targets: DriveTargets,
    moment_rows: Vec<bool>,
    /// The method of the last sample solved (for messages).
    method: Method,
    scratch: Scratch,
}

impl<'s> Analysis<'s> {
    /// A workspace for `scene`, allocated once; solve its samples with [`Self::run`] (or one at a
    /// time with [`Self::sample`]). One per thread: a sweep shares the scene, not the workspace.
    pub fn new(scene: &'s Scene) -> Self {
        let model = scene.model.as_ref();
        let mut kin = Kinematics::new(model);
        // φ_q's pattern was analysed by the scene's degrees-of-freedom check (large mechanisms):
        // the first sample's factorisation starts from that structure.
        if let Some(pattern) = &scene.jacobian_pattern {
            kin.lu.adopt_pattern(pattern);
        }
        Self {
            scene,
            kin,
            solver: solve::Workspace::new(model.nv()),
            history: LoadHistory::new(scene.mechanism.joints.len()),
            last_solved: None,
            targets: DriveTargets::default(),
            moment_rows: (0..model.nv())
                .map(|i| model.velocity_is_angular(i))
                .collect(),
            method: Method::Newton,
            scratch: Scratch {
                equations: Equations::default(),
                saved: (
                    DVector::zeros(model.nq()),
                    DVector::zeros(model.nv()),
                    DVector::zeros(model.nv()),
                ),
                from: Vec::new(),
                lambda: DVector::zeros(model.nv()),
                pure: DVector::zeros(model.nv()),
                range: (Vec::new(), DVector::zeros(0), DVector::zeros(0)),
                range_start: Vec::new(),
                range_middle: Vec::new(),
            },
        }
    }

    fn model(&self) -> &'s dyn Model {
        self.scene.model.as_ref()
    }

    fn describe(&self, k: usize) -> String {
        let s = &self.scene.schedule;
        let sample = &s.samples[k];
        let drives: Vec<String> = s
            .joints
            .iter()
            .zip(&sample.position)
            .map(|(&j, &p)| {
                let joint = &self.scene.mechanism.joints[j];
                if joint.kind == JointKind::Prismatic {
                    format!("{} = {p:.6} m", joint.name)
                } else {
                    format!("{} = {:.4}°", joint.name, p.to_degrees())
                }
            })
            .collect();
        format!(
            "sample {k} (t = {:.6} s, {})",
            sample.time,
            drives.join(", ")
        )
    }

    fn set_targets(&mut self, k: usize) {
        let s = &self.scene.schedule.samples[k];
        let t = &mut self.targets;
        for (to, from) in [
            (&mut t.position, &s.position),
            (&mut t.velocity, &s.velocity),
            (&mut t.acceleration, &s.acceleration),
        ] {
            // Over the storage when the length is the same (every sample but the first):
            // `clone_from` truncates and extends. One drive (the usual case) by assignment: a
            // `copy_from_slice` of one entry is a call to `memcpy`, 20 instructions each.
            match (to.as_mut_slice(), from.as_slice()) {
                ([t], [f]) => *t = *f,
                (t, f) if t.len() == f.len() => t.copy_from_slice(f),
                _ => to.clone_from(from),
            }
        }
    }

    /// Moves the configuration to sample `k`: assembly from the URDF configuration for the first
    /// sample, a Taylor prediction from the previous one after that.
    ///
    /// For a move of at most one assembly step ([`MAX_ANGLE_STEP`] rad, a quarter of the length
    /// scale) the prediction is corrected by Newton ([`Kinematics::solve_position`]). It is
    /// accepted when Newton converges and moves `q` by less than [`BRANCH_JUMP`] times the
    /// predicted move: a corrector that travels further than the prediction has left the branch the
    /// mechanism was on (Newton landing on the other assembly mode). Otherwise, for longer moves
    /// and for the first sample, the move is made by [`Self::continue_drives`], in small steps of
    /// the drive coordinates.
    fn position(&mut self, k: usize) -> Result<()> {
        let model = self.model();
        let mut from = std::mem::take(&mut self.scratch.from);
        if let Some(last) = self.last_solved {
            // From the last sample that was solved (the previous one, unless it was skipped).
            let samples = &self.scene.schedule.samples;
            // A move longer than one assembly step goes straight to the continuation: over a long
            // move the prediction is poor and a converged Newton proves nothing about the branch.
            if self.span(&samples[last].position, &samples[k].position) <= 1.0 {
                let dt = samples[k].time - samples[last].time;
                // (`sample_into` saved the configuration to come back to.)
                let moved = self.kin.predict(model, dt);
                self.set_targets(k);
                match self.kin.solve_position(model, &self.targets) {
                    Ok(_) if self.kin.correction <= BRANCH_JUMP * moved + ASSEMBLY_FLOOR => {
                        self.scratch.from = from;
                        return Ok(());
                    }
                    _ => self
                        .kin
                        .q
                        .as_mut_slice()
                        .copy_from_slice(self.scratch.saved.0.as_slice()),
                }
            }
            // The continuation's steps are not samples: the next prediction starts afresh.
            self.kin.forget_predictor();
            from.clone_from(&samples[last].position);
        } else {
            // Assemble at the drives' URDF values first: the branch nearest the written configuration.
            // Until a sample is solved `kin.q` is the URDF configuration q0 (`Kinematics::new`
            // starts there and a failed sample restores it): no copy of q0 is made. The rates'
            // argument is any velocity (only the positions are taken).
            let (q0, v) = (self.kin.q.as_slice(), self.kin.v.as_slice());
            from.clear();
            from.extend(model.drivers().iter().map(|d| {
                model
                    .joint_coordinate(d.joint, q0, v)
                    .expect("driven joints have a coordinate")
                    .0
            }));
        }
        let first = self.last_solved.is_none();
        // The reference assembly at `from`, written over the targets' positions (`set_targets`
        // restores the sample's right after): the position solve reads no rates, and a
        // `DriveTargets` of its own was three allocations dropped within the sample.
        self.targets.position.clone_from(&from);
        // Also factorises φ_q at the start, which the continuation's tangent needs.
        let reference_iterations = self
            .kin
            .solve_position(model, &self.targets)
            .map_err(|f| self.no_assembly(k, f, first))?;
        self.set_targets(k);
        // Drives already at the targets (a first sample at the URDF values, the usual start of a
        // schedule): the reference assembly is the sample's. A continuation of no length and a
        // solve at the same targets would start at its converged configuration and leave it as
        // it is (a Newton solve takes no step there), so they are not run: on the targets'
        // slider-crank they were 10k instructions of each run's first sample. A reference solve
        // that ended only loosely converged (at its iteration limit) is iterated on as before.
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        let converged = reference_iterations < crate::kinematics::MAX_NEWTON;
        if !(converged && same(&from, &self.targets.position)) {
            // (Taken out for the continuation, which does not read the targets: no clone.)
            let to = std::mem::take(&mut self.targets.position);
            let continued = self.continue_drives(&from, &to);
            self.targets.position = to;
            continued.map_err(|f| self.no_assembly(k, f, false))?;
            // Exactly at the targets (the last step ends there up to rounding).
            self.kin
                .solve_position(model, &self.targets)
                .map_err(|f| self.no_assembly(k, f, false))?;
        }
        self.scratch.from = from;
        Ok(())
    }

    /// Continuation in the drive coordinates from the solved configuration at `from` (φ_q
    /// factorised there) to `to`: the drives move along the segment s ∈ [0, 1], each step
    /// predicted to second order along the path (q′ and q″ with respect to s, from the velocity
    /// and acceleration equations with drive rate `to − from` and no drive acceleration) and
    /// corrected by Newton. A step is cut to 0.4 of its length when Newton fails or travels
    /// further than [`BRANCH_JUMP`] times the predicted move (a jump to another branch), down to
    /// [`MIN_PIECE`] of the first step; a step that small is accepted whenever Newton converges
    /// (the path crosses a singular position there, where the branches meet). After a step taken
    /// the next may be twice as long, up to the first.
    fn continue_drives(&mut self, from: &[f64], to: &[f64]) -> Result<(), AssemblyFailure> {
        let model = self.model();
        let span = self.span(from, to);
        let max_piece = 1.0 / span.ceil().max(1.0);
        let mut piece = max_piece;
        let mut s = 0.0;
        let tangent_targets = DriveTargets {
            position: to.to_vec(),
            velocity: from.iter().zip(to).map(|(a, b)| b - a).collect(),
            acceleration: vec![0.0; to.len()],
        };
        let mut attempts = 0;
        while s < 1.0 - 1e-12 {
            // q′, q″ at the current point, then the steps from it.
            self.kin.solve_rates(model, &tangent_targets);
            let (start, dq, ddq) = (
                self.kin.q.clone(),
                self.kin.v.clone(),
                self.kin.vdot.clone(),
            );
            loop {
                attempts += 1;
                let h = piece.min(1.0 - s);
                let mut dv = dq.clone();
                dv.axpy(0.5 * h, &ddq, 1.0);
                self.kin.q.copy_from(&start);
                model.integrate(self.kin.q.as_mut_slice(), dv.as_slice(), h);
                let moved = self.kin.scaled_norm(model, &dv) * h;
                let mid = DriveTargets {
                    position: from
                        .iter()
                        .zip(to)
                        .map(|(a, b)| a + (b - a) * (s + h))
                        .collect(),
                    ..Default::default()
                };
                let result = self.kin.solve_position(model, &mid);
                let smallest = piece <= MIN_PIECE * max_piece || attempts > MAX_ATTEMPTS;
                match result {
                    Ok(_)
                        if smallest
                            || self.kin.correction <= BRANCH_JUMP * moved + ASSEMBLY_FLOOR =>
                    {
                        s += h;
                        piece = (2.0 * piece).min(max_piece);
                        break;
                    }
                    Err(f) if smallest => {
                        self.kin.q.copy_from(&start);
                        return Err(f);
                    }
                    // Not a round factor: halving would keep landing on the same drive value.
                    _ => piece *= 0.4,
                }
            }
        }
        Ok(())
    }

    /// The largest drive move from `from` to `to` in units of the assembly step ([`MAX_ANGLE_STEP`]
    /// rad, a quarter of the length scale for prismatic drives).
    fn span(&self, from: &[f64], to: &[f64]) -> f64 {
        let length = self.model().length_scale();
        self.scene
            .schedule
            .joints
            .iter()
            .zip(from.iter().zip(to))
            .fold(0.0f64, |m, (&j, (a, b))| {
                let unit = if self.scene.mechanism.joints[j].kind == JointKind::Prismatic {
                    0.25 * length
                } else {
                    MAX_ANGLE_STEP
                };
                m.max((b - a).abs() / unit)
            })
    }

    fn no_assembly(&self, k: usize, f: AssemblyFailure, reference: bool) -> Error {
        let why = match f {
            AssemblyFailure::Singular { pivot_ratio } => format!(
                "the constraint Jacobian is singular there (relative pivot {pivot_ratio:.1e}): a singular position, or a loop that cannot close"
            ),
            AssemblyFailure::NoConvergence { residual } => format!(
                "the loops do not close (remaining constraint error {residual:.3e} relative): the drive position is out of reach of the mechanism, or a loop cannot close"
            ),
        };
        let what = if reference {
            "cannot assemble the mechanism from its URDF configuration"
        } else {
            "no assembly"
        };
        Error::NoSolution {
            sample: k,
            message: format!("{}: {what}: {why}", self.describe(k)),
        }
    }

    /// Solves sample `k`. After a failure the workspace returns to the last solved sample, so that
    /// [`Self::run_skipping`] can go on with the next one.
    pub fn sample(&mut self, k: usize, opts: &Options) -> Result<SampleResult> {
        let mut out = SampleResult::empty();
        self.sample_into(k, opts, &mut out)?;
        Ok(out)
    }

    /// [`Self::sample`] into `out`, reusing its storage: the loop that solves sample after sample
    /// with one result allocates nothing per sample (unless a sample is flagged or has a joint at
    /// rest). On failure `out` holds no meaningful values.
    pub fn sample_into(&mut self, k: usize, opts: &Options, out: &mut SampleResult) -> Result<()> {
        let (q, v, vdot) = &mut self.scratch.saved;
        // Slice copies: nalgebra's `copy_from` walks the entries one by one.
        q.as_mut_slice().copy_from_slice(self.kin.q.as_slice());
        v.as_mut_slice().copy_from_slice(self.kin.v.as_slice());
        vdot.as_mut_slice()
            .copy_from_slice(self.kin.vdot.as_slice());
        match self.solve_sample(k, opts, out) {
            Ok(()) => {
                self.last_solved = Some(k);
                Ok(())
            }
            Err(e) => {
                let (q, v, vdot) = &self.scratch.saved;
                self.kin.q.copy_from(q);
                self.kin.v.copy_from(v);
                self.kin.vdot.copy_from(vdot);
                self.history.clear();
                Err(e)
            }
        }
    }

    fn solve_sample(&mut self, k: usize, opts: &Options, out: &mut SampleResult) -> Result<()> {
        let model = self.model();
        self.method = opts.method;
        self.position(k)?;
        self.kin.solve_rates(model, &self.targets);
        let time = self.scene.schedule.samples[k].time;
        let mut flags = std::mem::take(&mut out.flags);
        flags.clear();
        let eq = &mut self.scratch.equations;
        eq.applied_forces(self.scene, &self.kin, k);
        // Without any friction: the loads alone (differs from the warm start's λ by the damping and
        // constant friction of `<dynamics>`), solved with φ_q's LU before the friction goes into b.
        let pure = &mut self.scratch.pure;
        if pure.len() != eq.b.len() {
            *pure = DVector::zeros(eq.b.len());
        }
        pure.as_mut_slice().copy_from_slice(eq.b.as_slice());
        self.kin.lu.solve_transpose(pure);
        eq.friction(
            self.scene,
            &self.kin,
            &mut flags,
            &mut out.relative_velocity,
        );
        let (b, terms) = (std::mem::take(&mut eq.b), std::mem::take(&mut eq.terms));
        // Without damping or constant friction b is the applied forces': its frictionless
        // solution is the one just solved (the same vector, the same LU).
        let known_frictionless = !eq.friction_in_b;
        let resting = std::mem::take(&mut eq.resting);
        // With redundant constraints the unknowns are μ with λ = Qμ (see `kinematics::Reduction`).
        let jac = match &self.kin.reduction {
            None => &self.kin.eval.jac,
            Some(red) => &red.r,
        };
        let problem = Problem {
            jac,
            b,
            terms,
            moment_rows: &self.moment_rows,
            unreduced: self.kin.reduction.as_ref().map(|red| solve::Unreduced {
                jac: &self.kin.eval.jac,
                q: &red.q,
            }),
        };
        // Newton's warm start: the friction magnitudes predicted from the previous samples (see
        // `LoadHistory::predict`); the other methods start inside `solve`.
        // Within the position tolerance of a singular position (see
        // `Kinematics::singular_within_tolerance`): refused whatever φ_q's pivot where Newton
        // stopped.
        if self.kin.singular {
            return Err(self.no_solution(
                k,
                Failure::SingularPosition {
                    pivot_ratio: self.kin.lu.pivot_ratio(),
                },
            ));
        }
        let warm = !self.history.is_empty() && opts.method == Method::Newton;
        let mut lambda = std::mem::replace(&mut self.scratch.lambda, DVector::zeros(0));
        // (Sized here: a failed sample leaves the buffer empty.)
        zeros(&mut lambda, problem.b.len());
        // A fully driven tree takes its O(n) pass without iteration (`solve::tree`).
        let solution =
            match solve::tree::solve(&problem, &mut self.kin.lu, &mut self.solver, &mut lambda) {
                Some(s) => Ok(s),
                None => {
                    solve::prepare(
                        &problem,
                        opts.method,
                        &mut self.kin.lu,
                        &mut self.solver,
                        known_frictionless.then_some(&self.scratch.pure),
                    );
                    let start = if warm {
                        solve::Start::Magnitudes(self.history.predict(
                            &problem.terms,
                            &self.scratch.equations.signs,
                            time,
                            self.solver.frictionless_loads(),
                        ))
                    } else {
                        solve::Start::Frictionless
                    };
                    solve::solve_prepared(
                        &problem,
                        opts.method,
                        opts.criterion,
                        start,
                        &mut self.kin.lu,
                        &mut self.solver,
                        &mut lambda,
                    )
                }
            };
        // The paper's method and the fixed point can give up (not converge, diverge, meet a
        // singular secant matrix) where the equations have a solution: only Newton's failure is a
        // diagnosis. Where Newton solves, its solution is reported and the sample flagged.
        let solution = match solution {
            Err(f)
                if opts.method != Method::Newton
                    && !matches!(f, Failure::SingularPosition { .. }) =>
            {
                let spent = match f {
                    Failure::NoConvergence { iterations, .. }
                    | Failure::Diverged { iterations } => iterations,
                    _ => 0,
                };
                self.method = Method::Newton;
                // Newton as `--method newton` runs it: from the warm start above, then (inside
                // `solve`) afresh from the frictionless solution.
                solve::prepare(
                    &problem,
                    Method::Newton,
                    &mut self.kin.lu,
                    &mut self.solver,
                    known_frictionless.then_some(&self.scratch.pure),
                );
                let start = if self.history.is_empty() {
                    solve::Start::Frictionless
                } else {
                    solve::Start::Magnitudes(self.history.predict(
                        &problem.terms,
                        &self.scratch.equations.signs,
                        time,
                        self.solver.frictionless_loads(),
                    ))
                };
                let newton = solve::solve_prepared(
                    &problem,
                    Method::Newton,
                    opts.criterion,
                    start,
                    &mut self.kin.lu,
                    &mut self.solver,
                    &mut lambda,
                );
                if newton.is_ok() {
                    flags.push(format!("solved_by:{}", Method::Newton.name()));
                }
                newton.map(|mut s| {
                    s.iterations += spent;
                    s
                })
            }
            other => other,
        };
        let solution = match solution {
            Ok(s) => s,
            // Past self-locking Newton finds no solution rather than a singular matrix: say which
            // joints' friction the equations cannot satisfy.
            Err(f @ (Failure::NoConvergence { .. } | Failure::Diverged { .. })) => {
                let (joints, alone) =
                    solve::unsatisfiable_friction(&problem, &mut self.kin.lu, &mut self.solver);
                let f = if joints.is_empty() {
                    f
                } else {
                    Failure::NoSolutionWithFriction { joints, alone }
                };
                return Err(self.no_solution(k, f));
            }
            Err(f) => return Err(self.no_solution(k, f)),
        };
        // Several solutions of the friction equations (see `solve::uniqueness` for the criterion).
        // The paper's method and Newton left W of this problem in the workspace.
        let orientation = solve::uniqueness::orientation(
            &problem,
            &lambda,
            self.method != Method::FixedPoint,
            &mut self.kin.lu,
            &mut self.solver,
        );
        if let Some(flag) = solve::uniqueness::flag(&problem, orientation) {
            flags.push(flag.to_string());
        }
        if self.kin.lu.pivot_ratio() < NEAR_SINGULAR {
            flags.push("near_singular_position".to_string());
        }
        if !lambda.as_slice().iter().all(|v| v.is_finite()) {
            return Err(Error::NoSolution {
                sample: k,
                message: format!("{}: the solution is not finite", self.describe(k)),
            });
        }
        // Friction per joint, from the converged multipliers.
        let nj = self.scene.mechanism.joints.len();
        let signs = &self.scratch.equations.signs;
        let friction = &mut out.friction;
        if friction.len() != nj {
            friction.resize(nj, 0.0);
        }
        for (((fj, f), s), rate) in friction
            .iter_mut()
            .zip(&self.scene.friction)
            .zip(signs)
            .zip(&out.relative_velocity)
        {
            *fj = s * f.constant - f.damping * rate;
        }
        // hₖ at the solution: the solve's last residual evaluation when it was at this λ.
        let evaluated = self.solver.evaluated_at(&lambda, problem.terms.len());
        for (k, term) in problem.terms.iter().enumerate() {
            let j = term.joint;
            friction[j] += signs[j]
                * match evaluated {
                    Some(e) => e[k].h,
                    None => term.magnitude(lambda.as_slice()) - term.constant,
                };
        }
        // Newton's next warm start (the other methods start from the frictionless solution): the
        // loads, and the couplings when the solve took the magnitude form; recorded before the
        // friction ranges below solve other problems in the workspace.
        let columns = self.solver.directions().zip(self.solver.couplings()).map(
            |(w, (coupling, first_row))| warm_start::Columns {
                w,
                coupling,
                first_row,
                lu: &mut self.kin.lu,
            },
        );
        self.history.record(
            &problem.terms,
            &resting,
            signs,
            time,
            &lambda,
            evaluated,
            columns,
        );
        // At a reversal (sign(0) = 0) Coulomb's law allows any friction up to its magnitude: the
        // range is bounded by the solutions with the friction of that joint fully on either side.
        let friction_range = &mut out.friction_range;
        if friction_range.len() == nj {
            friction_range.fill(None);
        } else {
            friction_range.clear();
            friction_range.resize(nj, None);
        }
        if !resting.is_empty() {
            // The problems are written over buffers kept from the last such sample (a clone of the
            // problem and its terms was some thirty allocations a solve).
            let (mut terms, mut b, mut l) = std::mem::replace(
                &mut self.scratch.range,
                (Vec::new(), DVector::zeros(0), DVector::zeros(0)),
            );
            // Newton starts near the sample's solution. The side s ∈ {+1, −1} scales the resting
            // joint's direction; at s = 0 the problem is the sample's own, whose magnitudes f(0)
            // are the sample's and, at the joint at rest, its friction at the sample's loads
            // (which it would have if its direction had no effect). The first side starts at
            // f(0), the second at 2f(0) − f(+1), exact to first order in s (callgrind, targets'
            // slider-crank: its eight range solves took 17 iterations from f(0) with a zero at
            // the resting joint, 12 so). That is when the solve took the magnitude form; else
            // Newton starts at the sample's multipliers.
            let nt = problem.terms.len();
            let (start, middle) = (
                &mut self.scratch.range_start,
                &mut self.scratch.range_middle,
            );
            start.clear();
            let in_magnitudes = match self.solver.magnitudes() {
                Some(f) if f.len() == nt => {
                    start.extend_from_slice(f);
                    start.push(0.0);
                    true
                }
                _ => false,
            };
            for rest in &resting {
                let (mut bounds, mut found) = ([0.0; 2], 0);
                if in_magnitudes {
                    start[nt] = rest.magnitude(lambda.as_slice());
                    middle.clear();
                    middle.extend_from_slice(start);
                }
                for side in [1.0, -1.0] {
                    copy_terms(&problem.terms, rest, side, &mut terms);
                    zeros(&mut b, problem.b.len());
                    b.copy_from(&problem.b);
                    let with = Problem {
                        jac: problem.jac,
                        b,
                        terms,
                        moment_rows: problem.moment_rows,
                        unreduced: problem.unreduced,
                    };
                    zeros(&mut l, lambda.len());
                    l.copy_from(&lambda);
                    // The sample's columns of W and its λ₀ serve (the same φ_q and b).
                    solve::prepare_appended(
                        &with,
                        &mut self.kin.lu,
                        &mut self.solver,
                        known_frictionless.then_some(&self.scratch.pure),
                        if in_magnitudes { nt } else { 0 },
                    );
                    let solved = solve::solve_prepared(
                        &with,
                        Method::Newton,
                        opts.criterion,
                        if in_magnitudes {
                            solve::Start::Magnitudes(start)
                        } else {
                            solve::Start::Multipliers
                        },
                        &mut self.kin.lu,
                        &mut self.solver,
                        &mut l,
                    )
                    .is_ok();
                    if solved {
                        let term = with.terms.last().expect("the resting joint's term");
                        bounds[found] = side * term.magnitude(l.as_slice());
                        found += 1;
                    }
                    // The second side's start (magnitudes are not negative).
                    let first = self.solver.magnitudes().filter(|f| f.len() == nt + 1);
                    if let Some(f_plus) = first.filter(|_| solved && in_magnitudes && side > 0.0) {
                        for ((s, &m), &p) in start.iter_mut().zip(middle.iter()).zip(f_plus) {
                            *s = (2.0 * m - p).max(0.0);
                        }
                    }
                    (b, terms) = (with.b, with.terms);
                }
                // f(0) again for the next joint at rest (its entry at rest is overwritten).
                if in_magnitudes {
                    start.copy_from_slice(middle);
                }
                if let (2, [a, b]) = (found, bounds) {
                    friction_range[rest.joint] = Some([a.min(b), a.max(b)]);
                }
            }
            self.scratch.range = (terms, b, l);
        }
        let pure = &self.scratch.pure;
        match &self.kin.reduction {
            None => {
                if out.lambda.len() != lambda.len() {
                    out.lambda = DVector::zeros(lambda.len());
                }
                out.lambda.as_mut_slice().copy_from_slice(lambda.as_slice());
                drive_efforts(model, pure.as_slice(), &mut out.frictionless_efforts);
            }
            Some(red) => {
                out.lambda = red.expand(&lambda);
                let pure = red.expand(pure);
                drive_efforts(model, pure.as_slice(), &mut out.frictionless_efforts);
            }
        }
        out.iterations = solution.iterations;
        out.residual = solution.residual;
        out.flags = flags;
        // The buffers back for the next sample.
        self.scratch.lambda = lambda;
        let eq = &mut self.scratch.equations;
        (eq.b, eq.terms, eq.resting) = (problem.b, problem.terms, resting);
        Ok(())
    }

    fn no_solution(&self, k: usize, f: Failure) -> Error {
        let names = |js: &[usize]| {
            js.iter()
                .map(|&j| format!("`{}`", self.scene.mechanism.joints[j].name))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let why = match f {
            Failure::SingularPosition { pivot_ratio } => format!(
                "singular position: the constraint Jacobian has lost rank (relative pivot {pivot_ratio:.1e}), the reactions are not determined"
            ),
            Failure::SelfLocking { joints, pivot_ratio } => format!(
                "self-locking: with the friction of joint {} the friction-augmented matrix is singular (relative pivot {pivot_ratio:.1e}); the mechanism cannot move this way against its friction",
                names(&joints)
            ),
            Failure::NoSolutionWithFriction { joints, alone: true } => format!(
                "self-locking: the equations have no solution with the friction of joint {} opposing the motion, even without the other joints' friction; the mechanism cannot be driven this way against its friction",
                names(&joints)
            ),
            Failure::NoSolutionWithFriction { joints, alone: false } => format!(
                "self-locking: the equations have no solution with the friction of joints {} together opposing the motion (without any one of them they have); the mechanism cannot be driven this way against its friction",
                names(&joints)
            ),
            Failure::NoConvergence { iterations, residual } => format!(
                "the friction iteration did not converge in {iterations} iterations (relative residual {residual:.2e}){}",
                if self.method == Method::Newton { "; the friction may be near self-locking" } else { "; try --method newton" }
            ),
            Failure::Diverged { iterations } => format!(
                "the friction iteration diverged after {iterations} iterations (friction too strong for the conventional method); use --method newton or paper"
            ),
        };
        Error::NoSolution {
            sample: k,
            message: format!("{}: {why}", self.describe(k)),
        }
    }

    /// Analyses every sample into a report. `summary.solve_seconds` is the time spent in
    /// [`Self::sample`] (kinematics and dynamics), not in building the report rows. The first
    /// sample without a solution ends the analysis with its error.
    pub fn run(self, opts: &Options) -> Result<Report> {
        self.run_with(opts, false, &mut |_| {})
            .map(|(report, _)| report)
    }

    /// Like [`Self::run`], leaving out the samples without a solution: each becomes a warning
    /// (`no_solution`, with the sample and the reason) and is returned with its error, so that the
    /// caller can still fail (exit 3) after writing the report. Bad input still fails at once.
    pub fn run_skipping(self, opts: &Options) -> Result<(Report, Vec<Error>)> {
        self.run_with(opts, true, &mut |_| {})
    }

    /// The loop behind [`Self::run`] and [`Self::run_skipping`], calling `on_sample` after each
    /// sample (a progress bar).
    pub fn run_with(
        mut self,
        opts: &Options,
        skip_failed: bool,
        on_sample: &mut dyn FnMut(usize),
    ) -> Result<(Report, Vec<Error>)> {
        let n = self.scene.schedule.samples.len();
        let mut steps = Vec::with_capacity(n);
        let (mut total, mut solve_seconds) = (0, 0.0);
        let (mut failures, mut warnings) = (Vec::new(), self.scene.warnings.clone());
        let mut r = SampleResult::empty();
        for k in 0..n {
            let started = Instant::now();
            let result = self.sample_into(k, opts, &mut r);
            solve_seconds += started.elapsed().as_secs_f64();
            match result {
                Ok(()) => {
                    total += r.iterations;
                    steps.push(self.step(k, &r, opts));
                }
                Err(e @ Error::NoSolution { .. }) if skip_failed => {
                    warnings.push(Warning {
                        code: "no_solution".into(),
                        message: e.to_string(),
                    });
                    failures.push(e);
                }
                Err(e) => return Err(e),
            }
            on_sample(k);
        }
        let dynamics = Dynamics::of(
            self.kin.lu.tree().map_or(0, |t| t.fast_samples),
            steps.len(),
        );
        let report = Report {
            model: self.model().name().into(),
            method: opts.method.name().into(),
            steps,
            summary: Summary {
                samples: n,
                total_iterations: total,
                solve_seconds,
                warnings,
                dynamics,
            },
        };
        Ok((report, failures))
    }

    /// The report row of sample `k`.
    pub fn step(&self, k: usize, r: &SampleResult, opts: &Options) -> Step {
        let scene = self.scene;
        let model = self.model();
        let mech = &scene.mechanism;
        let q = self.kin.q.as_slice();
        let sample = &scene.schedule.samples[k];
        let drive_positions = scene
            .schedule
            .joints
            .iter()
            .zip(&sample.position)
            .map(|(&j, &p)| (mech.joints[j].name.clone(), p))
            .collect();
        let drive_efforts = model
            .drivers()
            .iter()
            .map(|d| (mech.joints[d.joint].name.clone(), -r.lambda[d.row]))
            .collect();
        let joints = (0..mech.joints.len())
            .map(|j| {
                let (force, moment) = model.reaction(j, q, &self.kin.eval, r.lambda.as_slice());
                (
                    mech.joints[j].name.clone(),
                    JointResult {
                        force: force.into(),
                        moment: moment.into(),
                        friction: r.friction[j],
                        relative_velocity: r.relative_velocity[j],
                        friction_range: r.friction_range[j],
                    },
                )
            })
            .collect();
        let links = opts.link_states.then(|| {
            model
                .link_motions(q, self.kin.v.as_slice(), self.kin.vdot.as_slice())
                .into_iter()
                .map(|(l, m)| {
                    (
                        mech.links[l].name.clone(),
                        LinkState {
                            com: m.com.into(),
                            velocity: m.velocity.into(),
                            acceleration: m.acceleration.into(),
                            angular_velocity: m.angular_velocity.into(),
                            angular_acceleration: m.angular_acceleration.into(),
                        },
                    )
                })
                .collect()
        });
        Step {
            index: k,
            time: sample.time,
            drive_positions,
            drive_efforts,
            frictionless_drive_efforts: model
                .drivers()
                .iter()
                .zip(&r.frictionless_efforts)
                .map(|(d, e)| (mech.joints[d.joint].name.clone(), *e))
                .collect(),
            joints,
            iterations: r.iterations,
            residual: r.residual,
            flags: r.flags.clone(),
            links,
        }
    }
}
