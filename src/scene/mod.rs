//! A scene: a mechanism with a scenario, compiled into everything the samples share.
//!
//! Building a scene resolves the scenario's names against the mechanism (errors point at the
//! scenario file), chooses the constraint model, checks the degrees of freedom against the drives,
//! and decides what each sample must compute: which joints carry load-dependent friction (only
//! those iterate), which loads apply where.

mod dof;
mod drive;
mod loads;

pub use dof::{count_dof, DofCount};
pub use drive::{DriveSample, Schedule};
pub use loads::{AppliedLoad, ForceKind, LinkPoint};

use crate::constraints::spatial::{self, Redundancy};
use crate::constraints::{planar, Model};
use crate::error::{Error, Result};
use crate::friction::LoadLaw;
use crate::geometry::{DerivedGeometry, GeometryOptions};
use crate::model::{JointId, JointKind, Mechanism};
use crate::scenario::Scenario;

/// Which constraint model to use (`--model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelChoice {
    /// Planar when the mechanism is planar, else spatial.
    Auto,
    /// Planar, or an error naming the joint that makes the mechanism spatial.
    Planar,
    /// Spatial, also for a planar mechanism (whose spatial joints are then redundant).
    Spatial,
}

/// A warning for the report's `summary.warnings`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Warning {
    /// A stable identifier, e.g. `redundant_constraints`.
    pub code: String,
    /// What happened, for people.
    pub message: String,
}

/// The friction of one joint, as the samples evaluate it.
#[derive(Debug, Clone)]
pub struct JointFriction {
    /// The joint.
    pub joint: JointId,
    /// The load-dependent part; None when μ = 0 or there is no `<tribo:friction>`.
    pub law: Option<LoadLaw>,
    /// Load-independent magnitude: preload + `<dynamics friction>`.
    pub constant: f64,
    /// `<dynamics damping>`.
    pub damping: f64,
    /// v_s of the smooth sign ramp (0: exact sign).
    pub stiction_velocity: f64,
}

impl JointFriction {
    /// Does this joint produce any friction at all?
    pub fn is_active(&self) -> bool {
        self.law.is_some() || self.constant > 0.0 || self.damping > 0.0
    }
}

/// Everything the samples share.
#[derive(Debug)]
pub struct Scene {
    /// The mechanism, with the geometry derived for it.
    pub mechanism: Mechanism,
    /// The constraint model with the drivers.
    pub model: Box<dyn Model>,
    /// The drive targets of every sample.
    pub schedule: Schedule,
    /// The scenario's loads, resolved against the mechanism.
    pub loads: Vec<AppliedLoad>,
    /// World gravity, m/s².
    pub gravity: nalgebra::Vector3<f64>,
    /// One per mechanism joint, same index.
    pub friction: Vec<JointFriction>,
    /// For the report's `summary.warnings`.
    pub warnings: Vec<Warning>,
    /// Degrees of freedom and redundancy of the model without drivers.
    pub dof: DofCount,
    /// The sparse LU's structure of φ_q's pattern made by the degrees-of-freedom check (large
    /// mechanisms), which each analysis's kinematics start from instead of analysing the same
    /// pattern again at the first sample.
    pub jacobian_pattern: Option<crate::linalg::Pattern>,
}

