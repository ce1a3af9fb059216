//! # tribo
//!
//! Joint reaction forces and drive efforts with Coulomb friction in the joints, along a prescribed
//! motion of a mechanism read from URDF.
//!
//! The method is that of *A new solution for mechanisms including Coulomb friction* (the paper in
//! `../shared/papers/`): absolute coordinates q with Lagrange multipliers λ for the constraints,
//! the friction circle in revolute joints and μ·abs(Fₙ) in sliders. With every degree of freedom
//! driven, the kinematics give q, q̇ and q̈ without dynamics, and the dynamics reduce to
//! φ_qᵀλ = Qᵉ + Q* − M q̈ + friction(λ) for λ alone, solved per sample by the conventional
//! fixed point (paper eq. 14), the paper's method (eq. 15) or Newton.
//!
//! The command line (`tribo analyse`, `check`, `compare`, `sweep`, …) is a thin layer over this
//! library; the contract it keeps (tags, scenario file, exit codes, JSON report) is
//! `../shared/spec/interface.md`.
//!
//! ## Architecture
//!
//! The data flow, one module per stage:
//!
//! 1. [`urdf`]: URDF text with the `tribo:` extension tags → [`model::Mechanism`], checked, with
//!    every error at `file:line:col` ([`urdf::read_urdf`]). Friction parameters a tag leaves out
//!    come from collision geometry (with [`geometry`] for meshes).
//! 2. [`model`]: the immutable mechanism: [`model::Link`]s, tree and loop [`model::Joint`]s,
//!    [`model::FrictionSpec`]s. It knows nothing of coordinates.
//! 3. [`scenario`]: the scenario file in SI units ([`units`]): what is driven, how fast, gravity
//!    and loads ([`scenario::read::read_scenario`]).
//! 4. [`scene`]: mechanism + scenario → [`scene::Scene`], everything the samples share: the
//!    constraint model, the drive [`scene::Schedule`], the resolved loads, each joint's friction
//!    law ([`friction::LoadLaw`]) and the warnings ([`scene::Scene::new`]).
//! 5. [`constraints`]: the joint equations φ(q, t) = 0 behind the [`constraints::Model`] trait,
//!    planar ([`constraints::planar`], (x, y, φ) per body) or spatial ([`constraints::spatial`],
//!    position and quaternion per body), with a sparse [`constraints::Jacobian`] φ_q.
//! 6. [`kinematics`]: per sample, assembly by Newton on φ(q, t) = 0, then velocities (paper eq. 3)
//!    and accelerations (eq. 4); a QR [`kinematics::Reduction`] where constraints are redundant.
//!    The linear algebra is in [`linalg`] (dense LU for small models, faer's sparse LU beyond).
//! 7. [`solve`]: per sample, the multipliers λ with friction by the chosen [`solve::Method`].
//! 8. [`analysis`]: the per-scene workspace [`analysis::Analysis`] that runs every sample (with
//!    warm starts) and turns λ into reactions, friction and drive efforts.
//! 9. [`report`]: the [`report::Report`] (contract §4) and its renderings: JSON
//!    ([`report::Report::to_json`]), CSV, a table, SVG plots ([`report::plot`]), comparison with a
//!    baseline ([`report::compare`]), figures of merit ([`report::metrics`]) and JSON Schemas.
//!
//! Around the pipeline: [`sweep`] (one analysis per parameter value, on all cores), [`critical`]
//! (the friction coefficient at which each joint locks), [`bench`](mod@bench) (the paper's tables
//! and the performance figures of `tribo bench`), [`cli`] (the command line) and [`error`] (errors
//! with the contract's exit codes).
//!
//! ## Conventions
//!
//! SI units everywhere (m, kg, s, N, N·m, rad), as in URDF. Vectors of the report are in the world
//! frame. A joint's reaction is the force and moment the parent link exerts on the child link at
//! the joint frame's origin, friction and drive effort excluded; its `friction` is the torque
//! (revolute) or force (prismatic) on the child about/along the joint axis, and
//! `relative_velocity` the child's relative to the parent's about/along that axis, so that Coulomb
//! friction has `friction · relative_velocity ≤ 0`. A drive effort is what the actuator applies
//! on the child about/along its axis, friction included.
//!
//! ## Example
//!
//! The shipped slider-crank of the paper, from URDF to the JSON report:
//!
//! ```
//! use std::path::Path;
//! use tribo::analysis::{Analysis, Options};
//! use tribo::scene::{ModelChoice, Scene};
//!
//! let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
//! // URDF → mechanism: three tree joints and the loop joint `piston_pin`.
//! let mechanism = tribo::urdf::read_urdf(&robots.join("slider_crank.urdf"))?;
//! assert_eq!(mechanism.joints.len(), 4);
//! // The scenario: the crank at 2000 rpm in 5° steps over one revolution, gas pressure on
//! // the piston.
//! let scenario = tribo::scenario::read::read_scenario(&robots.join("slider_crank.json"))?;
//! // Mechanism + scenario → scene (a planar model here: every revolute axis is along z).
//! let scene = Scene::new(mechanism, &scenario, ModelChoice::Auto)?;
//! // Kinematics and the friction solve at every sample (Newton by default).
//! let report = Analysis::new(&scene).run(&Options::default())?;
//! assert_eq!((report.model.as_str(), report.steps.len()), ("planar", 72));
//! for step in &report.steps {
//!     for (name, joint) in &step.joints.0 {
//!         assert!(joint.friction * joint.relative_velocity <= 0.0, "{name} feeds power in");
//!     }
//! }
//! // Friction costs work: over the revolution the mean crank torque is larger with it.
//! let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
//! let with = mean(report.steps.iter().map(|s| s.drive_efforts.0[0].1).collect());
//! let free = |s: &tribo::report::Step| s.frictionless_drive_efforts.0[0].1;
//! let without = mean(report.steps.iter().map(free).collect());
//! assert!(with > without, "{with} N·m vs {without} N·m without friction");
//! // The contract's JSON document.
//! let json = report.to_json();
//! assert_eq!(json["schema"], "tribo.report/1");
//! assert_eq!(json["steps"][0]["joints"]["piston_pin"]["force"].as_array().unwrap().len(), 3);
//!
//! // Bad input is an error that points at the offending text, with the contract's exit code 2.
//! let text = r#"<robot name="r"><link name="a"/><link name="b"/>
//!   <joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint></robot>"#;
//! let err = tribo::urdf::parse_urdf(text, Path::new("bad.urdf")).unwrap_err();
//! assert!(err.to_string().starts_with("bad.urdf:2:19: unknown joint type 'hinge'"), "{err}");
//! assert_eq!(err.exit_code(), 2);
//! # Ok::<(), tribo::Error>(())
//! ```
//!
//! `cargo doc --open` builds and opens this documentation.

#![warn(missing_docs)]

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
mod text;
pub mod units;
pub mod urdf;

pub use error::{Error, Result, SourcePos};
