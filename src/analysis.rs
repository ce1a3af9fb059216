//! The analysis loop: every sample of the schedule through kinematics, dynamics and friction.
//!
//! [`Analysis`] is the per-scene workspace (Pinocchio's `Data` to the scene's `Model`): it holds
//! the kinematic state, the factorisations and the multiplier history used for warm starts, so
//! that a sample reuses what the previous one computed.

use crate::constraints::planar::{perp, Coordinate, PlanarJoint};
use crate::error::{Error, Result};
use crate::friction;
use crate::kinematics::{AssemblyFailure, DriveTargets, Kinematics};
use crate::model::{JointKind, Mechanism};
use crate::report::{JointResult, LinkState, Report, Step, Summary};
use crate::scenario::TableAxis;
use crate::scene::{AppliedLoad, ForceKind, Scene};
use crate::solve::{self, Criterion, Failure, FrictionTerm, Method, Problem};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use std::time::Instant;

/// How to analyse.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    pub method: Method,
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

/// Samples used by the warm-start extrapolation (a polynomial of degree HISTORY − 1).
const HISTORY: usize = 3;
/// Relative speed below which a joint counts as at rest (sign(0) = 0).
const ZERO_SPEED: f64 = 1e-10;
/// Largest change of a driven angle (rad) taken in one assembly step; longer moves are split.
const MAX_ANGLE_STEP: f64 = 0.2;

/// What one sample computed, before it becomes a report row.
#[derive(Debug, Clone)]
pub struct SampleResult {
    pub lambda: DVector<f64>,
    pub iterations: usize,
    pub residual: f64,
    pub flags: Vec<String>,
    /// Friction on the child about/along the axis, per mechanism joint.
    pub friction: Vec<f64>,
    pub relative_velocity: Vec<f64>,
}

/// Per-scene workspace.
pub struct Analysis<'s> {
    scene: &'s Scene,
    pub kin: Kinematics,
    solver: solve::Workspace,
    history: Vec<(f64, DVector<f64>)>,
    targets: DriveTargets,
    length: f64,
}

impl<'s> Analysis<'s> {
    pub fn new(scene: &'s Scene) -> Self {
        let kin = Kinematics::new(&scene.model);
        let length = kin.length_scale;
        Self {
            scene,
            kin,
            solver: solve::Workspace::new(scene.model.n()),
            history: Vec::new(),
            targets: DriveTargets::default(),
            length,
        }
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
        self.targets.position.clone_from(&s.position);
        self.targets.velocity.clone_from(&s.velocity);
        self.targets.acceleration.clone_from(&s.acceleration);
    }

    /// Moves the configuration to sample `k`: assembly from the URDF configuration for the first
    /// sample, a Taylor prediction from the previous one after that; long moves in small steps.
    fn position(&mut self, k: usize) -> Result<()> {
        let model = &self.scene.model;
        let from: Vec<f64> = if k == 0 {
            // Assemble at the drives' URDF values first: the branch nearest the written configuration.
            let q0 = model.q0();
            let zero = vec![0.0; q0.len()];
            let here: Vec<f64> = model
                .drivers
                .iter()
                .map(|d| coordinate(&model.joints[d.joint]).value(&q0, &zero).0)
                .collect();
            let reference = DriveTargets {
                position: here.clone(),
                velocity: vec![0.0; here.len()],
                acceleration: vec![0.0; here.len()],
            };
            self.kin
                .solve_position(model, &reference)
                .map_err(|f| self.no_assembly(k, f, true))?;
            here
        } else {
            let dt = self.scene.schedule.samples[k].time - self.scene.schedule.samples[k - 1].time;
            let (qd, qdd) = (self.kin.qd.clone(), self.kin.qdd.clone());
            self.kin.q += qd * dt + qdd * (0.5 * dt * dt);
            self.scene.schedule.samples[k - 1].position.clone()
        };
        self.set_targets(k);
        let to = self.targets.position.clone();
        let span = self
            .scene
            .schedule
            .joints
            .iter()
            .zip(from.iter().zip(&to))
            .fold(0.0f64, |m, (&j, (a, b))| {
                let unit = if self.scene.mechanism.joints[j].kind == JointKind::Prismatic {
                    0.25 * self.length
                } else {
                    MAX_ANGLE_STEP
                };
                m.max((b - a).abs() / unit)
            });
        let pieces = if k == 0 || span > 1.0 {
            span.ceil().max(1.0) as usize
        } else {
            1
        };
        for p in 1..pieces {
            let f = p as f64 / pieces as f64;
            let mid = DriveTargets {
                position: from.iter().zip(&to).map(|(a, b)| a + (b - a) * f).collect(),
                velocity: self.targets.velocity.clone(),
                acceleration: self.targets.acceleration.clone(),
            };
            self.kin
                .solve_position(model, &mid)
                .map_err(|e| self.no_assembly(k, e, false))?;
        }
        self.kin
            .solve_position(model, &self.targets)
            .map_err(|e| self.no_assembly(k, e, false))?;
        Ok(())
    }

