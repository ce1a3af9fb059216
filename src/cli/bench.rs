//! `tribo bench`: measurements in one run, printed as tables or JSON, optionally plotted.

use super::args::{BenchArgs, BenchPart, Format};
use crate::bench::{accuracy, paper, scaling, targets};
use crate::error::{Error, Result};
use crate::report::plot::{render_svg, Panel, Series};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

/// The shipped slider-crank, built into the binary so that `tribo bench` runs anywhere.
const SHIPPED: [(&str, &str); 3] = [
    (
        "slider_crank.urdf",
        include_str!("../../robots/slider_crank.urdf"),
    ),
    (
        "slider_crank.json",
        include_str!("../../robots/slider_crank.json"),
    ),
    (
        "slider_crank_pressure.csv",
        include_str!("../../robots/slider_crank_pressure.csv"),
    ),
];

#[derive(Debug, Default, Serialize)]
struct BenchReport {
    schema: &'static str,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    targets: Vec<targets::Target>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    paper: Vec<paper::PaperRow>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    accuracy: Vec<accuracy::AccuracyRow>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    scaling: Vec<scaling::ScalingRow>,
}

fn shipped_paths() -> Result<(PathBuf, PathBuf)> {
    let dir = std::env::temp_dir().join(format!("tribo-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .map_err(|e| Error::Io(format!("cannot create {}: {e}", dir.display())))?;
    for (name, text) in SHIPPED {
        std::fs::write(dir.join(name), text)
            .map_err(|e| Error::Io(format!("cannot write {}: {e}", dir.display())))?;
    }
    Ok((dir.join(SHIPPED[0].0), dir.join(SHIPPED[1].0)))
}

pub fn run(a: &BenchArgs) -> Result<()> {
    let (urdf, scen) = match (&a.urdf, &a.scenario) {
        (Some(u), Some(s)) => (u.clone(), s.clone()),
        (None, None) => shipped_paths()?,
        _ => {
            return Err(Error::input(
                "give both --urdf and --scenario, or neither (the shipped slider-crank)",
            ))
        }
    };
    let mech = crate::urdf::read_urdf(&urdf)?;
    let scenario = crate::scenario::read::read_scenario(&scen)?;
    let min = if a.quick { 0.02 } else { 0.2 };
    let wants = |p: BenchPart| a.only.is_empty() || a.only.contains(&p);
    let mut r = BenchReport {
        schema: "tribo.bench/1",
        ..Default::default()
    };
    let sizes: Vec<usize> = a
        .sizes
        .iter()
        .copied()
        .filter(|&n| n >= 1 && (!a.quick || n <= 100))
        .collect();
    if wants(BenchPart::Targets) {
        let large = if a.quick { 100 } else { 1000 };
        r.targets = targets::measure(&mech, &scenario, (10, large), min)?;
    }
    if wants(BenchPart::Paper) {
        r.paper = paper::tables(&mech, &scenario, min)?;
    }
    if wants(BenchPart::Accuracy) {
        let scene = crate::scene::Scene::new(
            paper::with_friction(&mech, paper::FrictionCase::Both, 0.3),
            &scenario,
            crate::scene::ModelChoice::Auto,
        )?;
        r.accuracy = accuracy::sweep(&scene, min)?;
    }
    if wants(BenchPart::Scaling) {
        r.scaling = scaling::sweep(&sizes, min)?;
    }
    let format = a
        .format
        .unwrap_or(if a.output.is_none() && std::io::stdout().is_terminal() {
            Format::Table
        } else {
            Format::Json
        });
    let text = match format {
        Format::Json => {
            serde_json::to_string_pretty(&r).map_err(|e| Error::Io(e.to_string()))? + "\n"
        }
        Format::Table | Format::Csv => tables(&r),
    };
    if let Some(path) = &a.plot {
        let svg = plot(&r).map_err(Error::Io)?;
        std::fs::write(path, svg)
            .map_err(|e| Error::Io(format!("cannot write {}: {e}", path.display())))?;
    }
    match &a.output {
        Some(p) => std::fs::write(p, text)
            .map_err(|e| Error::Io(format!("cannot write {}: {e}", p.display()))),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

fn tables(r: &BenchReport) -> String {
    let mut o = String::new();
    if !r.targets.is_empty() {
        let _ = writeln!(o, "Targets\n");
        for t in &r.targets {
            let _ = writeln!(
                o,
                "  {:<70} {:>10.3} {:<10} target {} {:<8} {}",
                t.name,
                t.measured,
                t.unit,
                if t.at_most { "≤" } else { "≥" },
                t.target,
                if t.met { "met" } else { "NOT MET" }
            );
        }
        o.push('\n');
    }
    if !r.paper.is_empty() {
        let _ = writeln!(o, "The paper's Tables 2 and 3 (72 samples, 5°, 2000 rpm): total friction iterations, solve time of the trajectory here, and the paper's numbers\n");
        let _ = writeln!(
            o,
            "  {:<26} {:>5}  {:<15} {:>11} {:>11} {:>11}   {:>13} {:>11}   {:>16}",
            "case",
            "mu",
            "criterion",
            "fixed-point",
            "paper",
            "newton",
            "paper: conv.",
            "paper: new",
            "CYBER s conv/new"
        );
        for chunk in r.paper.chunks(3) {
            let (fp, pa, ne) = (&chunk[0], &chunk[1], &chunk[2]);
            let secs = fp
                .paper_seconds
                .map_or("—".to_string(), |(c, n)| format!("{c:.3}/{n:.3}"));
            let _ = writeln!(
                o,
                "  {:<26} {:>5.2}  {:<15} {:>5} {:>5.0}µs {:>5} {:>5.0}µs {:>5} {:>5.0}µs   {:>13} {:>11}   {:>16}",
                fp.case_label(),
                fp.mu,
                fp.criterion,
                fp.total_iterations,
                fp.solve_seconds * 1e6,
                pa.total_iterations,
                pa.solve_seconds * 1e6,
                ne.total_iterations,
                ne.solve_seconds * 1e6,
                fp.paper_iterations.0,
                fp.paper_iterations.1,
                secs
            );
        }
        o.push('\n');
    }
    if !r.accuracy.is_empty() {
        let _ = writeln!(o, "Run time against error (slider-crank, mu 0.3 everywhere; error against Newton at 1e-14)\n");
        let _ = writeln!(
            o,
            "  {:<12} {:>10} {:>12} {:>14} {:>11}",
            "method", "tolerance", "error", "µs per sample", "iterations"
        );
        for row in &r.accuracy {
            let _ = writeln!(
                o,
                "  {:<12} {:>10.0e} {:>12.2e} {:>14.3} {:>11}",
                row.method,
                row.tolerance,
                row.error,
                row.seconds_per_sample * 1e6,
                row.total_iterations
            );
        }
        o.push('\n');
    }
    if !r.scaling.is_empty() {
        let _ = writeln!(
            o,
            "Scaling (generated mechanisms, mu 0.1 in every joint, newton, relative 1e-10)\n"
        );
        let _ = writeln!(
            o,
            "  {:<22} {:>6} {:>12} {:>16} {:>12}",
            "mechanism", "N", "coordinates", "µs per sample", "iter/sample"
        );
        for row in &r.scaling {
            let _ = writeln!(
                o,
                "  {:<22} {:>6} {:>12} {:>16.2} {:>12.2}",
                row.mechanism,
                row.n,
                row.coordinates,
                row.seconds_per_sample * 1e6,
                row.iterations_per_sample
            );
        }
    }
    o
}

fn plot(r: &BenchReport) -> std::result::Result<String, String> {
    let mut panels = Vec::new();
    if !r.accuracy.is_empty() {
        let mut series: Vec<Series> = Vec::new();
        for row in &r.accuracy {
            let point = (
                (row.seconds_per_sample * 1e6).log10(),
                row.error.max(1e-17).log10(),
            );
            match series.iter_mut().find(|s| s.label == row.method) {
                Some(s) => s.points.push(point),
                None => series.push(Series {
                    label: row.method.clone(),
                    points: vec![point],
                }),
            }
        }
        panels.push(Panel {
            title: "Run time against error (slider-crank, μ = 0.3)".into(),
            x_label: "log10 time per sample [µs]".into(),
            y_label: "log10 relative error".into(),
            series,
        });
    }
    if !r.scaling.is_empty() {
        let mut series: Vec<Series> = Vec::new();
        for row in &r.scaling {
            let point = (
                (row.n as f64).log10(),
                (row.seconds_per_sample * 1e6).log10(),
            );
            match series.iter_mut().find(|s| s.label == row.mechanism) {
                Some(s) => s.points.push(point),
                None => series.push(Series {
                    label: row.mechanism.clone(),
                    points: vec![point],
                }),
            }
        }
        panels.push(Panel {
            title: "Time per sample against size".into(),
            x_label: "log10 N".into(),
            y_label: "log10 time per sample [µs]".into(),
            series,
        });
    }
    render_svg(&panels, 900)
}
