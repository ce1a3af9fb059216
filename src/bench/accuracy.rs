//! Run time against error: each method at a range of tolerances, its error against a reference
//! solved by Newton to 1e-14, and its time per sample.

use super::timing::time_analysis;
use crate::analysis::{Analysis, Options};
use crate::error::Result;
use crate::report::Report;
use crate::scene::Scene;
use crate::solve::{Criterion, Method};
use serde::Serialize;

/// Relative tolerances swept.
pub const TOLERANCES: [f64; 6] = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12];

/// One method at one tolerance: its error against the reference and its cost.
#[derive(Debug, Clone, Serialize)]
pub struct AccuracyRow {
    /// `--method` name.
    pub method: String,
    /// The relative tolerance it was solved to.
    pub tolerance: f64,
    /// Largest difference from the reference over all samples of the drive efforts and reaction
    /// force components, each relative to the largest magnitude of that quantity.
    pub error: f64,
    /// Median time per sample, s.
    pub seconds_per_sample: f64,
    /// Friction iterations over the whole trajectory.
    pub total_iterations: usize,
}

/// Largest relative difference between two reports of the same scene.
pub fn report_error(a: &Report, reference: &Report) -> f64 {
    let mut worst: f64 = 0.0;
    let mut check = |get: &dyn Fn(&crate::report::Step) -> Vec<f64>| {
        let scale = reference
            .steps
            .iter()
            .flat_map(get)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        if scale > 0.0 {
            for (s, r) in a.steps.iter().zip(&reference.steps) {
                for (x, y) in get(s).iter().zip(get(r)) {
                    worst = worst.max((x - y).abs() / scale);
                }
            }
        }
    };
    check(&|s| s.drive_efforts.0.iter().map(|(_, v)| *v).collect());
    for (name, _) in &reference.steps[0].joints.0 {
        check(&|s| {
            s.joints
                .get(name)
                .map(|j| j.force.to_vec())
                .unwrap_or_default()
        });
    }
    worst
}

/// Every method at every tolerance of [`TOLERANCES`] on `scene`, each timed for at least
/// `min_seconds`, against a Newton reference at a relative 1e-14.
pub fn sweep(scene: &Scene, min_seconds: f64) -> Result<Vec<AccuracyRow>> {
    let reference = Analysis::new(scene).run(&Options {
        method: Method::Newton,
        criterion: Criterion::Relative(1e-14),
        link_states: false,
    })?;
    let mut rows = Vec::new();
    for method in [Method::FixedPoint, Method::Paper, Method::Newton] {
        for tol in TOLERANCES {
            let opts = Options {
                method,
                criterion: Criterion::Relative(tol),
                link_states: false,
            };
            let report = Analysis::new(scene).run(&opts)?;
            let t = time_analysis(scene, &opts, min_seconds)?;
            rows.push(AccuracyRow {
                method: method.name().into(),
                tolerance: tol,
                error: report_error(&report, &reference),
                seconds_per_sample: t.seconds_per_sample,
                total_iterations: t.total_iterations,
            });
        }
    }
    Ok(rows)
}
