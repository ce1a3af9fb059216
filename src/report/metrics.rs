//! Figures of merit of a report: peaks and means that `tribo analyse --fail-above` gates on and
//! `tribo sweep` tabulates.
//!
//! | name | joint part | value |
//! |---|---|---|
//! | `peak_drive_effort` | a driven joint, or all | max over samples of abs(drive effort), N·m or N |
//! | `peak_force` | any joint, or all | max over samples of the reaction force magnitude, N |
//! | `peak_moment` | any joint, or all | max over samples of the reaction moment magnitude, N·m |
//! | `peak_friction` | any joint, or all | max over samples of abs(friction), N·m or N |
//! | `mean_friction_power` | any joint, or the sum over all | mean over samples of −friction·relative_velocity, W |
//! | `peak_friction_power` | any joint, or the sum over all | max over samples of the same, W |
//! | `total_iterations` | none | `summary.total_iterations` |
//! | `max_residual` | none | max over samples of `residual` |
//!
//! ```
//! use tribo::report::metrics::{Metric, Threshold};
//! let t: Threshold = "peak_force:crank_pin=2e4".parse().unwrap();
//! assert_eq!(t.metric, Metric::PeakForce);
//! assert_eq!(t.joint.as_deref(), Some("crank_pin"));
//! assert_eq!(t.limit, 2e4);
//! ```

use super::{JointResult, Report, Step};
use std::fmt;
use std::str::FromStr;

/// Magnitude of a joint's reaction force, N.
pub fn force_magnitude(j: &JointResult) -> f64 {
    norm(&j.force)
}

/// Magnitude of a joint's reaction moment, N·m.
pub fn moment_magnitude(j: &JointResult) -> f64 {
    norm(&j.moment)
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Power dissipated by a joint's friction, W: −friction·relative_velocity (≥ 0 for Coulomb
/// friction and damping, which oppose the relative motion).
pub fn friction_power(j: &JointResult) -> f64 {
    -j.friction * j.relative_velocity
}

/// Friction power of one step, summed over the joints (or of one joint), W.
pub fn step_friction_power(step: &Step, joint: Option<&str>) -> f64 {
    step.joints
        .0
        .iter()
        .filter(|(name, _)| joint.is_none_or(|j| j == name))
        .map(|(_, r)| friction_power(r))
        .sum()
}

/// A figure of merit of a report (see the module documentation for the table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// `peak_drive_effort`: max over samples of abs(drive effort), N·m or N.
    PeakDriveEffort,
    /// `peak_force`: max over samples of the reaction force magnitude, N.
    PeakForce,
    /// `peak_moment`: max over samples of the reaction moment magnitude, N·m.
    PeakMoment,
    /// `peak_friction`: max over samples of abs(friction), N·m or N.
    PeakFriction,
    /// `mean_friction_power`: mean over samples of −friction·relative_velocity, W.
    MeanFrictionPower,
    /// `peak_friction_power`: max over samples of the same, W.
    PeakFrictionPower,
    /// `total_iterations`: the report's total friction iterations.
    TotalIterations,
    /// `max_residual`: the largest final residual of any sample.
    MaxResidual,
}

