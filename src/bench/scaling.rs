//! Cost per sample against size for the generated mechanisms.

use super::generate::{four_bar_chain, inline_engine, Generated};
use super::timing::time_analysis;
use crate::analysis::Options;
use crate::error::Result;
use serde::Serialize;

/// The cost per sample of one generated mechanism at one size.
#[derive(Debug, Clone, Serialize)]
pub struct ScalingRow {
    /// `inline_engine` or `four_bar_chain`.
    pub mechanism: String,
    /// Its size N: cylinders or loops.
    pub n: usize,
    /// Velocity coordinates (3 per moving body).
    pub coordinates: usize,
    /// Median time per sample, s.
    pub seconds_per_sample: f64,
    /// Friction iterations per sample, on average.
    pub iterations_per_sample: f64,
}

/// A generator of a mechanism of size N with friction μ.
type Maker = fn(usize, f64) -> Generated;

/// Times the engine and the loop chain at each size.
pub fn sweep(sizes: &[usize], min_seconds: f64) -> Result<Vec<ScalingRow>> {
    let mut rows = Vec::new();
    let makers: [(&str, Maker); 2] = [
        ("inline_engine", inline_engine),
        ("four_bar_chain", four_bar_chain),
    ];
    for (name, make) in makers {
        for &n in sizes {
            let scene = make(n, 0.1).scene()?;
            let t = time_analysis(&scene, &Options::default(), min_seconds)?;
            rows.push(ScalingRow {
                mechanism: name.into(),
                n,
                coordinates: scene.model.nv(),
                seconds_per_sample: t.seconds_per_sample,
                iterations_per_sample: t.total_iterations as f64 / t.samples as f64,
            });
        }
    }
    Ok(rows)
}
