//! Parameter sweeps (`tribo sweep`): the same analysis over a range of friction coefficients,
//! drive speeds or load scales, one case per value, on all cores (rayon).
//!
//! Each case builds its own [`Scene`] from a modified copy of the mechanism and scenario:
//!
//! - `mu`: the Coulomb coefficient μ of every joint with `<tribo:friction>` (or of the joints
//!   listed with [`SweepSpec::joints`]); pin radii, models and preloads stay as they are;
//! - `speed`: the speed of the constant-speed drive (the positions stay, the times scale);
//! - `load_scale`: a factor on every load of the scenario: constant forces, tabulated
//!   magnitudes, spring stiffness and damping (gravity is not a load and is not scaled).
//!
//! A case whose analysis has no solution at some sample (the exit-3 kind) becomes a row with the
//! reason; it does not stop the sweep. Bad input (the exit-2 kind) stops it.
//!
//! ```
//! use std::path::Path;
//! use tribo::analysis::Options;
//! use tribo::scene::ModelChoice;
//! use tribo::sweep::{run, SweepSpec};
//! let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
//! let mechanism = tribo::urdf::read_urdf(&robots.join("slider_crank.urdf"))?;
//! let scenario = tribo::scenario::read::read_scenario(&robots.join("slider_crank.json"))?;
//! let spec: SweepSpec = "mu=0.05:0.3:6".parse().map_err(tribo::Error::input)?;
//! let opts = Options::default();
//! let sweep = run(&mechanism, &scenario, &spec, ModelChoice::Auto, &opts, None, &|| {})?;
//! assert_eq!((sweep.cases.len(), sweep.failures()), (6, 0));
//! let mut last_loss = 0.0;
//! for case in &sweep.cases {
//!     let figures = case.outcome.as_ref().expect("the slider-crank does not lock below μ = 0.3");
//!     println!("{}: peak {:.1} N·m", case.label, figures.peak_drive_effort);
//!     // More friction, more power lost in the joints.
//!     assert!(figures.mean_friction_power > last_loss);
//!     last_loss = figures.mean_friction_power;
//! }
//! # Ok::<(), tribo::Error>(())
//! ```

use crate::analysis::{Analysis, Options};
use crate::error::{Error, Result};
use crate::model::{JointKind, Mechanism};
use crate::report::metrics::Metric;
use crate::report::{Ordered, Report};
use crate::scenario::{Drive, ForceValue, Load, Scenario};
use crate::scene::{ModelChoice, Scene};
use crate::units::{parse_quantity, Dim, Quantity};
use rayon::prelude::*;
use serde::Serialize;
use std::io::Write;
use std::str::FromStr;

/// What a sweep varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    /// The Coulomb coefficient of the joints' friction.
    Mu,
    /// The constant drive speed (rad/s or m/s).
    Speed,
    /// A factor on every load.
    LoadScale,
}

impl Parameter {
    /// The name on the command line (`mu`, `speed`, `load_scale`).
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Mu => "mu",
            Parameter::Speed => "speed",
            Parameter::LoadScale => "load_scale",
        }
    }
}

/// One value of the parameter: SI, and as the user wrote its unit.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepValue {
    /// SI (rad/s or m/s for a speed).
    pub value: f64,
    /// The value in the unit the user gave, e.g. `1500rpm`.
    pub label: String,
    /// The dimension the unit implied (speeds).
    pub dim: Option<Dim>,
}

/// `PARAM=START:END:COUNT` (COUNT values, both ends included) or `PARAM=V1,V2,...`, with
/// `--joints` for μ.
///
/// ```
/// let s: tribo::sweep::SweepSpec = "speed=500rpm:3000rpm:6".parse().unwrap();
/// assert_eq!(s.values.len(), 6);
/// assert_eq!(s.values[1].label, "1000rpm");
/// assert!((s.values[1].value - 1000.0 * std::f64::consts::PI / 30.0).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// What varies.
    pub parameter: Parameter,
    /// The cases, in order.
    pub values: Vec<SweepValue>,
    /// For `mu`: the joints whose μ changes; None = every joint with `<tribo:friction>`.
    pub joints: Option<Vec<String>>,
}

