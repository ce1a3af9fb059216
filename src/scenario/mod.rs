//! The scenario (contract §2): what moves, how fast, under which loads.
//!
//! [`Scenario`] is the validated, SI-unit form of the JSON file; the reader lives in [`read`].
//! Names of joints and links are kept as strings with their positions here; they are resolved
//! against the mechanism when the scene is built, so the error can point at the scenario file.

pub mod read;

use crate::error::SourcePos;
use crate::units::{Dim, Quantity};
use nalgebra::{Unit, Vector3};
use std::path::PathBuf;

/// Most samples a constant-speed drive may ask for: ten million samples are hours of analysis
/// and gigabytes of report, and a larger count is a typo (refused before anything is allocated).
pub const MAX_STEPS: usize = 10_000_000;

/// A name with the position where the scenario wrote it.
#[derive(Debug, Clone, PartialEq)]
pub struct Named {
    /// The name as written.
    pub name: String,
    /// Where the scenario wrote it (None when it came from a command-line flag).
    pub pos: Option<SourcePos>,
}

/// A validated scenario (contract §2) in SI units: gravity, the drive and the loads.
/// Read it with [`read::read_scenario`]; build a [`crate::scene::Scene`] from it and a mechanism.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// World-frame gravity, m/s². Default `[0, 0, -9.80665]`.
    pub gravity: Vector3<f64>,
    /// What prescribes the motion of the driven joints.
    pub drive: Drive,
    /// External loads and spring-dampers, in file order.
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
        /// The driven joint (revolute, continuous or prismatic).
        joint: Named,
        /// rad/s (revolute) or m/s (prismatic), SI; may be negative. The dimension its unit implied
        /// is checked against the joint's kind when the scene is built.
        speed: Quantity,
        /// Position of the first sample (rad or m). Default 0.
        start: Quantity,
        /// Position increment between samples (rad or m), same sign as `speed` (checked by the reader).
        step: Quantity,
        /// The number of samples.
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
    /// The CSV file, resolved relative to the scenario file.
    pub file: PathBuf,
    /// Sample times, s, strictly increasing.
    pub time: Vec<f64>,
    /// One column group per driven joint.
    pub columns: Vec<TrajectoryColumn>,
    /// Position of the `trajectory` object in the scenario, for messages about it (None when not
    /// read from a scenario file).
    pub pos: Option<SourcePos>,
}

/// The columns of one driven joint in a trajectory CSV.
#[derive(Debug, Clone)]
pub struct TrajectoryColumn {
    /// The joint, from the column header.
    pub joint: Named,
    /// Positions at the sample times, rad or m.
    pub position: Vec<f64>,
    /// `J.vel` if given, rad/s or m/s; otherwise the scene differentiates the positions.
    pub velocity: Option<Vec<f64>>,
    /// `J.acc` if given, rad/s² or m/s²; otherwise the scene differentiates the velocities.
    pub acceleration: Option<Vec<f64>>,
}

/// An entry of the scenario's `loads` array.
#[derive(Debug, Clone)]
pub enum Load {
    /// A force on a link, world frame, at a point given in the link frame.
    Force {
        /// The loaded link.
        link: Named,
        /// Point of application in the link's frame, m.
        point: Vector3<f64>,
        /// The force, N, world frame.
        force: ForceValue,
    },
    /// A linear spring-damper between two points; force = k·(l − l0) + c·l̇ along the line, pulling
    /// the points together when positive.
    Spring {
        /// One end.
        a: Attach,
        /// The other end.
        b: Attach,
        /// k, N/m.
        stiffness: f64,
        /// l0, m.
        rest_length: f64,
        /// c, N·s/m.
        damping: f64,
    },
}

/// A point on a link (`link` = "world" for a fixed point), in that link's frame.
#[derive(Debug, Clone)]
pub struct Attach {
    /// The link, or `world`.
    pub link: Named,
    /// The point, m, in that link's frame.
    pub point: Vector3<f64>,
}

/// The force of a [`Load::Force`]: constant, or a tabulated magnitude along a fixed direction.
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

/// A load magnitude tabulated against the drive's position or time (see the README).
#[derive(Debug, Clone)]
pub struct ForceTable {
    /// World-frame direction of the force.
    pub direction: Unit<Vector3<f64>>,
    /// What the abscissa is.
    pub axis: TableAxis,
    /// Abscissae in SI (rad, m or s), strictly increasing.
    pub x: Vec<f64>,
    /// Magnitudes in N (already multiplied by the scenario's `scale`).
    pub y: Vec<f64>,
    /// Period of the abscissa (2π for a table over one revolution); None = clamp at the ends.
    pub period: Option<f64>,
    /// The dimension of the `unit` as written, and where (None: no `unit`, so rad for an angle
    /// table and s for a time table). An angle table's abscissa is the drive's position, so the
    /// scene checks this against the driven joint: a length for a prismatic drive, an angle
    /// otherwise.
    pub unit: Option<(Dim, Option<SourcePos>)>,
    /// Where `against` was written, for messages about the abscissa (None when not read from a
    /// scenario file).
    pub against_pos: Option<SourcePos>,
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
                // Within the first period the remainder is the difference itself, exactly (fmod
                // is exact, and costs a hundred instructions a sample): skip it there.
                let d = x - x0;
                x0 + if (0.0..p).contains(&d) {
                    d
                } else {
                    d.rem_euclid(p)
                }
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