impl Metric {
    /// Every metric, in the order of the documentation.
    pub const ALL: [Metric; 8] = [
        Metric::PeakDriveEffort,
        Metric::PeakForce,
        Metric::PeakMoment,
        Metric::PeakFriction,
        Metric::MeanFrictionPower,
        Metric::PeakFrictionPower,
        Metric::TotalIterations,
        Metric::MaxResidual,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Metric::PeakDriveEffort => "peak_drive_effort",
            Metric::PeakForce => "peak_force",
            Metric::PeakMoment => "peak_moment",
            Metric::PeakFriction => "peak_friction",
            Metric::MeanFrictionPower => "mean_friction_power",
            Metric::PeakFrictionPower => "peak_friction_power",
            Metric::TotalIterations => "total_iterations",
            Metric::MaxResidual => "max_residual",
        }
    }

    /// Can the metric be restricted to one joint (`NAME:JOINT`)?
    pub fn takes_joint(self) -> bool {
        !matches!(self, Metric::TotalIterations | Metric::MaxResidual)
    }

    /// The metric's value in `report`, over all joints (`joint` None) or one joint. None when the
    /// joint is not in the report.
    pub fn evaluate(self, report: &Report, joint: Option<&str>) -> Option<f64> {
        let steps = &report.steps;
        if let Some(j) = joint {
            let known = match self {
                Metric::PeakDriveEffort => steps
                    .first()
                    .is_none_or(|s| s.drive_efforts.get(j).is_some()),
                _ => steps.first().is_none_or(|s| s.joints.get(j).is_some()),
            };
            if !known {
                return None;
            }
        }
        let joint_max = |f: &dyn Fn(&JointResult) -> f64| {
            steps
                .iter()
                .flat_map(|s| s.joints.0.iter())
                .filter(|(name, _)| joint.is_none_or(|j| j == name))
                .map(|(_, r)| f(r))
                .fold(0.0f64, f64::max)
        };
        Some(match self {
            Metric::PeakDriveEffort => steps
                .iter()
                .flat_map(|s| s.drive_efforts.0.iter())
                .filter(|(name, _)| joint.is_none_or(|j| j == name))
                .map(|(_, e)| e.abs())
                .fold(0.0, f64::max),
            Metric::PeakForce => joint_max(&force_magnitude),
            Metric::PeakMoment => joint_max(&moment_magnitude),
            Metric::PeakFriction => joint_max(&|r| r.friction.abs()),
            Metric::MeanFrictionPower => {
                if steps.is_empty() {
                    0.0
                } else {
                    steps
                        .iter()
                        .map(|s| step_friction_power(s, joint))
                        .sum::<f64>()
                        / steps.len() as f64
                }
            }
            Metric::PeakFrictionPower => steps
                .iter()
                .map(|s| step_friction_power(s, joint))
                .fold(f64::NEG_INFINITY, f64::max)
                .max(0.0),
            Metric::TotalIterations => report.summary.total_iterations as f64,
            Metric::MaxResidual => steps.iter().map(|s| s.residual).fold(0.0, f64::max),
        })
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Metric {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Metric::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown quantity `{s}`; the quantities are: {}",
                    Metric::ALL.map(Metric::name).join(", ")
                )
            })
    }
}

/// `QUANTITY[:JOINT]=VALUE`: the run fails when the quantity exceeds VALUE.
#[derive(Debug, Clone, PartialEq)]
pub struct Threshold {
    /// The quantity.
    pub metric: Metric,
    /// The joint after `:`; None = over all joints (or drives).
    pub joint: Option<String>,
    /// SI.
    pub limit: f64,
}

impl FromStr for Threshold {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}`: expected QUANTITY=VALUE, e.g. peak_drive_effort=500"))?;
        let (metric, joint) = match name.trim().split_once(':') {
            Some((m, j)) => (m.trim(), Some(j.trim().to_string())),
            None => (name.trim(), None),
        };
        let metric: Metric = metric.parse().map_err(|e| format!("`{s}`: {e}"))?;
        if let Some(j) = &joint {
            if !metric.takes_joint() {
                return Err(format!(
                    "`{s}`: {metric} applies to the whole analysis, not to a joint"
                ));
            }
            if j.is_empty() {
                return Err(format!("`{s}`: the joint name after `:` is empty"));
            }
        }
        let limit: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("`{s}`: `{value}` is not a finite number (SI units)"))?;
        Ok(Threshold {
            metric,
            joint,
            limit,
        })
    }
}

impl fmt::Display for Threshold {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.joint {
            Some(j) => write!(f, "{}:{j}={}", self.metric, self.limit),
            None => write!(f, "{}={}", self.metric, self.limit),
        }
    }
}

impl Threshold {
    /// Checks the joint name against the mechanism: `joints` are all joints, `drives` the driven
    /// ones (the only ones `peak_drive_effort` can name).
    pub fn check_joint(&self, joints: &[&str], drives: &[&str]) -> Result<(), String> {
        let Some(j) = &self.joint else { return Ok(()) };
        let (list, what) = if self.metric == Metric::PeakDriveEffort {
            (drives, "driven joints")
        } else {
            (joints, "joints")
        };
        if list.contains(&j.as_str()) {
            Ok(())
        } else {
            Err(format!(
                "--fail-above {self}: unknown joint `{j}` (the {what} are: {})",
                list.join(", ")
            ))
        }
    }

    /// The value in `report` and whether it exceeds the limit.
    pub fn check(&self, report: &Report) -> Option<(f64, bool)> {
        let v = self.metric.evaluate(report, self.joint.as_deref())?;
        Some((v, v > self.limit))
    }
}
