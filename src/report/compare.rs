//! Two reports compared sample by sample, for gating CI on a baseline (`tribo compare`).
//!
//! Steps are matched by their position in `steps` (their `index` must agree). Every numeric
//! result is compared: `time`, per drive `drive_position`, `drive_effort` and
//! `frictionless_drive_effort` (when both reports have it), per joint `force` and `moment` (three
//! components each), `friction`, `relative_velocity`, and `iterations` unless ignored. Not
//! compared: `residual` (a solver diagnostic whose size is noise), `solve_seconds`, `flags`,
//! warnings and the `--link-states` extension.
//!
//! A quantity of one drive or joint regresses when at some step
//! `abs(new − baseline) > atol + rtol · scale`, where `scale` is the largest absolute baseline value
//! of that quantity over the trajectory (for a vector, over its three components, so that a
//! component that is near zero is measured against the vector's size).
//!
//! ```
//! use tribo::report::compare::{compare, Tolerance};
//! # fn report() -> tribo::report::Report {
//! #     serde_json::from_str(r#"{"model":"planar","method":"newton","steps":[{"index":0,
//! #       "time":0.0,"drive_positions":{"j":0.0},"drive_efforts":{"j":1.0},
//! #       "frictionless_drive_efforts":{"j":0.5},"joints":{"j":{"force":[1.0,2.0,0.0],
//! #       "moment":[0.0,0.0,0.0],"friction":-0.1,"relative_velocity":3.0}},"iterations":2,
//! #       "residual":1e-13,"flags":[]}],"summary":{"samples":1,"total_iterations":2,
//! #       "solve_seconds":0.001,"warnings":[]}}"#).unwrap()
//! # }
//! let (baseline, mut new) = (report(), report());
//! let tol = Tolerance { rtol: 1e-6, atol: 0.0, iterations: true };
//! assert_eq!(compare(&baseline, &new, &tol).unwrap().regressions().count(), 0);
//! new.steps[0].joints.0[0].1.force[1] += 1e-3;
//! let c = compare(&baseline, &new, &tol).unwrap();
//! let worst = c.regressions().next().unwrap();
//! assert_eq!((worst.quantity.as_str(), worst.name.as_str()), ("force_y", "j"));
//! ```

use super::{Report, Step, SCHEMA};
use crate::error::{Error, Result, SourcePos};
use std::collections::BTreeSet;
use std::io::Write;
use std::path::Path;

/// How close is close enough.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative to the quantity's scale (its largest absolute baseline value).
    pub rtol: f64,
    /// Absolute, in the quantity's unit.
    pub atol: f64,
    /// Compare `iterations` too.
    pub iterations: bool,
}

/// The worst difference of one quantity of one drive or joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// `drive_effort`, `force_x`, `friction`, ... (with the component of the worst difference).
    pub quantity: String,
    /// The drive or joint; empty for `time` and `iterations`.
    pub name: String,
    /// The step of the worst difference.
    pub step: usize,
    /// The baseline's value at that step.
    pub baseline: f64,
    /// The new report's value at that step.
    pub new: f64,
    /// abs(new − baseline) at that step.
    pub difference: f64,
    /// atol + rtol · scale.
    pub allowed: f64,
    /// Largest absolute baseline value of the quantity over the trajectory.
    pub scale: f64,
}

impl Row {
    /// Is this difference beyond the tolerance?
    pub fn is_regression(&self) -> bool {
        self.difference > self.allowed
    }

    /// Difference over allowed difference (∞ when nothing was allowed and something differs).
    pub fn ratio(&self) -> f64 {
        if self.difference == 0.0 {
            0.0
        } else if self.allowed == 0.0 {
            f64::INFINITY
        } else {
            self.difference / self.allowed
        }
    }
}

/// The result of [`compare`]: one row per quantity and drive or joint, worst first.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Samples of each report.
    pub samples: usize,
    /// The tolerance it was compared with.
    pub tolerance: Tolerance,
    /// One row per quantity and drive or joint, the largest difference over allowance first.
    pub rows: Vec<Row>,
}

