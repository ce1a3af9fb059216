//! The drive schedule: at each sample, time and the prescribed position, velocity and
//! acceleration of every driven joint.

use crate::error::{Error, Result, SourcePos};
use crate::model::{JointId, JointKind, Mechanism};
use crate::scenario::{Drive, Named, Scenario};
use crate::units::{Dim, Quantity};

/// The drive targets at one sample, one entry per driven joint (in [`Schedule::joints`] order).
#[derive(Debug, Clone)]
pub struct DriveSample {
    /// Time since the first sample, s.
    pub time: f64,
    /// Prescribed positions, rad or m.
    pub position: Vec<f64>,
    /// Prescribed velocities, rad/s or m/s.
    pub velocity: Vec<f64>,
    /// Prescribed accelerations, rad/s² or m/s² (0 for a constant-speed drive).
    pub acceleration: Vec<f64>,
}

/// The drive targets of every sample of a scenario, resolved against the mechanism.
#[derive(Debug, Clone)]
pub struct Schedule {
    /// Driven joints, in the order of the samples' vectors.
    pub joints: Vec<JointId>,
    /// One entry per sample, in order.
    pub samples: Vec<DriveSample>,
}

fn resolve_joint(mech: &Mechanism, named: &Named) -> Result<JointId> {
    let id = mech.joint_id(&named.name).ok_or_else(|| {
        let known: Vec<&str> = mech.joints.iter().map(|j| j.name.as_str()).collect();
        let msg = format!(
            "unknown joint `{}` (the mechanism has: {})",
            named.name,
            known.join(", ")
        );
        match &named.pos {
            Some(p) => Error::input_at(p.clone(), msg),
            None => Error::input(msg),
        }
    })?;
    let kind = mech.joints[id].kind;
    if !matches!(
        kind,
        JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
    ) {
        let msg = format!("joint `{}` is {} and cannot be driven: drive a revolute, continuous or prismatic joint", named.name, kind.name());
        return Err(match &named.pos {
            Some(p) => Error::input_at(p.clone(), msg),
            None => Error::input(msg),
        });
    }
    Ok(id)
}

/// Refuses a value whose unit does not fit the joint (rpm on a slider, m/s on a crank), at `at`,
/// where the scenario wrote the value (None: it came from a flag or a default).
fn check_dim(
    q: &Quantity,
    at: &Option<SourcePos>,
    kind: JointKind,
    speed: bool,
    what: &str,
    named: &Named,
) -> Result<()> {
    let Some(dim) = q.dim else { return Ok(()) };
    let ok = match (kind, speed) {
        (JointKind::Prismatic, false) => dim == Dim::Length,
        (JointKind::Prismatic, true) => dim == Dim::LinearSpeed,
        (_, false) => dim == Dim::Angle,
        (_, true) => dim == Dim::AngularSpeed,
    };
    if ok {
        return Ok(());
    }
    let want = match (kind, speed) {
        (JointKind::Prismatic, false) => "a length (m, cm, mm)",
        (JointKind::Prismatic, true) => "a linear speed (m/s, mm/s)",
        (_, false) => "an angle (rad, deg, rev)",
        (_, true) => "an angular speed (rad/s, rpm, deg/s)",
    };
    let mut msg = format!(
        "the drive's {what} for {} joint `{}` must be {want}",
        kind.name(),
        named.name
    );
    if at.is_none() {
        // The value came from command-line flags or a default: say which flag sets it.
        let flag = if speed {
            "--drive JOINT=SPEED"
        } else {
            &format!("--{what}")
        };
        msg = if kind == JointKind::Prismatic && what == "step" && dim == Dim::Angle {
            format!("{msg}: set it with --step (e.g. --step 1mm); without a scenario a --drive steps by 5deg, which is for revolute joints")
        } else {
            format!("{msg}: set it with {flag} (a --drive takes its start and step from the scenario, or 0 and 5deg)")
        };
    }
    Err(match at {
        Some(p) => Error::input_at(p.clone(), msg),
        None => Error::input(msg),
    })
}

