//! Command-line flags (contract §3), parsed by clap into [`Cli`].

use crate::analysis::Options;
use crate::report::metrics::Threshold;
use crate::scene::ModelChoice;
use crate::solve::{Criterion, Method};
use crate::sweep::SweepSpec;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "tribo",
    version,
    about = "Joint reactions and drive torques with Coulomb friction, along a prescribed motion of a URDF mechanism"
)]
/// The `tribo` command line.
pub struct Cli {
    /// The subcommand.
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
    /// Compare a report with a baseline sample by sample; exit 1 on a regression (for CI).
    Compare(CompareArgs),
    /// Analyse over a range of friction coefficients, drive speeds or load scales, on all cores.
    Sweep(SweepArgs),
    /// Print the JSON Schema of the report or of the scenario file.
    Schema(SchemaArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(CompletionsArgs),
    /// Measure speed and accuracy: the paper's Tables 2–3, run time against error, scaling to
    /// large mechanisms, and the project's performance targets.
    Bench(BenchArgs),
}

/// Parts of `tribo bench`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BenchPart {
    Targets,
    Paper,
    Accuracy,
    Scaling,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The slider-crank to measure; default the shipped robots/slider_crank.urdf (built in).
    #[arg(long)]
    pub urdf: Option<PathBuf>,
    /// Its scenario; default the shipped robots/slider_crank.json (built in).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Which parts to run (default all).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub only: Vec<BenchPart>,
    /// Shorter timings (0.02 s a measurement instead of 0.2 s) and sizes up to 100 only.
    #[arg(long)]
    pub quick: bool,
    /// Sizes of the generated mechanisms for the scaling part.
    #[arg(long, value_delimiter = ',', default_value = "1,10,100,1000")]
    pub sizes: Vec<usize>,
    /// Output format; default `table` on a terminal, `json` otherwise.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Write the results to FILE instead of standard output.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write an SVG: error against time per method, and time per sample against size.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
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

/// The solver flags that `analyse` and `sweep` share; [`SolveArgs::options`] validates them.
#[derive(Debug, Clone, Copy, Args)]
pub struct SolveArgs {
    /// Friction solution method.
    #[arg(long, value_enum, default_value = "newton")]
    pub method: MethodArg,
    /// Relative tolerance of the friction iteration.
    #[arg(long, value_name = "REL", default_value_t = 1e-10)]
    pub tol: f64,
    /// Constraint model: auto chooses planar when the mechanism is planar.
    #[arg(long, value_enum, default_value = "auto")]
    pub model: ModelArg,
}

impl SolveArgs {
    /// The analysis options these flags ask for; an error for a tolerance outside (0, 1).
    pub fn options(&self, link_states: bool) -> crate::error::Result<Options> {
        let tol = self.tol;
        if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
            return Err(crate::error::Error::input(format!(
                "--tol {tol}: the relative tolerance must be in (0, 1)"
            )));
        }
        Ok(Options {
            method: match self.method {
                MethodArg::Newton => Method::Newton,
                MethodArg::Paper => Method::Paper,
                MethodArg::FixedPoint => Method::FixedPoint,
            },
            criterion: Criterion::Relative(tol),
            link_states,
        })
    }

    /// The constraint model `--model` asks for.
    pub fn model_choice(&self) -> ModelChoice {
        model_choice(self.model)
    }
}

