//! Cost per sample against size for the generated mechanisms.

use super::generate::{four_bar_chain, inline_engine, serial_chain, Generated};
use super::timing::{time_analysis, time_general};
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
    /// Velocity coordinates (3 per moving body planar, 6 spatial).
    pub coordinates: usize,
    /// Median time per sample, s.
    pub seconds_per_sample: f64,
    /// Friction iterations per sample, on average.
    pub iterations_per_sample: f64,
}

/// A generator of a mechanism of size N with friction μ.
type Maker = fn(usize, f64) -> Generated;

/// Times the engine, the loop chain and the serial chain at each size; the serial chain (a fully
/// driven tree) on its fast path and, as `serial_chain_general`, on the general path.
pub fn sweep(sizes: &[usize], min_seconds: f64) -> Result<Vec<ScalingRow>> {
    let mut rows = Vec::new();
    let makers: [(&str, Maker, bool); 4] = [
        ("inline_engine", inline_engine, false),
        ("four_bar_chain", four_bar_chain, false),
        ("serial_chain", serial_chain, false),
        ("serial_chain_general", serial_chain, true),
    ];
    for (name, make, general) in makers {
        for &n in sizes {
            let scene = make(n, 0.1).scene()?;
            let t = if general {
                time_general(&scene, &Options::default(), min_seconds)?
            } else {
                time_analysis(&scene, &Options::default(), min_seconds)?
            };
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