impl Schedule {
    /// Resolves the scenario's drive against the mechanism: checks that every driven joint
    /// exists, can be driven, and that the units fit its kind. Where a trajectory has no `J.vel`
    /// or `J.acc` columns, its positions are differentiated (parabolas through three neighbouring
    /// samples, second-order accurate).
    pub fn new(mech: &Mechanism, scenario: &Scenario) -> Result<Schedule> {
        match &scenario.drive {
            Drive::Constant {
                joint,
                speed,
                start,
                step,
                steps,
                value_pos,
                ..
            } => {
                let id = resolve_joint(mech, joint)?;
                let kind = mech.joints[id].kind;
                check_dim(speed, &value_pos.speed, kind, true, "speed", joint)?;
                check_dim(start, &value_pos.start, kind, false, "start", joint)?;
                check_dim(step, &value_pos.step, kind, false, "step", joint)?;
                let samples = (0..*steps)
                    .map(|k| {
                        let offset = k as f64 * step.value;
                        DriveSample {
                            time: offset / speed.value,
                            position: vec![start.value + offset],
                            velocity: vec![speed.value],
                            acceleration: vec![0.0],
                        }
                    })
                    .collect();
                Ok(Schedule {
                    joints: vec![id],
                    samples,
                })
            }
            Drive::Trajectory(t) => {
                let joints = t
                    .columns
                    .iter()
                    .map(|c| resolve_joint(mech, &c.joint))
                    .collect::<Result<Vec<_>>>()?;
                let derived: Vec<(Vec<f64>, Vec<f64>)> = t
                    .columns
                    .iter()
                    .map(|c| {
                        let v = c
                            .velocity
                            .clone()
                            .unwrap_or_else(|| differentiate(&t.time, &c.position));
                        let a = c
                            .acceleration
                            .clone()
                            .unwrap_or_else(|| differentiate(&t.time, &v));
                        (v, a)
                    })
                    .collect();
                let t0 = t.time.first().copied().unwrap_or(0.0);
                let samples = (0..t.time.len())
                    .map(|k| DriveSample {
                        time: t.time[k] - t0,
                        position: t.columns.iter().map(|c| c.position[k]).collect(),
                        velocity: derived.iter().map(|d| d.0[k]).collect(),
                        acceleration: derived.iter().map(|d| d.1[k]).collect(),
                    })
                    .collect();
                Ok(Schedule { joints, samples })
            }
        }
    }
}

/// Derivative of samples y(t) on a possibly non-uniform grid: the derivative of the parabola through
/// three neighbouring points (central inside, one-sided at the ends), second-order accurate: the
/// error is about h²·|y‴|/6 inside and h²·|y‴|/3 at the ends, h the step.
pub fn differentiate(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    if n < 2 {
        return vec![0.0; n];
    }
    if n == 2 {
        let d = (y[1] - y[0]) / (t[1] - t[0]);
        return vec![d, d];
    }
    let parabola = |i0: usize, at: f64| {
        let (x0, x1, x2) = (t[i0], t[i0 + 1], t[i0 + 2]);
        let (y0, y1, y2) = (y[i0], y[i0 + 1], y[i0 + 2]);
        y0 * (2.0 * at - x1 - x2) / ((x0 - x1) * (x0 - x2))
            + y1 * (2.0 * at - x0 - x2) / ((x1 - x0) * (x1 - x2))
            + y2 * (2.0 * at - x0 - x1) / ((x2 - x0) * (x2 - x1))
    };
    (0..n)
        .map(|i| parabola(i.saturating_sub(1).min(n - 3), t[i]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::differentiate;

    #[test]
    fn parabolas_are_differentiated_exactly() {
        let t = [0.0, 0.1, 0.25, 0.3, 0.5];
        let y: Vec<f64> = t.iter().map(|x| 3.0 * x * x - x + 2.0).collect();
        for (d, x) in differentiate(&t, &y).iter().zip(t) {
            assert!((d - (6.0 * x - 1.0)).abs() < 1e-12);
        }
    }
}
