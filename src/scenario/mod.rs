//! The scenario (contract §2): what moves, how fast, under which loads.
//!
//! [`Scenario`] is the validated, SI-unit form of the JSON file; the reader lives in [`read`].
//! Names of joints and links are kept as strings with their positions here; they are resolved
//! against the mechanism when the scene is built, so the error can point at the scenario file.

pub mod read;

use crate::error::SourcePos;
use crate::units::Quantity;
use nalgebra::{Unit, Vector3};
use std::path::PathBuf;

/// Most samples a constant-speed drive may ask for: ten million samples are hours of analysis
/// and gigabytes of report, and a larger count is a typo (refused before anything is allocated).
pub const MAX_STEPS: usize = 10_000_000;

/// A name with the position where the scenario wrote it.
#[derive(Debug, Clone, PartialEq)]
pub struct Named {
    pub name: String,
    pub pos: Option<SourcePos>,
}

#[derive(Debug, Clone)]
pub struct Scenario {
    /// World-frame gravity, m/s². Default `[0, 0, -9.80665]`.
    pub gravity: Vector3<f64>,
    pub drive: Drive,
    pub loads: Vec<Load>,
    /// The scenario file (None when built from flags only).
    pub source: Option<PathBuf>,
}

/// Positions of a constant-speed drive's values in the scenario file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ValuePositions {
    /// Of `drive.speed`.
    pub speed: Option<SourcePos>,
    /// Of `drive.start` (None when the scenario leaves it at 0).
    pub start: Option<SourcePos>,
    /// Of `drive.step`.
    pub step: Option<SourcePos>,
}

/// What prescribes the motion.
#[derive(Debug, Clone)]
pub enum Drive {
    /// One joint at constant speed; sample k at position `start + k·step`, time `k·step/speed`.
    Constant {
        joint: Named,
        /// rad/s (revolute) or m/s (prismatic), SI; may be negative. The dimension its unit implied
        /// is checked against the joint's kind when the scene is built.
        speed: Quantity,
        /// Position of the first sample (rad or m). Default 0.
        start: Quantity,
        /// Position increment between samples (rad or m), same sign as `speed` (checked by the reader).
        step: Quantity,
        steps: usize,
        /// Position of the `drive` object, for messages about it.
        pos: Option<SourcePos>,
        /// Where the scenario wrote `speed`, `start` and `step` (None for values from flags or
        /// defaults), for messages about one of them.
        value_pos: ValuePositions,
    },
    /// Tabulated joint positions against time.
    Trajectory(Trajectory),
}

/// A CSV trajectory: `time,J1,J2,…` with optional `J.vel`, `J.acc` columns.
#[derive(Debug, Clone)]
pub struct Trajectory {
    pub file: PathBuf,
    /// Sample times, s, strictly increasing.
    pub time: Vec<f64>,
    pub columns: Vec<TrajectoryColumn>,
    /// Position of the `trajectory` object in the scenario, for messages about it (None when not
    /// read from a scenario file).
    pub pos: Option<SourcePos>,
}

#[derive(Debug, Clone)]
pub struct TrajectoryColumn {
    pub joint: Named,
    pub position: Vec<f64>,
    pub velocity: Option<Vec<f64>>,
    pub acceleration: Option<Vec<f64>>,
}

#[derive(Debug, Clone)]
pub enum Load {
    /// A force on a link, world frame, at a point given in the link frame.
    Force {
        link: Named,
        point: Vector3<f64>,
        force: ForceValue,
    },
    /// A linear spring-damper between two points; force = k·(l − l0) + c·l̇ along the line, pulling
    /// the points together when positive.
    Spring {
        a: Attach,
        b: Attach,
        stiffness: f64,
        rest_length: f64,
        damping: f64,
    },
}

/// A point on a link (`link` = "world" for a fixed point), in that link's frame.
#[derive(Debug, Clone)]
pub struct Attach {
    pub link: Named,
    pub point: Vector3<f64>,
}

#[derive(Debug, Clone)]
pub enum ForceValue {
    /// A constant world-frame force, N.
    Constant(Vector3<f64>),
    /// A tabulated magnitude (N, after `scale`) along a fixed world-frame direction.
    Table(ForceTable),
}

/// The abscissa of a tabulated load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableAxis {
    /// The drive joint's position (rad or m); periodic over `period` when set.
    DriveAngle,
    /// Time since the first sample, s.
    Time,
}

#[derive(Debug, Clone)]
pub struct ForceTable {
    pub direction: Unit<Vector3<f64>>,
    pub axis: TableAxis,
    /// Abscissae in SI (rad, m or s), strictly increasing.
    pub x: Vec<f64>,
    /// Magnitudes in N (already multiplied by the scenario's `scale`).
    pub y: Vec<f64>,
    /// Period of the abscissa (2π for a table over one revolution); None = clamp at the ends.
    pub period: Option<f64>,
}

impl ForceTable {
    /// Linear interpolation at `x`, periodic or clamped.
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.x.len();
        if n == 1 {
            return self.y[0];
        }
        let x = match self.period {
            Some(p) => {
                let x0 = self.x[0];
                x0 + (x - x0).rem_euclid(p)
            }
            None => x.clamp(self.x[0], self.x[n - 1]),
        };
        // Past the last abscissa in a periodic table: interpolate towards the first point + period.
        if x >= self.x[n - 1] {
            return match self.period {
                Some(p) => {
                    let (xa, ya) = (self.x[n - 1], self.y[n - 1]);
                    let (xb, yb) = (self.x[0] + p, self.y[0]);
                    if xb > xa {
                        ya + (yb - ya) * (x - xa) / (xb - xa)
                    } else {
                        ya
                    }
                }
                None => self.y[n - 1],
            };
        }
        let k = self.x.partition_point(|&xi| xi <= x).saturating_sub(1);
        let (xa, xb, ya, yb) = (self.x[k], self.x[k + 1], self.y[k], self.y[k + 1]);
        ya + (yb - ya) * (x - xa) / (xb - xa)
    }
}
