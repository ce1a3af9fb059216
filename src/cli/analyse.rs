//! `tribo analyse`.

use super::args::{AnalyseArgs, Format};
use super::progress::Progress;
use crate::analysis::{Analysis, Options};
use crate::error::{Error, Result};
use crate::model::JointKind;
use crate::report::plot::{report_svg, Abscissa, PlotSpec};
use crate::report::{write_csv, write_table, Report};
use crate::scenario::Drive;
use crate::scene::Scene;
use std::io::IsTerminal;

/// The default format: a table for a person at a terminal, JSON for everything else.
pub fn format_or_default(format: Option<Format>, output: Option<&std::path::Path>) -> Format {
    format.unwrap_or(if output.is_none() && std::io::stdout().is_terminal() {
        Format::Table
    } else {
        Format::Json
    })
}

pub fn run(a: &AnalyseArgs) -> Result<i32> {
    let opts = a.solve.options(a.link_states)?;
    let format = format_or_default(a.format, a.output.as_deref());
    let mechanism = crate::urdf::read_urdf(&a.urdf)?;
    let scenario = super::scenario::load(a.scenario.as_deref(), &a.overrides)?;
    let geometry = crate::geometry::GeometryOptions {
        package_paths: a.package_path.clone(),
        ..Default::default()
    };
    let scene = Scene::with_geometry(mechanism, &scenario, a.solve.model_choice(), &geometry)?;
    let joints: Vec<&str> = scene
        .mechanism
        .joints
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    let drives: Vec<&str> = scene
        .schedule
        .joints
        .iter()
        .map(|&j| scene.mechanism.joints[j].name.as_str())
        .collect();
    for t in &a.fail_above {
        t.check_joint(&joints, &drives).map_err(Error::input)?;
    }
    let (report, failures) = analyse(&scene, &opts, a.skip_failed)?;
    let kinds: Vec<(String, bool)> = scene
        .mechanism
        .joints
        .iter()
        .map(|j| (j.name.clone(), j.kind == JointKind::Prismatic))
        .collect();
    let mut buf: Vec<u8> = Vec::new();
    match format {
        Format::Json => {
            serde_json::to_writer_pretty(&mut buf, &report.to_json())
                .map_err(|e| Error::Io(e.to_string()))?;
            buf.push(b'\n');
        }
        Format::Csv => {
            write_csv(&report, &kinds, &mut buf).map_err(|e| Error::Io(e.to_string()))?
        }
        Format::Table => {
            write_table(&report, &kinds, &mut buf).map_err(|e| Error::Io(e.to_string()))?
        }
    }
    super::write_output(a.output.as_deref(), &buf)?;
    if let Some(path) = &a.plot {
        let abscissa = match &scenario.drive {
            Drive::Trajectory(_) => Abscissa::Time,
            Drive::Constant { .. } => {
                let j = &scene.mechanism.joints[scene.schedule.joints[0]];
                if j.kind == JointKind::Prismatic {
                    Abscissa::DrivePosition(j.name.clone())
                } else {
                    Abscissa::DriveAngle(j.name.clone())
                }
            }
        };
        let spec = PlotSpec {
            abscissa,
            prismatic: kinds
                .iter()
                .filter(|(_, p)| *p)
                .map(|(n, _)| n.clone())
                .collect(),
        };
        let svg = report_svg(&report, &spec).map_err(Error::Io)?;
        std::fs::write(path, svg)
            .map_err(|e| Error::Io(format!("cannot write the plot {}: {e}", path.display())))?;
    }
    let mut exceeded = 0;
    for t in &a.fail_above {
        if let Some((value, true)) = t.check(&report) {
            eprintln!(
                "threshold exceeded: {} = {value:.6e} > {:e} (--fail-above {t})",
                match &t.joint {
                    Some(j) => format!("{}:{j}", t.metric),
                    None => t.metric.to_string(),
                },
                t.limit
            );
            exceeded += 1;
        }
    }
    if let Some(first) = failures.into_iter().next() {
        // The report holds the solved samples; the exit code still says some had no solution.
        return Err(first);
    }
    Ok(if exceeded > 0 { 1 } else { 0 })
}

/// The analysis, with a progress bar when standard error is a terminal; with `skip_failed` the
/// samples without a solution are left out (and returned).
fn analyse(scene: &Scene, opts: &Options, skip_failed: bool) -> Result<(Report, Vec<Error>)> {
    let progress = Progress::new(scene.schedule.samples.len(), "samples");
    let mut tick = |_k: usize| {
        if let Some(p) = &progress {
            p.inc();
        }
    };
    Analysis::new(scene).run_with(opts, skip_failed, &mut tick)
}