/// The constraint model of a `--model` value.
pub fn model_choice(m: ModelArg) -> ModelChoice {
    match m {
        ModelArg::Auto => ModelChoice::Auto,
        ModelArg::Planar => ModelChoice::Planar,
        ModelArg::Spatial => ModelChoice::Spatial,
    }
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
    #[command(flatten)]
    pub solve: SolveArgs,
    /// Add every moving link's centre-of-mass motion to each step of the JSON report.
    #[arg(long)]
    pub link_states: bool,
    /// Where a ROS package's files are, for `package://NAME/...` mesh paths: NAME=DIR (repeatable).
    #[arg(long, value_name = "NAME=DIR", value_parser = parse_package_path)]
    pub package_path: Vec<(String, PathBuf)>,
    /// Leave out the samples without a solution (a singular position, self-locking) instead of
    /// stopping at the first: the report holds the others, a `no_solution` warning names each one,
    /// and the exit code is still 3.
    #[arg(long)]
    pub skip_failed: bool,
    /// Also draw an SVG: drive effort with the frictionless effort, reaction force magnitude and
    /// friction power loss per joint.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// After writing the report, exit 1 if QUANTITY[:JOINT] exceeds VALUE (SI; repeatable), e.g.
    /// peak_drive_effort=500, peak_force:crank_pin=2e4, mean_friction_power=100.
    #[arg(long = "fail-above", value_name = "QUANTITY=VALUE", value_parser = parse_threshold)]
    pub fail_above: Vec<Threshold>,
    #[command(flatten)]
    pub overrides: ScenarioOverrides,
}

fn parse_threshold(s: &str) -> Result<Threshold, String> {
    s.parse()
}

fn parse_sweep(s: &str) -> Result<SweepSpec, String> {
    s.parse()
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The reference report (`tribo analyse ... --format json`).
    pub baseline: PathBuf,
    /// The report to check against it.
    pub new: PathBuf,
    /// Relative tolerance, against the largest absolute baseline value of each quantity.
    #[arg(
        long,
        value_name = "R",
        default_value_t = 1e-6,
        allow_hyphen_values = true
    )]
    pub rtol: f64,
    /// Absolute tolerance, in each quantity's SI unit.
    #[arg(
        long,
        value_name = "A",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub atol: f64,
    /// Do not compare the friction iterations of each sample.
    #[arg(long)]
    pub ignore_iterations: bool,
    /// Rows of the table besides the regressions (the closest calls).
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub top: usize,
}

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The mechanism.
    pub urdf: PathBuf,
    /// The scenario file (contract §2).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// What to vary: PARAM=START:END:COUNT (both ends included) or PARAM=V1,V2,...; PARAM is mu,
    /// speed (with units, e.g. speed=500rpm:3000rpm:6) or load_scale.
    #[arg(long, value_name = "PARAM=RANGE", value_parser = parse_sweep)]
    pub param: SweepSpec,
    /// For mu: the joints whose μ changes; default every joint with <tribo:friction>.
    #[arg(long, value_name = "JOINT,...", value_delimiter = ',')]
    pub joints: Option<Vec<String>>,
    /// Output format; default `table` on a terminal, `json` otherwise.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Write the rows to FILE instead of standard output.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub solve: SolveArgs,
    /// Worker threads; default one per core.
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub overrides: ScenarioOverrides,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SchemaKind {
    /// The JSON report of `tribo analyse --format json`.
    Report,
    /// The scenario file.
    Scenario,
}

#[derive(Debug, Args)]
pub struct SchemaArgs {
    /// Which document.
    #[arg(value_enum)]
    pub which: SchemaKind,
}

#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The mechanism.
    pub urdf: PathBuf,
    /// Also check a scenario against the mechanism (names, units, drives).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// With --scenario: the friction coefficient at which each joint locks the mechanism
    /// somewhere along the trajectory (the other joints keeping theirs).
    #[arg(long, requires = "scenario")]
    pub critical_friction: bool,
    /// Constraint model, as for analyse: auto chooses planar when the mechanism is planar; check
    /// says which model it uses and why.
    #[arg(long, value_enum, default_value = "auto")]
    pub model: ModelArg,
    /// Where a ROS package's files are, for `package://NAME/...` mesh paths: NAME=DIR (repeatable).
    #[arg(long, value_name = "NAME=DIR", value_parser = parse_package_path)]
    pub package_path: Vec<(String, PathBuf)>,
}

/// `NAME=DIR` of `--package-path`.
pub fn parse_package_path(s: &str) -> Result<(String, PathBuf), String> {
    match s.split_once('=') {
        Some((name, dir)) if !name.is_empty() && !dir.is_empty() => {
            Ok((name.to_string(), PathBuf::from(dir)))
        }
        _ => Err(format!(
            "`{s}`: expected NAME=DIR, e.g. my_robot=/opt/ros/share/my_robot"
        )),
    }
}
