//! Timing an analysis: repeated runs of one scene, the median time per sample.

use crate::analysis::{Analysis, Options};
use crate::error::Result;
use crate::scene::Scene;
use std::time::Instant;

/// What a timed analysis measured.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Timing {
    /// Samples of the trajectory.
    pub samples: usize,
    /// Repetitions of the whole trajectory.
    pub runs: usize,
    /// Median over the runs of (analysis time / samples), seconds.
    pub seconds_per_sample: f64,
    /// Friction iterations of one run (all runs do the same work).
    pub total_iterations: usize,
}

/// Analyses `scene` repeatedly for at least `min_seconds` (and at least 3 runs) and reports the
/// median time per sample: the samples solved one after the other in a fresh workspace, as
/// `tribo analyse` does, timed around the whole loop (the report rows are not built).
pub fn time_analysis(scene: &Scene, opts: &Options, min_seconds: f64) -> Result<Timing> {
    time_with(scene, opts, min_seconds, false)
}

/// As [`time_analysis`], on the general path even for a fully driven tree (dense or sparse LU of
/// the whole system and the friction solve of `opts.method`): what the tree's fast path saves.
pub fn time_general(scene: &Scene, opts: &Options, min_seconds: f64) -> Result<Timing> {
    time_with(scene, opts, min_seconds, true)
}

fn time_with(scene: &Scene, opts: &Options, min_seconds: f64, general: bool) -> Result<Timing> {
    let mut times = Vec::new();
    let started = Instant::now();
    let mut total_iterations = 0;
    let samples = scene.schedule.samples.len().max(1);
    while times.len() < 3 || started.elapsed().as_secs_f64() < min_seconds {
        let mut analysis = Analysis::new(scene);
        if general {
            analysis.kin.without_tree();
        }
        let t = Instant::now();
        let mut iterations = 0;
        let mut r = crate::analysis::SampleResult::empty();
        for k in 0..scene.schedule.samples.len() {
            analysis.sample_into(k, opts, &mut r)?;
            iterations += r.iterations;
        }
        times.push(t.elapsed().as_secs_f64() / samples as f64);
        total_iterations = iterations;
        if times.len() >= 100_000 {
            break;
        }
    }
    times.sort_by(f64::total_cmp);
    Ok(Timing {
        samples,
        runs: times.len(),
        seconds_per_sample: times[times.len() / 2],
        total_iterations,
    })
}