impl Scene {
    /// Compiles a mechanism and a scenario: resolves the scenario's names (errors point at the
    /// scenario file), picks the planar model where the mechanism is planar (unless `choice` says
    /// otherwise), checks that every degree of freedom is driven, and decides which joints'
    /// friction depends on the loads. Meshes are looked up with the default
    /// [`GeometryOptions`]; see [`Scene::with_geometry`].
    ///
    /// A scene is immutable and shared: any number of [`Analysis`](crate::analysis::Analysis)
    /// workspaces (one per thread) solve its samples. The three methods solve the same equations:
    /// they agree to the tolerance, and Newton, warm-started from the previous samples, needs fewer
    /// iterations than the conventional fixed point.
    ///
    /// ```
    /// use std::path::Path;
    /// use tribo::analysis::{Analysis, Options};
    /// use tribo::scene::{ModelChoice, Scene};
    /// use tribo::solve::Method;
    ///
    /// let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/slider_crank.urdf");
    /// let mechanism = tribo::urdf::read_urdf(&urdf)?;
    /// // A constant 5 kN on the piston instead of the shipped pressure trace.
    /// let text = r#"{"schema": "tribo.scenario/1", "gravity": [0, -9.80665, 0],
    ///     "drive": {"joint": "crank_joint", "speed": "2000rpm", "step": "10deg", "steps": 36},
    ///     "loads": [{"link": "piston", "force": [-5000, 0, 0]}]}"#;
    /// let scenario = tribo::scenario::read::parse_scenario(text, Path::new("scenario.json"))?;
    /// let scene = Scene::new(mechanism, &scenario, ModelChoice::Auto)?;
    /// assert!(scene.needs_iteration()); // friction in the passive joints of the loop
    ///
    /// let run = |method| Analysis::new(&scene).run(&Options { method, ..Options::default() });
    /// let newton = run(Method::Newton)?;
    /// let (paper, fixed) = (run(Method::Paper)?, run(Method::FixedPoint)?);
    /// let crank = |s: &tribo::report::Step| s.drive_efforts.0[0].1; // N·m
    /// for ((n, p), f) in newton.steps.iter().zip(&paper.steps).zip(&fixed.steps) {
    ///     let close = |t: f64| (t - crank(n)).abs() <= 1e-6 * crank(n).abs().max(1.0);
    ///     assert!(close(crank(p)) && close(crank(f)) && n.residual <= 1e-10);
    /// }
    /// assert!(newton.summary.total_iterations < fixed.summary.total_iterations);
    /// # Ok::<(), tribo::Error>(())
    /// ```
    pub fn new(mechanism: Mechanism, scenario: &Scenario, choice: ModelChoice) -> Result<Scene> {
        Self::with_geometry(mechanism, scenario, choice, &GeometryOptions::default())
    }

    /// As [`Scene::new`], with where to find mesh files (`--package-path`). Geometry that needs
    /// meshes or parry ([`crate::geometry`]) is derived here: reaction arms from mesh collisions
    /// and, for the spatial model, the contact normals of prismatic guides.
    pub fn with_geometry(
        mut mechanism: Mechanism,
        scenario: &Scenario,
        choice: ModelChoice,
        geometry: &GeometryOptions,
    ) -> Result<Scene> {
        let derived = crate::geometry::derive(&mut mechanism, geometry)?;
        // The planar model where the mechanism is planar (unless the spatial one is asked for).
        let frame = match (choice, planar::detect_plane(&mechanism)) {
            (ModelChoice::Spatial, _) => None,
            (_, Ok(frame)) => Some(frame),
            (ModelChoice::Auto, Err(_)) => None,
            (ModelChoice::Planar, Err(why)) => {
                let pos = why.joint.and_then(|j| mechanism.joints[j].pos.clone());
                let message = format!(
                    "--model planar: the mechanism is not planar ({}); use --model spatial or auto",
                    why.reason
                );
                return Err(match pos {
                    Some(p) => Error::input_at(p, message),
                    None => Error::input(message),
                });
            }
        };
        let schedule = Schedule::new(&mechanism, scenario)?;
        // Degrees of freedom and redundancy from the model without drivers; for a large mechanism a
        // regular square φ_q (with the drivers) proves the count without an SVD.
        let free: Box<dyn Model> = match frame {
            Some(frame) => Box::new(planar::build(&mechanism, frame, &[])),
            None => Box::new(spatial_model(&mechanism, &[], &derived)),
        };
        let model: Box<dyn Model> = match frame {
            Some(frame) => Box::new(planar::build(&mechanism, frame, &schedule.joints)),
            None => Box::new(spatial_model(&mechanism, &schedule.joints, &derived)),
        };
        let (dof, jacobian_pattern) = match (model.nv() > crate::linalg::DENSE_MAX)
            .then(|| dof::count_dof_square(model.as_ref()))
        {
            Some(Some((d, pattern))) => (d, pattern),
            _ => (count_dof(free.as_ref()), None),
        };
        dof.check_drives(&mechanism, &schedule.joints, scenario)?;
        let mut warnings = Vec::new();
        if frame.is_none() {
            for note in &derived.notes {
                warnings.push(Warning {
                    code: "geometry_unavailable".into(),
                    message: note.clone(),
                });
            }
            for note in &derived.varying_normals {
                warnings.push(Warning {
                    code: "guide_normal_varies".into(),
                    message: note.clone(),
                });
            }
        }
        if dof.redundant > 0 {
            warnings.push(redundancy_warning(&mechanism, free.as_ref()));
        }
        let loads = loads::resolve(
            &mechanism,
            model.as_ref(),
            scenario,
            &schedule.samples,
            &mut warnings,
        )?;
        let gravity = scenario.gravity;
        let out = model.out_of_model(&gravity);
        let n = frame.map_or(nalgebra::Vector3::zeros(), |f| f.n);
        if out.abs() > 1e-12 * gravity.norm().max(1e-300)
            && mechanism.links.iter().any(|l| l.mass > 0.0)
        {
            warnings.push(Warning {
                code: "gravity_out_of_plane".into(),
                message: format!(
                    "gravity has a component {out:.6} m/s² along the plane normal [{:.3}, {:.3}, {:.3}]; the planar model ignores it (the out-of-plane reactions it causes are not computed)",
                    n.x, n.y, n.z
                ),
            });
        }
        let friction = mechanism
            .joints
            .iter()
            .enumerate()
            .map(|(id, j)| {
                let flat = frame.is_none() && derived.guide_normals[id].is_some();
                joint_friction(id, j, frame.is_none(), flat)
            })
            .collect();
        Ok(Scene {
            mechanism,
            model,
            schedule,
            loads,
            gravity,
            friction,
            warnings,
            dof,
            jacobian_pattern,
        })
    }