    fn no_assembly(&self, k: usize, f: AssemblyFailure, reference: bool) -> Error {
        let why = match f {
            AssemblyFailure::Singular { pivot_ratio } => format!("the constraint Jacobian is singular there (relative pivot {pivot_ratio:.1e}): a singular position, or a loop that cannot close"),
            AssemblyFailure::NoConvergence { residual } => format!("the loops do not close (remaining constraint error {residual:.3e} relative): the drive position is out of reach of the mechanism, or a loop cannot close"),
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

    /// Solves sample `k`.
    pub fn sample(&mut self, k: usize, opts: &Options) -> Result<SampleResult> {
        self.position(k)?;
        self.kin.solve_rates(&self.scene.model, &self.targets);
        let time = self.scene.schedule.samples[k].time;
        let mut flags = Vec::new();
        let (problem, relative_velocity, signs) = self.problem(k, &mut flags);
        // Warm start: this sample's frictionless multipliers (one solve with the LU of φ_q that the
        // kinematics left) plus the friction part extrapolated from the previous samples.
        let mut frictionless = problem.b.clone();
        self.kin.lu.solve_transpose(&mut frictionless);
        let mut lambda = frictionless.clone();
        if let Some(delta) = self.extrapolate(time) {
            lambda += delta;
        }
        let warm = !self.history.is_empty() && opts.method == Method::Newton;
        let solution = solve::solve(
            &problem,
            opts.method,
            opts.criterion,
            warm,
            &mut self.solver,
            &mut lambda,
        )
        .map_err(|f| self.no_solution(k, f))?;
        if self.kin.lu.pivot_ratio < 1e-8 {
            flags.push("near_singular_position".to_string());
        }
        if !lambda.iter().all(|v| v.is_finite()) {
            return Err(Error::NoSolution {
                sample: k,
                message: format!("{}: the solution is not finite", self.describe(k)),
            });
        }
        // Friction per joint, from the converged multipliers.
        let mut friction = vec![0.0; self.scene.mechanism.joints.len()];
        for (j, f) in self.scene.friction.iter().enumerate() {
            let v = relative_velocity[j];
            let mut value = signs[j] * f.constant - f.damping * v;
            if let Some(term) = problem.terms.iter().find(|t| t.joint == j) {
                let y = &term.load * &lambda;
                value += signs[j] * term.law.value(y.as_slice());
            }
            friction[j] = value;
        }
        self.history.push((time, &lambda - &frictionless));
        if self.history.len() > HISTORY {
            self.history.remove(0);
        }
        Ok(SampleResult {
            lambda,
            iterations: solution.iterations,
            residual: solution.residual,
            flags,
            friction,
            relative_velocity,
        })
    }

    fn no_solution(&self, k: usize, f: Failure) -> Error {
        let names = |js: &[usize]| {
            js.iter()
                .map(|&j| format!("`{}`", self.scene.mechanism.joints[j].name))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let why = match f {
            Failure::SingularPosition { pivot_ratio } => format!("singular position: the constraint Jacobian has lost rank (relative pivot {pivot_ratio:.1e}), the reactions are not determined"),
            Failure::SelfLocking { joints, pivot_ratio } => format!(
                "self-locking: with the friction of joint {} the friction-augmented matrix is singular (relative pivot {pivot_ratio:.1e}); the mechanism cannot move this way against its friction",
                names(&joints)
            ),
            Failure::NoConvergence { iterations, residual } => format!("the friction iteration did not converge in {iterations} iterations (relative residual {residual:.2e}); try --method newton, or the friction is near self-locking"),
            Failure::Diverged { iterations } => format!("the friction iteration diverged after {iterations} iterations (friction too strong for the conventional method); use --method newton or paper"),
        };
        Error::NoSolution {
            sample: k,
            message: format!("{}: {why}", self.describe(k)),
        }
    }

    /// Polynomial extrapolation of the last samples' friction part of λ to `time`.
    fn extrapolate(&self, time: f64) -> Option<DVector<f64>> {
        let h = &self.history;
        if h.is_empty() {
            return None;
        }
        let mut out = DVector::zeros(h[0].1.len());
        for (i, (ti, li)) in h.iter().enumerate() {
            let mut w = 1.0;
            for (j, (tj, _)) in h.iter().enumerate() {
                if i != j {
                    let d = ti - tj;
                    if d == 0.0 {
                        return Some(h[h.len() - 1].1.clone());
                    }
                    w *= (time - tj) / d;
                }
            }
            out.axpy(w, li, 1.0);
        }
        Some(out)
    }

    /// The equations of the current sample: b, φ_qᵀ, one term per joint with load-dependent
    /// friction. Also returns every joint's relative velocity and friction sign.
    fn problem(&self, k: usize, flags: &mut Vec<String>) -> (Problem, Vec<f64>, Vec<f64>) {
        let scene = self.scene;
        let model = &scene.model;
        let (q, qd, qdd) = (
            self.kin.q.as_slice(),
            self.kin.qd.as_slice(),
            self.kin.qdd.as_slice(),
        );
        let n = model.n();
        let mut b = DVector::zeros(n);
        // Qᵉ − M q̈: gravity and inertia.
        for (i, body) in model.bodies.iter().enumerate() {
            b[3 * i] = body.mass * (scene.gravity.x - qdd[3 * i]);
            b[3 * i + 1] = body.mass * (scene.gravity.y - qdd[3 * i + 1]);
            b[3 * i + 2] = -body.inertia * qdd[3 * i + 2];
        }
        let sample = &scene.schedule.samples[k];
        for load in &scene.loads {
            match load {
                AppliedLoad::Force { body, s, kind } => {
                    let f = match kind {
                        ForceKind::Constant(f) => *f,
                        ForceKind::Table { table, direction } => {
                            let x = match table.axis {
                                TableAxis::DriveAngle => sample.position[0],
                                TableAxis::Time => sample.time,
                            };
                            direction * table.eval(x)
                        }
                    };
                    model.add_point_force(*body, *s, f, q, &mut b);
                }
                AppliedLoad::Spring {
                    a,
                    b: pb,
                    stiffness,
                    rest_length,
                    damping,
                } => {
                    let (pa, va) = point_state(model, a.0, a.1, q, qd);
                    let (pbp, vb) = point_state(model, pb.0, pb.1, q, qd);
                    let d = pbp - pa;
                    let l = d.norm();
                    if l > 0.0 {
                        let e = d / l;
                        let tension = stiffness * (l - rest_length) + damping * e.dot(&(vb - va));
                        model.add_point_force(a.0, a.1, e * tension, q, &mut b);
                        model.add_point_force(pb.0, pb.1, -e * tension, q, &mut b);
                    }
                }
            }
        }
        // Velocity scales for a scale-free "at rest".
        let omega_scale = (0..model.bodies.len()).fold(0.0f64, |m, i| m.max(qd[3 * i + 2].abs()));
        let v_scale = (0..model.bodies.len())
            .fold(0.0f64, |m, i| m.max(qd[3 * i].hypot(qd[3 * i + 1])))
            + omega_scale * self.length;
        let jac = &self.kin.eval.jac;
        let mut terms = Vec::new();
        let nj = scene.mechanism.joints.len();
        let (mut rel, mut signs) = (vec![0.0; nj], vec![0.0; nj]);
        for (j, f) in scene.friction.iter().enumerate() {
            let pj = &model.joints[j];
            let Some(coord) = pj.coordinate else { continue };
            let v = coord.value(q, qd).1;
            rel[j] = v;
            if !f.is_active() {
                continue;
            }
            let scale = if pj.kind == JointKind::Prismatic {
                v_scale
            } else {
                omega_scale
            };
            let (s, at_rest) = friction::direction(v, f.stiction_velocity, ZERO_SPEED * scale);
            signs[j] = s;
            if at_rest && (f.law.is_some() || f.constant > 0.0) {
                flags.push(format!(
                    "zero_relative_velocity:{}",
                    scene.mechanism.joints[j].name
                ));
            }
            let dir = friction_direction(model, pj, q, n);
            b.axpy(
                -f.damping * v + s * if f.law.is_some() { 0.0 } else { f.constant },
                &dir,
                1.0,
            );
            if let (Some(law), true) = (f.law, s != 0.0) {
                terms.push(FrictionTerm {
                    joint: j,
                    dir: dir * s,
                    load: load_map(model, pj, q, jac),
                    law,
                    constant: f.constant,
                });
            } else if f.law.is_some() {
                // At rest with sign(0) = 0: no friction, and no constant part either.
            }
        }
        let moment_rows = (0..n).map(|i| i % 3 == 2).collect();
        (
            Problem {
                jt: jac.transpose(),
                b,
                terms,
                moment_rows,
            },
            rel,
            signs,
        )
    }

    /// Analyses every sample into a report.
    pub fn run(mut self, opts: &Options) -> Result<Report> {
        let started = Instant::now();
        let mut steps = Vec::with_capacity(self.scene.schedule.samples.len());
        let mut total = 0;
        for k in 0..self.scene.schedule.samples.len() {
            let r = self.sample(k, opts)?;
            total += r.iterations;
            steps.push(self.step(k, &r, opts));
        }
        let solve_seconds = started.elapsed().as_secs_f64();
        Ok(Report {
            model: "planar".into(),
            method: opts.method.name().into(),
            steps,
            summary: Summary {
                samples: self.scene.schedule.samples.len(),
                total_iterations: total,
                solve_seconds,
                warnings: self.scene.warnings.clone(),
            },
        })
    }

    /// The report row of sample `k`.
    pub fn step(&self, k: usize, r: &SampleResult, opts: &Options) -> Step {
        let scene = self.scene;
        let model = &scene.model;
        let mech: &Mechanism = &scene.mechanism;
        let q = self.kin.q.as_slice();
        let sample = &scene.schedule.samples[k];
        let frame = model.frame;
        let drive_positions = scene
            .schedule
            .joints
            .iter()
            .zip(&sample.position)
            .map(|(&j, &p)| (mech.joints[j].name.clone(), p))
            .collect();
        let drive_efforts = model
            .drivers
            .iter()
            .map(|d| (mech.joints[d.joint].name.clone(), -r.lambda[d.row]))
            .collect();
        let joints = model
            .joints
            .iter()
            .map(|pj| {
                let w = model.reaction_map(pj, q, &self.kin.eval.jac);
                let lam = r.lambda.rows(pj.rows.start, pj.rows.len);
                let y = w * lam;
                let force = frame.to_world(&Vector2::new(y[0], y[1]));
                let moment = frame.n * y[2];
                (
                    mech.joints[pj.joint].name.clone(),
                    JointResult {
                        force: force.into(),
                        moment: moment.into(),
                        friction: r.friction[pj.joint],
                        relative_velocity: r.relative_velocity[pj.joint],
                    },
                )
            })
            .collect();
        let links = opts.link_states.then(|| {
            let (qd, qdd) = (self.kin.qd.as_slice(), self.kin.qdd.as_slice());
            model
                .bodies
                .iter()
                .enumerate()
                .map(|(i, b)| {
                    let w3 = |v: Vector2<f64>| -> [f64; 3] { frame.to_world(&v).into() };
                    let com: Vector3<f64> =
                        frame.to_world(&Vector2::new(q[3 * i], q[3 * i + 1])) + frame.n * b.z;
                    (
                        mech.links[b.link].name.clone(),
                        LinkState {
                            com: com.into(),
                            velocity: w3(Vector2::new(qd[3 * i], qd[3 * i + 1])),
                            acceleration: w3(Vector2::new(qdd[3 * i], qdd[3 * i + 1])),
                            angular_velocity: (frame.n * qd[3 * i + 2]).into(),
                            angular_acceleration: (frame.n * qdd[3 * i + 2]).into(),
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
            joints,
            iterations: r.iterations,
            residual: r.residual,
            flags: r.flags.clone(),
            links,
        }
    }
}

fn coordinate(j: &PlanarJoint) -> Coordinate {
    j.coordinate.expect("driven joints have a coordinate")
}

fn point_state(
    model: &crate::constraints::planar::PlanarModel,
    body: Option<usize>,
    s: Vector2<f64>,
    q: &[f64],
    qd: &[f64],
) -> (Vector2<f64>, Vector2<f64>) {
    let st = crate::constraints::planar::BodyState::of(body, q, qd);
    let _ = model;
    (st.point(s), st.point_velocity(s))
}

/// Generalized force of a unit friction on the child along/about the axis, and its reaction on the
/// parent (for a slider: applied at the child's joint point).
fn friction_direction(
    model: &crate::constraints::planar::PlanarModel,
    pj: &PlanarJoint,
    q: &[f64],
    n: usize,
) -> DVector<f64> {
    let mut d = DVector::zeros(n);
    match pj.kind {
        JointKind::Prismatic => {
            let parent = crate::constraints::planar::BodyState::of(pj.parent, q, &vec![0.0; n]);
            let u = parent.a * pj.u;
            let p = model.point(pj.child, pj.sc, q);
            let child_s = match pj.child {
                Some(c) => p - Vector2::new(q[3 * c], q[3 * c + 1]),
                None => p,
            };
            add_force_at(pj.child, child_s, u, q, &mut d);
            let parent_s = match pj.parent {
                Some(c) => p - Vector2::new(q[3 * c], q[3 * c + 1]),
                None => p,
            };
            add_force_at(pj.parent, parent_s, -u, q, &mut d);
        }
        _ => {
            if let Some(c) = pj.child {
                d[3 * c + 2] += pj.sigma;
            }
            if let Some(p) = pj.parent {
                d[3 * p + 2] -= pj.sigma;
            }
        }
    }
    d
}

/// A plane force at world arm `arm` from the body's centre of mass.
fn add_force_at(
    body: Option<usize>,
    arm: Vector2<f64>,
    f: Vector2<f64>,
    _q: &[f64],
    out: &mut DVector<f64>,
) {
    if let Some(b) = body {
        out[3 * b] += f.x;
        out[3 * b + 1] += f.y;
        out[3 * b + 2] += arm.x * f.y - arm.y * f.x;
    }
}

/// The joint's friction load vector y = L λ: (Fx, Fy) for a journal, (N, M) for a slider.
fn load_map(
    model: &crate::constraints::planar::PlanarModel,
    pj: &PlanarJoint,
    q: &[f64],
    jac: &DMatrix<f64>,
) -> DMatrix<f64> {
    let w = model.reaction_map(pj, q, jac);
    let m = jac.nrows();
    let mut l = DMatrix::zeros(2, m);
    let cols = pj.rows.range();
    match pj.kind {
        JointKind::Prismatic => {
            let parent =
                crate::constraints::planar::BodyState::of(pj.parent, q, &vec![0.0; q.len()]);
            let normal = perp(parent.a * pj.u);
            for (k, c) in cols.enumerate() {
                l[(0, c)] = normal.x * w[(0, k)] + normal.y * w[(1, k)];
                l[(1, c)] = w[(2, k)];
            }
        }
        _ => {
            for (k, c) in cols.enumerate() {
                l[(0, c)] = w[(0, k)];
                l[(1, c)] = w[(1, k)];
            }
        }
    }
    l
}
