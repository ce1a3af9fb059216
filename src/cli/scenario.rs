//! The scenario the flags ask for: the file, with the flags' overrides applied.

use super::args::ScenarioOverrides;
use crate::error::{Error, Result};
use crate::scenario::{read::read_scenario, Drive, Named, Scenario};
use crate::units::{parse_quantity, Quantity};
use nalgebra::Vector3;
use std::path::Path;

fn quantity(flag: &str, text: &str) -> Result<Quantity> {
    parse_quantity(text).map_err(|e| Error::input(format!("--{flag}: {e}")))
}

/// Reads the scenario file (if any) and applies the command-line overrides.
pub fn load(file: Option<&Path>, o: &ScenarioOverrides) -> Result<Scenario> {
    let mut scenario = match file {
        Some(p) => Some(read_scenario(p)?),
        None => None,
    };
    if let Some(spec) = &o.drive {
        let (joint, speed) = spec.split_once('=').ok_or_else(|| {
            Error::input(format!(
                "--drive `{spec}`: expected JOINT=SPEED, e.g. crank_joint=2000rpm"
            ))
        })?;
        let speed = quantity("drive", speed)?;
        if speed.value == 0.0 {
            return Err(Error::input("--drive: the speed must not be zero"));
        }
        let joint = Named {
            name: joint.trim().to_string(),
            pos: None,
        };
        let (start, step, steps, from_file) = match scenario.as_ref().map(|s| &s.drive) {
            Some(Drive::Constant {
                start,
                step,
                steps,
                value_pos,
                ..
            }) => (
                *start,
                *step,
                *steps,
                // Start and step are still the file's; the speed is the flag's.
                crate::scenario::ValuePositions {
                    speed: None,
                    ..value_pos.clone()
                },
            ),
            // The default step is an angle: on a prismatic joint the scene refuses it and asks
            // for --step (there is no length that would suit every slider).
            _ => (
                Quantity::si(0.0),
                Quantity {
                    value: 5f64.to_radians(),
                    dim: Some(crate::units::Dim::Angle),
                },
                72,
                Default::default(),
            ),
        };
        let drive = Drive::Constant {
            joint,
            speed,
            start,
            step,
            steps,
            pos: None,
            value_pos: from_file,
        };
        match &mut scenario {
            Some(s) => s.drive = drive,
            None => {
                scenario = Some(Scenario {
                    gravity: Vector3::new(0.0, 0.0, -9.80665),
                    drive,
                    loads: vec![],
                    source: None,
                });
            }
        }
    }
    let mut scenario = scenario.ok_or_else(|| {
        Error::input("nothing drives the mechanism: give --scenario FILE or --drive JOINT=SPEED (with --step and --steps)")
    })?;
    if o.start.is_some() || o.step.is_some() || o.steps.is_some() {
        let Drive::Constant {
            joint,
            start,
            step,
            steps,
            speed,
            pos,
            value_pos,
        } = &mut scenario.drive
        else {
            return Err(Error::input(
                "--start, --step and --steps apply to a constant-speed drive, not to a trajectory",
            ));
        };
        // Values from flags have no place in the file: messages about them must not point there.
        joint.pos = None;
        *pos = None;
        if let Some(s) = &o.start {
            *start = quantity("start", s)?;
            value_pos.start = None;
        }
        if let Some(s) = &o.step {
            *step = quantity("step", s)?;
            value_pos.step = None;
        }
        if let Some(n) = o.steps {
            if n == 0 || n > crate::scenario::MAX_STEPS {
                return Err(Error::input(format!(
                    "--steps must be between 1 and {}",
                    crate::scenario::MAX_STEPS
                )));
            }
            *steps = n;
        }
        if step.value == 0.0 || step.value.signum() != speed.value.signum() {
            return Err(Error::input(
                "--step must be non-zero and have the sign of the drive speed",
            ));
        }
    }
    if let Some(g) = &o.gravity {
        let parts: Vec<f64> = g
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| {
                Error::input(format!(
                    "--gravity `{g}`: expected three numbers X,Y,Z in m/s²"
                ))
            })?;
        if parts.len() != 3 {
            return Err(Error::input(format!(
                "--gravity `{g}`: expected three numbers X,Y,Z in m/s², not {}",
                parts.len()
            )));
        }
        if !parts.iter().all(|v| v.is_finite()) {
            return Err(Error::input(format!(
                "--gravity `{g}`: the components must be finite numbers (m/s²)"
            )));
        }
        scenario.gravity = Vector3::new(parts[0], parts[1], parts[2]);
    }
    Ok(scenario)
}