    /// Does any joint's friction depend on the reactions (and so need iteration)?
    pub fn needs_iteration(&self) -> bool {
        self.friction.iter().any(|f| f.law.is_some())
    }
}

/// The spatial model with the contact normals of prismatic guides from geometry.
pub fn spatial_model(
    mech: &Mechanism,
    driven: &[JointId],
    derived: &DerivedGeometry,
) -> spatial::SpatialModel {
    let mut model = spatial::build(mech, driven);
    for (id, n) in derived.guide_normals.iter().enumerate() {
        if let Some(n) = n {
            model.set_guide_normal(id, &n.normal);
        }
    }
    model
}

/// The `redundant_constraints` warning: how many equations are redundant, and the joints whose
/// reactions (and the friction they feed) the dynamics do not determine.
pub fn redundancy_warning(mech: &Mechanism, free: &dyn Model) -> Warning {
    let r = spatial::redundancy(free, &free.q0());
    let joints = Redundancy::joints_of(free, mech.joints.len(), &r.non_unique_rows);
    let names: Vec<String> = joints
        .iter()
        .map(|&j| format!("`{}`", mech.joints[j].name))
        .collect();
    Warning {
        code: "redundant_constraints".into(),
        message: format!(
            "{} of the {} constraint equations are redundant: the reactions of joints {} are not unique (tribo reports the minimum-norm ones), and neither is the friction they feed",
            r.redundant(),
            r.equations,
            names.join(", ")
        ),
    }
}

/// The friction of joint `j` as the samples evaluate it; `spatial` picks the laws of the spatial
/// model (three-dimensional loads) over the planar ones.
/// `flat`: a prismatic joint whose contact normal came from geometry takes the guide law along it.
fn joint_friction(
    id: JointId,
    j: &crate::model::Joint,
    spatial: bool,
    flat: bool,
) -> JointFriction {
    let spec = j.friction.as_ref();
    let law = spec.filter(|s| s.mu > 0.0).and_then(|s| match j.kind {
        JointKind::Revolute | JointKind::Continuous if spatial => {
            let arm = s.circle_arm();
            let thrust_arm = s.mu * s.thrust_radius;
            (arm > 0.0 || thrust_arm > 0.0).then_some(LoadLaw::Bearing {
                arm,
                thrust_arm,
                bending_arm: s.bending_arm,
            })
        }
        JointKind::Revolute | JointKind::Continuous => {
            let arm = s.circle_arm();
            (arm > 0.0).then_some(LoadLaw::Journal { arm })
        }
        JointKind::Prismatic if spatial && !flat => Some(LoadLaw::Slider {
            mu: s.mu,
            reaction_arm: s.reaction_arm.as_ref().map(|a| a.value),
        }),
        JointKind::Prismatic => Some(LoadLaw::Guide {
            mu: s.mu,
            reaction_arm: s.reaction_arm.as_ref().map(|a| a.value),
        }),
        JointKind::Spherical => s
            .ball_radius
            .filter(|r| *r > 0.0)
            .map(|r| LoadLaw::Ball { arm: s.mu * r }),
        JointKind::Fixed => None,
    });
    JointFriction {
        joint: id,
        law,
        constant: spec.map_or(0.0, |s| s.preload) + j.coulomb,
        damping: j.damping,
        stiction_velocity: spec.map_or(0.0, |s| s.stiction_velocity),
    }
}
