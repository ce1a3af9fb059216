//! Critical friction: for each joint, the friction coefficient at which the mechanism locks
//! somewhere along the scenario's trajectory (the other joints keep theirs), found by bisection on
//! whole analyses. Self-locking shows as a sample without a solution (design notes, fact 5).

use crate::analysis::{Analysis, Options};
use crate::error::{Error, Result};
use crate::model::Mechanism;
use crate::scenario::Scenario;
use crate::scene::{ModelChoice, Scene};
use serde::Serialize;

/// Largest μ tried; a joint that does not lock below it is reported as not locking.
pub const MU_MAX: f64 = 1e3;
/// Relative width of the final bisection bracket.
const REL_TOL: f64 = 1e-4;

/// The critical coefficient of one joint.
#[derive(Debug, Clone, Serialize)]
pub struct CriticalFriction {
    /// The joint's URDF name.
    pub joint: String,
    /// The coefficient in the URDF.
    pub mu: f64,
    /// The smallest μ (within 1e-4 relative) at which some sample has no solution; None if the
    /// trajectory solves up to [`MU_MAX`].
    pub critical: Option<f64>,
    /// The first sample without a solution at the critical μ, and why.
    pub sample: Option<usize>,
    /// Why that sample has no solution.
    pub reason: Option<String>,
}

/// Is there a sample without a solution with these friction coefficients? Some((sample, message)).
fn locks(
    mech: &Mechanism,
    scenario: &Scenario,
    choice: ModelChoice,
    opts: &Options,
) -> Result<Option<(usize, String)>> {
    let scene = Scene::new(mech.clone(), scenario, choice)?;
    match Analysis::new(&scene).run(opts) {
        Ok(_) => Ok(None),
        Err(Error::NoSolution { sample, message }) => Ok(Some((sample, message))),
        Err(e) => Err(e),
    }
}

/// The critical friction coefficient of every joint with `<tribo:friction>`.
pub fn critical_friction(
    mech: &Mechanism,
    scenario: &Scenario,
    choice: ModelChoice,
    opts: &Options,
) -> Result<Vec<CriticalFriction>> {
    let mut out = Vec::new();
    for (id, joint) in mech.joints.iter().enumerate() {
        let Some(spec) = &joint.friction else {
            continue;
        };
        let with = |mu: f64| {
            let mut m = mech.clone();
            m.joints[id].friction.as_mut().expect("has friction").mu = mu;
            m
        };
        let test = |mu: f64| locks(&with(mu), scenario, choice, opts);
        if test(0.0)?.is_some() {
            // Without this joint's friction there is already no solution: nothing to attribute.
            out.push(CriticalFriction {
                joint: joint.name.clone(),
                mu: spec.mu,
                critical: None,
                sample: None,
                reason: Some(
                    "the trajectory has no solution even without this joint's friction".into(),
                ),
            });
            continue;
        }
        let (mut lo, mut hi) = (0.0, spec.mu.max(0.05));
        let mut failure = test(hi)?;
        while failure.is_none() && hi < MU_MAX {
            lo = hi;
            hi = (hi * 2.0).min(MU_MAX);
            failure = test(hi)?;
        }
        if failure.is_none() {
            out.push(CriticalFriction {
                joint: joint.name.clone(),
                mu: spec.mu,
                critical: None,
                sample: None,
                reason: None,
            });
            continue;
        }
        while hi - lo > REL_TOL * hi {
            let mid = 0.5 * (lo + hi);
            match test(mid)? {
                Some(f) => {
                    hi = mid;
                    failure = Some(f);
                }
                None => lo = mid,
            }
        }
        let (sample, reason) = failure.expect("locks at hi");
        out.push(CriticalFriction {
            joint: joint.name.clone(),
            mu: spec.mu,
            critical: Some(hi),
            sample: Some(sample),
            reason: Some(reason),
        });
    }
    Ok(out)
}
