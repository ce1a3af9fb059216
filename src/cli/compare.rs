//! `tribo compare BASELINE NEW`: exit 0 when every quantity agrees within tolerance, 1 on a
//! regression, 2 when the reports cannot be compared.

use super::args::CompareArgs;
use crate::error::{Error, Result};
use crate::report::compare::{compare, read_report, Tolerance};

pub fn run(a: &CompareArgs) -> Result<i32> {
    for (flag, v) in [("rtol", a.rtol), ("atol", a.atol)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::input(format!(
                "--{flag} {v}: a tolerance must be a finite number ≥ 0"
            )));
        }
    }
    let baseline = read_report(&a.baseline)?;
    let new = read_report(&a.new)?;
    let tol = Tolerance {
        rtol: a.rtol,
        atol: a.atol,
        iterations: !a.ignore_iterations,
    };
    let comparison = compare(&baseline, &new, &tol).map_err(|why| {
        Error::input(format!(
            "cannot compare {} with {}: {why}",
            a.new.display(),
            a.baseline.display()
        ))
    })?;
    let mut buf = Vec::new();
    comparison
        .write_table(&mut buf, a.top)
        .map_err(|e| Error::Io(e.to_string()))?;
    super::write_output(None, &buf)?;
    Ok(if comparison.regressions().next().is_some() {
        1
    } else {
        0
    })
}
