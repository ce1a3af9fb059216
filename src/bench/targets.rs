//! The performance targets of the project (issue 4), measured in one run: each with what was
//! measured, the target, and whether it is met.

use super::generate::inline_engine;
use super::paper::{with_friction, FrictionCase};
use super::timing::{alternate, median, time_alternating, timed_run};
use crate::analysis::{Analysis, Options};
use crate::error::Result;
use crate::model::Mechanism;
use crate::scenario::Scenario;
use crate::scene::{ModelChoice, Scene};
use serde::Serialize;

/// One performance target with what was measured.
#[derive(Debug, Clone, Serialize)]
pub struct Target {
    /// What is measured.
    pub name: String,
    /// The measured value, in `unit`.
    pub measured: f64,
    /// The bound; `at_most` says which side is good.
    pub target: f64,
    /// `true`: the target is an upper bound; `false`: a lower bound.
    pub at_most: bool,
    /// Whether the measured value is on the good side of the bound.
    pub met: bool,
    /// Unit of `measured` and `target`.
    pub unit: String,
}

fn target(name: &str, measured: f64, bound: f64, unit: &str) -> Target {
    Target {
        name: name.into(),
        measured,
        target: bound,
        at_most: true,
        met: measured <= bound,
        unit: unit.into(),
    }
}

/// Measures the targets on the shipped slider-crank (`mech`, `scenario`) and the generated engine
/// (`engine_sizes` = (small, large), normally (10, 1000)).
pub fn measure(
    mech: &Mechanism,
    scenario: &Scenario,
    engine_sizes: (usize, usize),
    min_seconds: f64,
) -> Result<Vec<Target>> {
    let mut out = Vec::new();
    let opts = Options::default();
    let scene = Scene::new(
        with_friction(mech, FrictionCase::Both, 0.3),
        scenario,
        ModelChoice::Auto,
    )?;
    // The repeated measurement and the report's own clock, in alternation: `solve_seconds` of
    // whole `Analysis::run`s (which build the report rows between the samples) a sample.
    let mut iterations = 0;
    let mut repeated = || {
        let (seconds, n) = timed_run(&scene, &opts, false)?;
        iterations = n;
        Ok(seconds)
    };
    let samples = scene.schedule.samples.len().max(1) as f64;
    let mut reported = || Ok(Analysis::new(&scene).run(&opts)?.summary.solve_seconds / samples);
    let times = alternate(&mut [&mut repeated, &mut reported], min_seconds)?;
    let (per_sample, report_per_sample) = (median(&times[0]), median(&times[1]));
    out.push(target(
        "newton iterations per sample, slider-crank, mu 0.3, relative 1e-10",
        iterations as f64 / samples,
        1.5,
        "iterations",
    ));
    let mut counts = Vec::new();
    for k in 1..=10 {
        let s = Scene::new(
            with_friction(mech, FrictionCase::Both, 0.05 * k as f64),
            scenario,
            ModelChoice::Auto,
        )?;
        counts.push(Analysis::new(&s).run(&opts)?.summary.total_iterations as f64);
    }
    let (lo, hi) = counts
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &c| (a.min(c), b.max(c)));
    out.push(target(
        "newton iterations max/min over mu 0.05 ... 0.5",
        hi / lo.max(1.0),
        1.25,
        "ratio",
    ));
    out.push(target(
        "per-sample solve, slider-crank with friction, kinematics included",
        per_sample * 1e6,
        2.0,
        "µs",
    ));
    // The two engines in alternation, so that the ratio is not skewed by when each was timed; for
    // ten times as long as the rest, since a run of the large one takes about as long as the
    // rest's whole time (0.18 s at N = 1000): over 0.2 s its median was that of three runs, and
    // the ratio swung by ±20 % from one `tribo bench` to the next.
    let (small, large) = (
        inline_engine(engine_sizes.0, 0.1).scene()?,
        inline_engine(engine_sizes.1, 0.1).scene()?,
    );
    let engines = time_alternating(&[&small, &large], &opts, 10.0 * min_seconds)?;
    out.push(target(
        &format!(
            "inline engine t(N = {}) / t(N = {}) per sample",
            engine_sizes.1, engine_sizes.0
        ),
        engines[1].seconds_per_sample / engines[0].seconds_per_sample,
        120.0,
        "ratio",
    ));
    // The report's own clock against the repeated measurement (a ratio near 1 within noise).
    let ratio = report_per_sample / per_sample;
    out.push(Target {
        name: "summary.solve_seconds / median measured time".into(),
        measured: ratio,
        target: 1.5,
        at_most: true,
        met: (1.0 / 1.5..=1.5).contains(&ratio),
        unit: "ratio".into(),
    });
    Ok(out)
}
