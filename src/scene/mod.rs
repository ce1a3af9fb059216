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

use crate::constraints::{planar, Model};
use crate::error::{Error, Result};
use crate::friction::LoadLaw;
use crate::model::{JointId, JointKind, Mechanism};
use crate::scenario::Scenario;

/// Which constraint model to use (`--model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelChoice {
    Auto,
    Planar,
    Spatial,
}

/// A warning for the report's `summary.warnings`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Warning {
    pub code: String,
    pub message: String,
}

/// The friction of one joint, as the samples evaluate it.
#[derive(Debug, Clone)]
pub struct JointFriction {
    pub joint: JointId,
    /// The load-dependent part; None when μ = 0 or there is no `<tribo:friction>`.
    pub law: Option<LoadLaw>,
    /// Load-independent magnitude: preload + `<dynamics friction>`.
    pub constant: f64,
    /// `<dynamics damping>`.
    pub damping: f64,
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
    pub mechanism: Mechanism,
    /// The constraint model with the drivers.
    pub model: Box<dyn Model>,
    pub schedule: Schedule,
    pub loads: Vec<AppliedLoad>,
    /// World gravity, m/s².
    pub gravity: nalgebra::Vector3<f64>,
    /// One per mechanism joint, same index.
    pub friction: Vec<JointFriction>,
    pub warnings: Vec<Warning>,
    pub dof: DofCount,
}

impl Scene {
    /// Compiles a mechanism and a scenario.
    pub fn new(mechanism: Mechanism, scenario: &Scenario, choice: ModelChoice) -> Result<Scene> {
        let frame = match (choice, planar::detect_plane(&mechanism)) {
            (ModelChoice::Spatial, _) => {
                return Err(Error::input(
                    "the spatial model is not available yet: analyse planar mechanisms with --model auto or planar",
                ))
            }
            (_, Ok(frame)) => frame,
            (_, Err(why)) => {
                let pos = why.joint.and_then(|j| mechanism.joints[j].pos.clone());
                let message = format!(
                    "the mechanism is not planar ({}); the spatial model is not available yet",
                    why.reason
                );
                return Err(match pos {
                    Some(p) => Error::input_at(p, message),
                    None => Error::input(message),
                });
            }
        };
        let schedule = Schedule::new(&mechanism, scenario)?;
        let model: Box<dyn Model> = Box::new(planar::build(&mechanism, frame, &schedule.joints));
        // Large mechanisms: a regular square φ_q proves the count without an SVD.
        let dof = match (model.nv() > crate::linalg::DENSE_MAX)
            .then(|| dof::count_dof_square(model.as_ref()))
        {
            Some(Some(d)) => d,
            _ => count_dof(&planar::build(&mechanism, frame, &[])),
        };
        dof.check_drives(&mechanism, &schedule.joints, scenario)?;
        let mut warnings = Vec::new();
        if dof.redundant > 0 {
            warnings.push(Warning {
                code: "redundant_constraints".into(),
                message: format!(
                    "{} of the {} constraint equations are redundant: the reactions they share are not unique (tribo reports the minimum-norm ones), and neither is the friction they feed",
                    dof.redundant, dof.equations
                ),
            });
        }
        let loads = loads::resolve(&mechanism, model.as_ref(), scenario, &mut warnings)?;
        let gravity = scenario.gravity;
        let out = model.out_of_model(&gravity);
        if out.abs() > 1e-12 * gravity.norm().max(1e-300)
            && mechanism.links.iter().any(|l| l.mass > 0.0)
        {
            warnings.push(Warning {
                code: "gravity_out_of_plane".into(),
                message: format!(
                    "gravity has a component {out:.6} m/s² along the plane normal [{:.3}, {:.3}, {:.3}]; the planar model ignores it (the out-of-plane reactions it causes are not computed)",
                    frame.n.x, frame.n.y, frame.n.z
                ),
            });
        }
        let friction = mechanism
            .joints
            .iter()
            .enumerate()
            .map(|(id, j)| joint_friction(id, j))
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
        })
    }

    /// Does any joint's friction depend on the reactions (and so need iteration)?
    pub fn needs_iteration(&self) -> bool {
        self.friction.iter().any(|f| f.law.is_some())
    }
}

fn joint_friction(id: JointId, j: &crate::model::Joint) -> JointFriction {
    let spec = j.friction.as_ref();
    let law = spec.filter(|s| s.mu > 0.0).and_then(|s| match j.kind {
        JointKind::Revolute | JointKind::Continuous => {
            let arm = s.circle_arm();
            (arm > 0.0).then_some(LoadLaw::Journal { arm })
        }
        JointKind::Prismatic => Some(LoadLaw::Guide {
            mu: s.mu,
            reaction_arm: s.reaction_arm.as_ref().map(|a| a.value),
        }),
        JointKind::Fixed | JointKind::Spherical => None,
    });
    JointFriction {
        joint: id,
        law,
        constant: spec.map_or(0.0, |s| s.preload) + j.coulomb,
        damping: j.damping,
        stiction_velocity: spec.map_or(0.0, |s| s.stiction_velocity),
    }
}
