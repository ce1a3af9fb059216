//! A readable terminal table: per sample the drive, its effort, and per joint the reaction
//! magnitude and friction.

use super::Report;
use std::io::Write;

/// `kinds` says which joints are prismatic (positions in m, efforts in N) rather than rotational
/// (positions in degrees, efforts in N·m).
pub fn write_table(
    report: &Report,
    kinds: &[(String, bool)],
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let prismatic = |name: &str| kinds.iter().any(|(n, p)| n == name && *p);
    let Some(first) = report.steps.first() else {
        return writeln!(out, "no samples");
    };
    let mut head = vec!["#".to_string(), "t [s]".to_string()];
    for (name, _) in &first.drive_positions.0 {
        let (pos, eff) = if prismatic(name) {
            ("m", "N")
        } else {
            ("deg", "N·m")
        };
        head.push(format!("{name} [{pos}]"));
        head.push(format!("effort {name} [{eff}]"));
    }
    for (name, _) in &first.joints.0 {
        head.push(format!("|F| {name} [N]"));
        head.push(format!(
            "friction {name} [{}]",
            if prismatic(name) { "N" } else { "N·m" }
        ));
    }
    head.push("iter".into());
    let mut rows = vec![head];
    for s in &report.steps {
        let mut r = vec![s.index.to_string(), format!("{:.5}", s.time)];
        for ((name, p), (_, e)) in s.drive_positions.0.iter().zip(&s.drive_efforts.0) {
            r.push(if prismatic(name) {
                format!("{p:.5}")
            } else {
                format!("{:.2}", p.to_degrees())
            });
            r.push(format!("{e:.3}"));
        }
        for (_, j) in &s.joints.0 {
            let f = (j.force[0].powi(2) + j.force[1].powi(2) + j.force[2].powi(2)).sqrt();
            r.push(format!("{f:.2}"));
            r.push(format!("{:.4}", j.friction));
        }
        r.push(format!(
            "{}{}",
            s.iterations,
            if s.flags.is_empty() { "" } else { " *" }
        ));
        rows.push(r);
    }
    for line in aligned_rows(&rows, 0) {
        writeln!(out, "{line}")?;
    }
    writeln!(
        out,
        "\n{} samples, method {}, {} friction iterations, {:.3} ms solving{}",
        report.summary.samples,
        report.method,
        report.summary.total_iterations,
        report.summary.solve_seconds * 1e3,
        if report.steps.iter().any(|s| !s.flags.is_empty()) {
            "; * = flagged sample (see --format json)"
        } else {
            ""
        }
    )?;
    for w in &report.summary.warnings {
        writeln!(out, "warning [{}]: {}", w.code, w.message)?;
    }
    Ok(())
}

/// The rows of a text table as lines: every column as wide as its widest cell, the first `left`
/// columns aligned left and the others right, two spaces between columns. Shared by the report
/// table, `tribo sweep` and `tribo compare`.
pub(crate) fn aligned_rows<R: AsRef<[String]>>(rows: &[R], left: usize) -> Vec<String> {
    let columns = rows.iter().map(|r| r.as_ref().len()).max().unwrap_or(0);
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.as_ref().get(c))
                .map(|v| v.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    rows.iter()
        .map(|r| {
            let cells: Vec<String> = r
                .as_ref()
                .iter()
                .zip(&widths)
                .enumerate()
                .map(|(c, (v, w))| {
                    if c < left {
                        format!("{v:<w$}")
                    } else {
                        format!("{v:>w$}")
                    }
                })
                .collect();
            cells.join("  ")
        })
        .collect()
}
