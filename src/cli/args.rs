//! Command-line flags (contract §3), parsed by clap into [`Cli`].

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "tribo",
    version,
    about = "Joint reactions and drive torques with Coulomb friction, along a prescribed motion of a URDF mechanism"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Solve every sample of the scenario and write the report.
    #[command(alias = "analyze")]
    Analyse(AnalyseArgs),
    /// Parse and validate a URDF and print the model summary.
    Check(CheckArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Json,
    Table,
    Csv,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    Newton,
    Paper,
    #[value(name = "fixed-point")]
    FixedPoint,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    Auto,
    Planar,
    Spatial,
}

/// Flags that override the scenario's drive and gravity.
#[derive(Debug, Clone, Args, Default)]
pub struct ScenarioOverrides {
    /// Drive a joint at constant speed: JOINT=SPEED, e.g. crank_joint=2000rpm.
    #[arg(long, value_name = "JOINT=SPEED")]
    pub drive: Option<String>,
    /// Position of the first sample, e.g. 0deg.
    #[arg(long, value_name = "POSITION", allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Position increment between samples, e.g. 5deg.
    #[arg(long, value_name = "STEP", allow_hyphen_values = true)]
    pub step: Option<String>,
    /// Number of samples.
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Gravity in the world frame, m/s²: X,Y,Z.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub gravity: Option<String>,
}

#[derive(Debug, Args)]
pub struct AnalyseArgs {
    /// The mechanism.
    pub urdf: PathBuf,
    /// The scenario file (contract §2).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Output format; default `table` on a terminal, `json` otherwise.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Write the report to FILE instead of standard output.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Friction solution method.
    #[arg(long, value_enum, default_value = "newton")]
    pub method: MethodArg,
    /// Relative tolerance of the friction iteration.
    #[arg(long, value_name = "REL", default_value_t = 1e-10)]
    pub tol: f64,
    /// Constraint model: auto chooses planar when the mechanism is planar.
    #[arg(long, value_enum, default_value = "auto")]
    pub model: ModelArg,
    /// Add every moving link's centre-of-mass motion to each step of the JSON report.
    #[arg(long)]
    pub link_states: bool,
    #[command(flatten)]
    pub overrides: ScenarioOverrides,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The mechanism.
    pub urdf: PathBuf,
    /// Also check a scenario against the mechanism (names, units, drives).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
}
