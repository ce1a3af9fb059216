//! Measurements behind `tribo bench`: the paper's Tables 2 and 3, run time against error, and the
//! cost per sample of large generated mechanisms.
//!
//! Every figure is measured in this process, in one run, on one core: a scene is built once and
//! analysed repeatedly; the time per sample is the median over repetitions of the analysis time
//! divided by the number of samples.

pub mod accuracy;
pub mod generate;
pub mod paper;
pub mod scaling;
pub mod targets;
pub mod timing;

pub use timing::{time_analysis, time_general, Timing};
