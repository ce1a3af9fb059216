//! # tribo
//!
//! Joint reaction forces and drive efforts with Coulomb friction in the joints, along a prescribed
//! motion of a mechanism read from URDF.
//!
//! The data flow: URDF text → [`model::Mechanism`] (immutable) → with a [`scenario::Scenario`], a
//! [`scene::Scene`] (the constraint model and everything the samples share) → per sample, in a
//! reusable workspace: kinematics (position, velocity, acceleration) → dynamics with friction solved
//! by the chosen [`solve::Method`] → a report row.

pub mod analysis;
pub mod bench;
pub mod cli;
pub mod constraints;
pub mod critical;
pub mod error;
pub mod friction;
pub mod geometry;
pub mod kinematics;
pub mod linalg;
pub mod model;
pub mod report;
pub mod scenario;
pub mod scene;
pub mod solve;
pub mod sweep;
pub mod units;
pub mod urdf;

pub use error::{Error, Result, SourcePos};