impl Comparison {
    /// The rows beyond tolerance.
    pub fn regressions(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.is_regression())
    }

    /// A short table: every regression, then the closest calls, at most `limit` rows in all
    /// (regressions are always shown).
    pub fn write_table(&self, out: &mut dyn Write, limit: usize) -> std::io::Result<()> {
        let regressions = self.regressions().count();
        let shown = regressions.max(limit.min(self.rows.len()));
        let mut table = vec![[
            "quantity".to_string(),
            "name".into(),
            "step".into(),
            "baseline".into(),
            "new".into(),
            "|diff|".into(),
            "allowed".into(),
            String::new(),
        ]];
        for r in &self.rows[..shown] {
            table.push([
                r.quantity.clone(),
                if r.name.is_empty() {
                    "-".into()
                } else {
                    r.name.clone()
                },
                r.step.to_string(),
                format!("{:.9e}", r.baseline),
                format!("{:.9e}", r.new),
                format!("{:.3e}", r.difference),
                format!("{:.3e}", r.allowed),
                if r.is_regression() {
                    "REGRESSION".into()
                } else {
                    "ok".into()
                },
            ]);
        }
        for line in super::table::aligned_rows(&table, 2) {
            writeln!(out, "{}", line.trim_end())?;
        }
        if shown < self.rows.len() {
            writeln!(
                out,
                "... {} more quantities, all within tolerance",
                self.rows.len() - shown
            )?;
        }
        let t = &self.tolerance;
        writeln!(
            out,
            "\n{} samples, {} quantities compared (rtol {:e}, atol {:e}, allowed = atol + rtol·max|baseline|{})",
            self.samples,
            self.rows.len(),
            t.rtol,
            t.atol,
            if t.iterations { "" } else { "; iterations ignored" }
        )?;
        if regressions == 0 {
            writeln!(out, "no regression")
        } else {
            writeln!(out, "{regressions} regression(s)")
        }
    }
}

/// The components of a quantity at one step (None when the step lacks it).
type Getter<'a> = Box<dyn Fn(&Step) -> Option<Vec<f64>> + 'a>;

/// One quantity of one drive or joint over the trajectory: per step, its components.
struct Channel<'a> {
    quantity: &'static str,
    components: &'static [&'static str],
    name: &'a str,
    get: Getter<'a>,
}

fn names<T>(o: &super::Ordered<T>) -> BTreeSet<&str> {
    o.0.iter().map(|(n, _)| n.as_str()).collect()
}

