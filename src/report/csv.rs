//! CSV: one row a sample, one column a quantity, units in the header.

use super::Report;
use std::io::Write;

/// Column headers and values of one step, in a fixed order: time, drives, then per joint.
fn columns(report: &Report, kinds: &[(String, bool)]) -> Vec<String> {
    let Some(first) = report.steps.first() else {
        return vec![];
    };
    let mut h = vec!["index".to_string(), "time[s]".to_string()];
    for (name, _) in &first.drive_positions.0 {
        let prismatic = kinds.iter().any(|(n, p)| n == name && *p);
        h.push(format!(
            "{name}.position[{}]",
            if prismatic { "m" } else { "rad" }
        ));
        h.push(format!(
            "{name}.effort[{}]",
            if prismatic { "N" } else { "N*m" }
        ));
    }
    for (name, _) in &first.joints.0 {
        let prismatic = kinds.iter().any(|(n, p)| n == name && *p);
        for c in ["x", "y", "z"] {
            h.push(format!("{name}.force_{c}[N]"));
        }
        for c in ["x", "y", "z"] {
            h.push(format!("{name}.moment_{c}[N*m]"));
        }
        h.push(format!(
            "{name}.friction[{}]",
            if prismatic { "N" } else { "N*m" }
        ));
        h.push(format!(
            "{name}.relative_velocity[{}]",
            if prismatic { "m/s" } else { "rad/s" }
        ));
    }
    h.push("iterations".into());
    h.push("residual".into());
    h.push("flags".into());
    h
}

/// Writes the report as CSV. `kinds` says which joints are prismatic (for the units).
pub fn write_csv(
    report: &Report,
    kinds: &[(String, bool)],
    out: &mut dyn Write,
) -> std::io::Result<()> {
    writeln!(out, "{}", columns(report, kinds).join(","))?;
    for s in &report.steps {
        let mut row = vec![s.index.to_string(), fmt(s.time)];
        for ((_, p), (_, e)) in s.drive_positions.0.iter().zip(&s.drive_efforts.0) {
            row.push(fmt(*p));
            row.push(fmt(*e));
        }
        for (_, j) in &s.joints.0 {
            row.extend(j.force.iter().chain(&j.moment).map(|v| fmt(*v)));
            row.push(fmt(j.friction));
            row.push(fmt(j.relative_velocity));
        }
        row.push(s.iterations.to_string());
        row.push(fmt(s.residual));
        row.push(s.flags.join(" "));
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}

/// Shortest representation that reads back exactly.
fn fmt(v: f64) -> String {
    // −0 (a product with a zero, e.g. −1 × 0) prints as 0: it is the same number, and a `-0`
    // reads like a sign that means something.
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{v:e}").replace("e0", "")
}