/// The unit part of a quantity as written (`"1500 rpm"` → `"rpm"`).
fn unit_of(text: &str) -> &str {
    text.trim()
        .trim_start_matches(|c: char| c.is_ascii_digit() || "+-.eE".contains(c))
        .trim()
}

fn format_number(v: f64) -> String {
    // Ten significant digits hide the rounding of the linear spacing (0.15000000000000002).
    let rounded: f64 = format!("{v:.9e}").parse().unwrap_or(v);
    if rounded == 0.0 {
        "0".into()
    } else {
        rounded.to_string()
    }
}

impl FromStr for SweepSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        SweepSpec::parse(s)
    }
}

impl SweepSpec {
    fn parse<'a>(s: &'a str) -> Result<Self, String> {
        let (name, range) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}`: expected PARAM=START:END:COUNT, e.g. mu=0.05:0.5:10"))?;
        let parameter = match name.trim() {
            "mu" => Parameter::Mu,
            "speed" => Parameter::Speed,
            "load_scale" => Parameter::LoadScale,
            other => {
                return Err(format!(
                    "unknown sweep parameter `{other}`; the parameters are mu, speed, load_scale"
                ))
            }
        };
        let quantity = |t: &'a str| -> Result<(Quantity, &'a str), String> {
            let q = parse_quantity(t).map_err(|e| format!("--param {s}: {e}"))?;
            if parameter != Parameter::Speed && q.dim.is_some() {
                return Err(format!(
                    "--param {s}: {} takes plain numbers, not `{}`",
                    parameter.name(),
                    t.trim()
                ));
            }
            if let Some(d) = q.dim {
                if !matches!(d, Dim::AngularSpeed | Dim::LinearSpeed) {
                    return Err(format!(
                        "--param {s}: `{}` is not a speed (rpm, rad/s, m/s, ...)",
                        t.trim()
                    ));
                }
            }
            Ok((q, unit_of(t)))
        };
        let ends: Vec<&str> = range.split(':').collect();
        let mut points: Vec<(Quantity, &str)> = Vec::new();
        match ends.as_slice() {
            [a, b, n] => {
                let n: usize = n.trim().parse().ok().filter(|&n| n > 0).ok_or_else(|| {
                    format!("--param {s}: the count `{n}` must be a positive integer")
                })?;
                let (qa, ua) = quantity(a)?;
                let (qb, ub) = quantity(b)?;
                if qa.dim != qb.dim && qa.dim.is_some() && qb.dim.is_some() {
                    return Err(format!(
                        "--param {s}: the two ends have different dimensions"
                    ));
                }
                let dim = qa.dim.or(qb.dim);
                let unit = if ua.is_empty() { ub } else { ua };
                for i in 0..n {
                    let f = if n == 1 {
                        0.0
                    } else {
                        i as f64 / (n - 1) as f64
                    };
                    let v = qa.value + (qb.value - qa.value) * f;
                    points.push((Quantity { value: v, dim }, unit));
                }
            }
            [list] => {
                for t in list.split(',') {
                    points.push(quantity(t)?);
                }
            }
            _ => {
                return Err(format!(
                    "--param {s}: expected START:END:COUNT or a comma-separated list"
                ))
            }
        }
        let mut values = Vec::with_capacity(points.len());
        for (q, unit) in points {
            let label = if unit.is_empty() {
                format_number(q.value)
            } else {
                let factor = parse_quantity(&format!("1{unit}"))
                    .map(|u| u.value)
                    .unwrap_or(1.0);
                format!("{}{unit}", format_number(q.value / factor))
            };
            match parameter {
                Parameter::Mu if q.value < 0.0 => {
                    return Err(format!("--param {s}: μ must be ≥ 0, not {label}"))
                }
                Parameter::Speed if q.value == 0.0 => {
                    return Err(format!("--param {s}: the speed must not be zero"))
                }
                _ => {}
            }
            values.push(SweepValue {
                value: q.value,
                label,
                dim: q.dim,
            });
        }
        Ok(SweepSpec {
            parameter,
            values,
            joints: None,
        })
    }
}

/// What one successful case gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseSummary {
    /// Largest abs(drive effort) over the samples and drives, N·m or N.
    pub peak_drive_effort: f64,
    /// Mean over the samples of the friction power loss summed over the joints, W.
    pub mean_friction_power: f64,
    /// Per joint, the largest reaction force magnitude over the samples, N.
    pub peak_force: Ordered<f64>,
    /// Friction iterations of the whole analysis.
    pub total_iterations: usize,
}

impl CaseSummary {
    /// The figures of a report.
    pub fn of(report: &Report) -> CaseSummary {
        let joints = report.steps.first().map_or(vec![], |s| {
            s.joints.0.iter().map(|(n, _)| n.clone()).collect()
        });
        CaseSummary {
            peak_drive_effort: Metric::PeakDriveEffort
                .evaluate(report, None)
                .unwrap_or(0.0),
            mean_friction_power: Metric::MeanFrictionPower
                .evaluate(report, None)
                .unwrap_or(0.0),
            peak_force: joints
                .into_iter()
                .map(|j| {
                    let v = Metric::PeakForce.evaluate(report, Some(&j)).unwrap_or(0.0);
                    (j, v)
                })
                .collect(),
            total_iterations: report.summary.total_iterations,
        }
    }
}

/// One value of the parameter and what came of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The parameter's value, SI.
    pub value: f64,
    /// The value as the user wrote its unit.
    pub label: String,
    /// The figures, or why the analysis has no solution.
    pub outcome: std::result::Result<CaseSummary, String>,
}

/// A finished sweep: one case per value, in the order of the values.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// What was varied.
    pub parameter: Parameter,
    /// Every joint, URDF order (the peak-force columns).
    pub joints: Vec<String>,
    /// Unit of the drive effort: `N·m`, `N`, or `N·m or N` for mixed drives.
    pub effort_unit: &'static str,
    /// One case per value, in order.
    pub cases: Vec<Case>,
}

impl Sweep {
    /// How many cases failed.
    pub fn failures(&self) -> usize {
        self.cases.iter().filter(|c| c.outcome.is_err()).count()
    }
}

/// The mechanism and scenario of one case.
fn modify(
    mechanism: &Mechanism,
    scenario: &Scenario,
    spec: &SweepSpec,
    value: &SweepValue,
) -> (Mechanism, Scenario) {
    let mut mech = mechanism.clone();
    let mut scen = scenario.clone();
    match spec.parameter {
        Parameter::Mu => {
            for j in &mut mech.joints {
                let chosen = spec
                    .joints
                    .as_ref()
                    .is_none_or(|list| list.contains(&j.name));
                if let (true, Some(f)) = (chosen, j.friction.as_mut()) {
                    f.mu = value.value;
                }
            }
        }
        Parameter::Speed => {
            if let Drive::Constant { speed, .. } = &mut scen.drive {
                *speed = Quantity {
                    value: value.value,
                    dim: value.dim,
                };
            }
        }
        Parameter::LoadScale => {
            let s = value.value;
            for load in &mut scen.loads {
                match load {
                    Load::Force { force, .. } => match force {
                        ForceValue::Constant(f) => *f *= s,
                        ForceValue::Table(t) => t.y.iter_mut().for_each(|y| *y *= s),
                    },
                    Load::Spring {
                        stiffness, damping, ..
                    } => {
                        *stiffness *= s;
                        *damping *= s;
                    }
                }
            }
        }
    }
    (mech, scen)
}

/// Refuses a sweep that cannot apply to this mechanism and scenario (exit 2).
fn validate(mechanism: &Mechanism, scenario: &Scenario, spec: &SweepSpec) -> Result<()> {
    if spec.values.is_empty() {
        return Err(Error::input("the sweep has no values"));
    }
    if spec.joints.is_some() && spec.parameter != Parameter::Mu {
        return Err(Error::input(
            "--joints chooses the joints whose μ a `mu` sweep changes; it does not apply to speed or load_scale",
        ));
    }
    match spec.parameter {
        Parameter::Mu => {
            let with: Vec<&str> = mechanism
                .joints
                .iter()
                .filter(|j| j.friction.is_some())
                .map(|j| j.name.as_str())
                .collect();
            match &spec.joints {
                None if with.is_empty() => {
                    return Err(Error::input(
                        "no joint of the mechanism has <tribo:friction>, so a `mu` sweep changes nothing; add the tag (with pin_radius for revolute joints) to the joints to sweep",
                    ))
                }
                None => {}
                Some(list) => {
                    for n in list {
                        match mechanism.joint_id(n) {
                            None => {
                                return Err(Error::input(format!(
                                    "--joints: unknown joint `{n}` (the mechanism has: {})",
                                    mechanism
                                        .joints
                                        .iter()
                                        .map(|j| j.name.as_str())
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                )))
                            }
                            Some(id) if mechanism.joints[id].friction.is_none() => {
                                return Err(Error::input(format!(
                                    "--joints: joint `{n}` has no <tribo:friction>, so its μ cannot be swept (the joints with one are: {}); add the tag to the URDF",
                                    if with.is_empty() { "none".to_string() } else { with.join(", ") }
                                )))
                            }
                            Some(_) => {}
                        }
                    }
                }
            }
        }
        Parameter::Speed => {
            let Drive::Constant { step, .. } = &scenario.drive else {
                return Err(Error::input(
                    "a `speed` sweep needs a constant-speed drive; this scenario prescribes a trajectory",
                ));
            };
            if let Some(v) = spec
                .values
                .iter()
                .find(|v| v.value.signum() != step.value.signum())
            {
                return Err(Error::input(format!(
                    "--param speed: {} has not the sign of the drive's step ({}); the samples follow the motion",
                    v.label, step.value
                )));
            }
        }
        Parameter::LoadScale => {
            if scenario.loads.is_empty() {
                return Err(Error::input(
                    "the scenario has no loads, so a `load_scale` sweep changes nothing",
                ));
            }
        }
    }
    Ok(())
}

/// Runs the sweep: every case in parallel on `jobs` threads (None = all cores), calling
/// `on_case` as each finishes. Bad input is an error; a case without a solution is a row.
pub fn run(
    mechanism: &Mechanism,
    scenario: &Scenario,
    spec: &SweepSpec,
    choice: ModelChoice,
    opts: &Options,
    jobs: Option<usize>,
    on_case: &(dyn Fn() + Sync),
) -> Result<Sweep> {
    validate(mechanism, scenario, spec)?;
    // The unmodified scene must build: its errors are input errors of the whole sweep.
    let base = Scene::new(mechanism.clone(), scenario, choice)?;
    let drives: Vec<JointKind> = base
        .schedule
        .joints
        .iter()
        .map(|&j| base.mechanism.joints[j].kind)
        .collect();
    let effort_unit = match (
        drives.contains(&JointKind::Prismatic),
        drives.iter().any(|&k| k != JointKind::Prismatic),
    ) {
        (true, false) => "N",
        (true, true) => "N·m or N",
        _ => "N·m",
    };
    let joints = mechanism.joints.iter().map(|j| j.name.clone()).collect();
    drop(base);
    let case = |value: &SweepValue| -> Result<Case> {
        let (mech, scen) = modify(mechanism, scenario, spec, value);
        let outcome = match Scene::new(mech, &scen, choice)
            .and_then(|scene| Analysis::new(&scene).run(opts))
        {
            Ok(report) => Ok(CaseSummary::of(&report)),
            Err(Error::NoSolution { message, .. }) => Err(message),
            Err(e) => return Err(e),
        };
        on_case();
        Ok(Case {
            value: value.value,
            label: value.label.clone(),
            outcome,
        })
    };
    let cases: Result<Vec<Case>> = match jobs {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| Error::Io(format!("cannot start {n} threads: {e}")))?
            .install(|| spec.values.par_iter().map(case).collect()),
        None => spec.values.par_iter().map(case).collect(),
    };
    Ok(Sweep {
        parameter: spec.parameter,
        joints,
        effort_unit,
        cases: cases?,
    })
}

impl Sweep {
    /// The JSON document (`tribo sweep --format json`): `{"schema": "tribo.sweep/1",
    /// "parameter", "units", "cases": [{"value", "label", "peak_drive_effort",
    /// "mean_friction_power", "peak_force": {joint: N}, "total_iterations", "error"}]}`; a failed
    /// case has only `value`, `label` and `error` (the reason), a successful one `error: null`.
    pub fn write_json(&self, out: &mut dyn Write) -> std::io::Result<()> {
        #[derive(Serialize)]
        struct Units {
            value: &'static str,
            peak_drive_effort: &'static str,
            mean_friction_power: &'static str,
            peak_force: &'static str,
        }
        #[derive(Serialize)]
        struct CaseDoc<'a> {
            value: f64,
            label: &'a str,
            #[serde(flatten)]
            figures: Option<&'a CaseSummary>,
            error: Option<&'a str>,
        }
        #[derive(Serialize)]
        struct Doc<'a> {
            schema: &'static str,
            parameter: Parameter,
            units: Units,
            cases: Vec<CaseDoc<'a>>,
        }
        let doc = Doc {
            schema: "tribo.sweep/1",
            parameter: self.parameter,
            units: Units {
                value: match self.parameter {
                    Parameter::Speed => "rad/s or m/s",
                    _ => "1",
                },
                peak_drive_effort: self.effort_unit,
                mean_friction_power: "W",
                peak_force: "N",
            },
            cases: self
                .cases
                .iter()
                .map(|c| CaseDoc {
                    value: c.value,
                    label: &c.label,
                    figures: c.outcome.as_ref().ok(),
                    error: c.outcome.as_ref().err().map(String::as_str),
                })
                .collect(),
        };
        serde_json::to_writer_pretty(&mut *out, &doc).map_err(std::io::Error::other)?;
        writeln!(out)
    }

    /// One row per case; `value` in SI, `label` as the user wrote the unit.
    pub fn write_csv(&self, out: &mut dyn Write) -> std::io::Result<()> {
        let unit = self.effort_unit.replace('·', "*");
        let mut head = vec![
            self.parameter.name().to_string(),
            "label".into(),
            format!("peak_drive_effort[{unit}]"),
            "mean_friction_power[W]".into(),
        ];
        head.extend(self.joints.iter().map(|j| format!("{j}.peak_force[N]")));
        head.push("total_iterations".into());
        head.push("error".into());
        writeln!(out, "{}", head.join(","))?;
        for c in &self.cases {
            let mut row = vec![format!("{:e}", c.value), c.label.clone()];
            match &c.outcome {
                Ok(s) => {
                    row.push(format!("{:e}", s.peak_drive_effort));
                    row.push(format!("{:e}", s.mean_friction_power));
                    row.extend(s.peak_force.0.iter().map(|(_, v)| format!("{v:e}")));
                    row.push(s.total_iterations.to_string());
                    row.push(String::new());
                }
                Err(why) => {
                    row.extend(std::iter::repeat_n(String::new(), 3 + self.joints.len()));
                    row.push(format!("\"{}\"", why.replace('"', "\"\"")));
                }
            }
            writeln!(out, "{}", row.join(","))?;
        }
        Ok(())
    }

    /// An aligned table for the terminal.
    pub fn write_table(&self, out: &mut dyn Write) -> std::io::Result<()> {
        let mut head = vec![
            self.parameter.name().to_string(),
            format!("peak |effort| [{}]", self.effort_unit),
            "mean friction loss [W]".into(),
        ];
        head.extend(self.joints.iter().map(|j| format!("max |F| {j} [N]")));
        head.push("iter".into());
        let mut rows = vec![head];
        let mut failures = Vec::new();
        for c in &self.cases {
            let mut r = vec![c.label.clone()];
            match &c.outcome {
                Ok(s) => {
                    r.push(format!("{:.3}", s.peak_drive_effort));
                    r.push(format!("{:.3}", s.mean_friction_power));
                    r.extend(s.peak_force.0.iter().map(|(_, v)| format!("{v:.2}")));
                    r.push(s.total_iterations.to_string());
                }
                Err(why) => {
                    r.push("failed (see below)".into());
                    r.extend(std::iter::repeat_n(String::new(), 2 + self.joints.len()));
                    failures.push(format!("{} = {}: {why}", self.parameter.name(), c.label));
                }
            }
            rows.push(r);
        }
        for line in crate::report::aligned_rows(&rows, 0) {
            writeln!(out, "{line}")?;
        }
        writeln!(
            out,
            "\n{} cases, {} failed",
            self.cases.len(),
            failures.len()
        )?;
        for f in failures {
            writeln!(out, "  {f}")?;
        }
        Ok(())
    }
}