fn set_difference(what: &str, a: &BTreeSet<&str>, b: &BTreeSet<&str>) -> Result<(), String> {
    if a == b {
        return Ok(());
    }
    let only = |x: &BTreeSet<&str>, y: &BTreeSet<&str>| {
        let v: Vec<&str> = x.difference(y).copied().collect();
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    Err(format!(
        "the reports have different {what}: only in the baseline: {}; only in the new report: {}",
        only(a, b),
        only(b, a)
    ))
}

/// Compares `new` against `baseline`. Errors (different sample counts, joints or drives) say what
/// differs.
pub fn compare(baseline: &Report, new: &Report, tol: &Tolerance) -> Result<Comparison, String> {
    if baseline.steps.len() != new.steps.len() {
        return Err(format!(
            "the reports have different numbers of samples: {} in the baseline, {} in the new report",
            baseline.steps.len(),
            new.steps.len()
        ));
    }
    for (k, (a, b)) in baseline.steps.iter().zip(&new.steps).enumerate() {
        if a.index != b.index {
            return Err(format!(
                "step {k} has index {} in the baseline but {} in the new report",
                a.index, b.index
            ));
        }
        set_difference("joints", &names(&a.joints), &names(&b.joints))?;
        set_difference("drives", &names(&a.drive_efforts), &names(&b.drive_efforts))?;
    }
    let mut channels: Vec<Channel> = vec![Channel {
        quantity: "time",
        components: &[""],
        name: "",
        get: Box::new(|s| Some(vec![s.time])),
    }];
    if tol.iterations {
        channels.push(Channel {
            quantity: "iterations",
            components: &[""],
            name: "",
            get: Box::new(|s| Some(vec![s.iterations as f64])),
        });
    }
    if let Some(first) = baseline.steps.first() {
        let frictionless = baseline
            .steps
            .iter()
            .chain(&new.steps)
            .all(|s| !s.frictionless_drive_efforts.0.is_empty());
        for (d, _) in &first.drive_efforts.0 {
            let d = d.as_str();
            channels.push(Channel {
                quantity: "drive_position",
                components: &[""],
                name: d,
                get: Box::new(move |s| s.drive_positions.get(d).map(|v| vec![*v])),
            });
            channels.push(Channel {
                quantity: "drive_effort",
                components: &[""],
                name: d,
                get: Box::new(move |s| s.drive_efforts.get(d).map(|v| vec![*v])),
            });
            if frictionless {
                channels.push(Channel {
                    quantity: "frictionless_drive_effort",
                    components: &[""],
                    name: d,
                    get: Box::new(move |s| s.frictionless_drive_efforts.get(d).map(|v| vec![*v])),
                });
            }
        }
        for (j, _) in &first.joints.0 {
            let j = j.as_str();
            channels.push(Channel {
                quantity: "force",
                components: &["_x", "_y", "_z"],
                name: j,
                get: Box::new(move |s| s.joints.get(j).map(|r| r.force.to_vec())),
            });
            channels.push(Channel {
                quantity: "moment",
                components: &["_x", "_y", "_z"],
                name: j,
                get: Box::new(move |s| s.joints.get(j).map(|r| r.moment.to_vec())),
            });
            channels.push(Channel {
                quantity: "friction",
                components: &[""],
                name: j,
                get: Box::new(move |s| s.joints.get(j).map(|r| vec![r.friction])),
            });
            channels.push(Channel {
                quantity: "relative_velocity",
                components: &[""],
                name: j,
                get: Box::new(move |s| s.joints.get(j).map(|r| vec![r.relative_velocity])),
            });
        }
    }
    let mut rows = Vec::with_capacity(channels.len());
    for c in &channels {
        let values: Vec<(Vec<f64>, Vec<f64>)> = baseline
            .steps
            .iter()
            .zip(&new.steps)
            .map(|(a, b)| {
                let missing = || {
                    format!(
                        "step {}: `{}` of `{}` is missing in one report",
                        a.index, c.quantity, c.name
                    )
                };
                Ok((
                    (c.get)(a).ok_or_else(missing)?,
                    (c.get)(b).ok_or_else(missing)?,
                ))
            })
            .collect::<Result<_, String>>()?;
        let scale = values
            .iter()
            .flat_map(|(a, _)| a.iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let allowed = tol.atol + tol.rtol * scale;
        let mut worst = (0usize, 0usize, -1.0f64);
        for (k, (a, b)) in values.iter().enumerate() {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                let d = (x - y).abs();
                if d > worst.2 {
                    worst = (k, i, d);
                }
            }
        }
        let (k, i, d) = worst;
        if d < 0.0 {
            continue;
        }
        rows.push(Row {
            // The component only where something differs.
            quantity: if d > 0.0 {
                format!("{}{}", c.quantity, c.components[i])
            } else {
                c.quantity.to_string()
            },
            name: c.name.to_string(),
            step: baseline.steps[k].index,
            baseline: values[k].0[i],
            new: values[k].1[i],
            difference: d,
            allowed,
            scale,
        });
    }
    rows.sort_by(|a, b| b.ratio().total_cmp(&a.ratio()));
    Ok(Comparison {
        samples: baseline.steps.len(),
        tolerance: *tol,
        rows,
    })
}

/// Reads a report written by `tribo analyse --format json`. Errors are input errors at the place
/// in the file where the JSON or the report's structure is wrong.
pub fn read_report(path: &Path) -> Result<Report> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(format!("cannot read the report {}: {e}", path.display())))?;
    let at = |e: &serde_json::Error, what: &str| {
        let full = e.to_string();
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        let message = full.strip_suffix(&suffix).unwrap_or(&full);
        Error::input_at(
            SourcePos::new(path, e.line().max(1) as u32, e.column().max(1) as u32),
            format!("{what}: {message}"),
        )
    };
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| at(&e, "invalid JSON"))?;
    match value.get("schema").and_then(|s| s.as_str()) {
        Some(SCHEMA) => {}
        Some(other) => {
            return Err(Error::input(format!(
                "{}: the report's schema is \"{other}\", but this version of tribo reads \"{SCHEMA}\"",
                path.display()
            )))
        }
        None => {
            return Err(Error::input(format!(
                "{}: not a tribo report (no \"schema\": \"{SCHEMA}\"); write one with `tribo analyse ... --format json`",
                path.display()
            )))
        }
    }
    serde_json::from_str(&text).map_err(|e| at(&e, "not a valid tribo report"))
}
