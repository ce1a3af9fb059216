//! `tribo analyse`.

use super::args::{AnalyseArgs, Format, MethodArg, ModelArg};
use crate::analysis::{Analysis, Options};
use crate::error::{Error, Result};
use crate::model::JointKind;
use crate::report::{write_csv, write_table};
use crate::scene::{ModelChoice, Scene};
use crate::solve::{Criterion, Method};
use std::io::{IsTerminal, Write};

pub fn run(a: &AnalyseArgs) -> Result<()> {
    if !(a.tol.is_finite() && a.tol > 0.0 && a.tol < 1.0) {
        return Err(Error::input(format!(
            "--tol {}: the relative tolerance must be in (0, 1)",
            a.tol
        )));
    }
    let format = a
        .format
        .unwrap_or(if a.output.is_none() && std::io::stdout().is_terminal() {
            Format::Table
        } else {
            Format::Json
        });
    let mechanism = crate::urdf::read_urdf(&a.urdf)?;
    let scenario = super::scenario::load(a.scenario.as_deref(), &a.overrides)?;
    let choice = match a.model {
        ModelArg::Auto => ModelChoice::Auto,
        ModelArg::Planar => ModelChoice::Planar,
        ModelArg::Spatial => ModelChoice::Spatial,
    };
    let scene = Scene::new(mechanism, &scenario, choice)?;
    let method = match a.method {
        MethodArg::Newton => Method::Newton,
        MethodArg::Paper => Method::Paper,
        MethodArg::FixedPoint => Method::FixedPoint,
    };
    let opts = Options {
        method,
        criterion: Criterion::Relative(a.tol),
        link_states: a.link_states,
    };
    let report = Analysis::new(&scene).run(&opts)?;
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
            let kinds: Vec<(String, bool)> = scene
                .mechanism
                .joints
                .iter()
                .map(|j| (j.name.clone(), j.kind == JointKind::Prismatic))
                .collect();
            write_csv(&report, &kinds, &mut buf).map_err(|e| Error::Io(e.to_string()))?;
        }
        Format::Table => {
            write_table(&report, &kinds, &mut buf).map_err(|e| Error::Io(e.to_string()))?
        }
    }
    match &a.output {
        Some(path) => std::fs::write(path, &buf)
            .map_err(|e| Error::Io(format!("cannot write {}: {e}", path.display()))),
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(&buf).and_then(|_| out.flush()).or_else(|e| {
                if e.kind() == std::io::ErrorKind::BrokenPipe {
                    Ok(())
                } else {
                    Err(Error::Io(e.to_string()))
                }
            })
        }
    }
}
