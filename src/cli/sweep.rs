//! `tribo sweep`: the command-line wrapper of [`crate::sweep`].

use super::analyse::format_or_default;
use super::args::{Format, SweepArgs};
use super::progress::Progress;
use crate::error::{Error, Result};

/// Exit 0 when every case has a solution, 3 when some has none (after all rows are written).
pub fn run(a: &SweepArgs) -> Result<i32> {
    let opts = a.solve.options(false)?;
    if a.jobs == Some(0) {
        return Err(Error::input("--jobs must be at least 1"));
    }
    let format = format_or_default(a.format, a.output.as_deref());
    let mechanism = crate::urdf::read_urdf(&a.urdf)?;
    let scenario = super::scenario::load(a.scenario.as_deref(), &a.overrides)?;
    let mut spec = a.param.clone();
    spec.joints = a.joints.clone();
    let progress = Progress::new(spec.values.len(), "cases");
    let tick = || {
        if let Some(p) = &progress {
            p.inc();
        }
    };
    let sweep = crate::sweep::run(
        &mechanism,
        &scenario,
        &spec,
        a.solve.model_choice(),
        &opts,
        a.jobs,
        &tick,
    )?;
    drop(progress);
    let mut buf = Vec::new();
    match format {
        Format::Json => sweep
            .write_json(&mut buf)
            .map_err(|e| Error::Io(e.to_string()))?,
        Format::Csv => sweep
            .write_csv(&mut buf)
            .map_err(|e| Error::Io(e.to_string()))?,
        Format::Table => sweep
            .write_table(&mut buf)
            .map_err(|e| Error::Io(e.to_string()))?,
    }
    super::write_output(a.output.as_deref(), &buf)?;
    let failed = sweep.failures();
    if failed > 0 {
        eprintln!(
            "no solution in {failed} of {} cases (see their rows)",
            sweep.cases.len()
        );
        return Ok(3);
    }
    Ok(0)
}
