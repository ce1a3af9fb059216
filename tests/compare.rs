//! CI gating: `tribo compare BASELINE NEW` (0 within tolerance, 1 on a regression, 2 on reports
//! that cannot be compared) and `tribo analyse --fail-above QUANTITY=VALUE` (the report is written,
//! then 1 when a threshold is exceeded, 2 on an unknown quantity or joint). Also: off a terminal,
//! errors keep their plain `file:line:col: message` first line and nothing else is printed.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};
use tribo::report::compare::{compare, Tolerance};
use tribo::report::metrics::{Metric, Threshold};
use tribo::report::Report;

fn robot(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

fn tribo(dir: &Path, args: &[&str]) -> Run {
    let out = Command::cargo_bin("tribo")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    let run = Run {
        code: out.status.code().expect("not killed"),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    run
}

/// The slider-crank's report as JSON text, written to `dir/name`.
fn baseline(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let urdf = robot("slider_crank.urdf");
    let scenario = robot("slider_crank.json");
    let mut args = vec![
        "analyse",
        &urdf,
        "--scenario",
        &scenario,
        "--format",
        "json",
        "--output",
        name,
    ];
    args.extend(extra);
    let r = tribo(dir, &args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.is_empty(), "{}", r.stderr);
    dir.join(name)
}

fn edit(from: &Path, to: &Path, f: impl FnOnce(&mut Value)) {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(from).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(to, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

fn read(path: &Path) -> Report {
    tribo::report::compare::read_report(path).unwrap()
}

#[test]
fn identical_reports_pass_and_a_perturbed_force_is_a_regression() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    baseline(d, "base.json", &[]);
    // A second run of the same analysis: identical results (solve_seconds differs).
    baseline(d, "new.json", &[]);
    let r = tribo(d, &["compare", "base.json", "new.json"]);
    assert_eq!(r.code, 0, "{}{}", r.stdout, r.stderr);
    assert!(r.stdout.contains("no regression"), "{}", r.stdout);
    assert!(r.stderr.is_empty());

    // crank_pin's force_y at step 10 moved by 10 N: far beyond 1e-6 of its ~20 kN scale.
    edit(&d.join("base.json"), &d.join("bad.json"), |v| {
        let f = &mut v["steps"][10]["joints"]["crank_pin"]["force"][1];
        *f = (f.as_f64().unwrap() + 10.0).into();
    });
    let r = tribo(d, &["compare", "base.json", "bad.json", "--rtol", "1e-6"]);
    assert_eq!(r.code, 1, "{}", r.stdout);
    let first = r.stdout.lines().nth(1).unwrap();
    let cells: Vec<&str> = first.split_whitespace().collect();
    assert_eq!(&cells[..3], &["force_y", "crank_pin", "10"], "{}", r.stdout);
    assert_eq!(*cells.last().unwrap(), "REGRESSION");
    assert!(r.stdout.contains("1 regression"), "{}", r.stdout);
    // A loose enough tolerance accepts it: 10 N against 1e-3 of the scale (~20 N), or atol 11 N.
    assert_eq!(
        tribo(d, &["compare", "base.json", "bad.json", "--rtol", "1e-3"]).code,
        0
    );
    assert_eq!(
        tribo(d, &["compare", "base.json", "bad.json", "--atol", "11"]).code,
        0
    );
}

#[test]
fn the_scale_is_the_largest_baseline_value_of_the_quantity() {
    let dir = tempfile::tempdir().unwrap();
    let base = read(&baseline(dir.path(), "base.json", &[]));
    let scale = base
        .steps
        .iter()
        .map(|s| s.drive_efforts.get("crank_joint").unwrap().abs())
        .fold(0.0, f64::max);
    let tol = Tolerance {
        rtol: 1e-4,
        atol: 1e-3,
        iterations: true,
    };
    let allowed = tol.atol + tol.rtol * scale;
    for (delta, regression) in [(0.99 * allowed, false), (1.01 * allowed, true)] {
        let mut new = base.clone();
        // At the sample of the smallest effort: its own size does not matter.
        let k = (0..new.steps.len())
            .min_by(|&a, &b| {
                let e = |k: usize| new.steps[k].drive_efforts.get("crank_joint").unwrap().abs();
                e(a).total_cmp(&e(b))
            })
            .unwrap();
        new.steps[k].drive_efforts.0[0].1 += delta;
        let c = compare(&base, &new, &tol).unwrap();
        let row = c
            .rows
            .iter()
            .find(|r| r.quantity == "drive_effort")
            .unwrap();
        assert_eq!(row.step, k);
        assert!((row.scale - scale).abs() < 1e-12 * scale);
        assert!((row.allowed - allowed).abs() < 1e-12 * allowed);
        assert_eq!(row.is_regression(), regression, "delta {delta}");
        assert_eq!(c.regressions().count(), usize::from(regression));
    }
    // A vector's components share the vector's scale: a change of a near-zero component is
    // measured against the joint's whole force.
    let mut new = base.clone();
    let (k, i) = (5, 1);
    let fmax = base
        .steps
        .iter()
        .flat_map(|s| s.joints.get("slider").unwrap().force)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let slider = new.steps[k]
        .joints
        .0
        .iter()
        .position(|(n, _)| n == "slider")
        .unwrap();
    new.steps[k].joints.0[slider].1.force[i] += 0.5e-6 * fmax;
    let c = compare(
        &base,
        &new,
        &Tolerance {
            rtol: 1e-6,
            atol: 0.0,
            iterations: true,
        },
    )
    .unwrap();
    assert_eq!(c.regressions().count(), 0);
    let row = c
        .rows
        .iter()
        .find(|r| r.name == "slider" && r.quantity == "force_y")
        .unwrap_or_else(|| panic!("{:#?}", c.rows));
    assert_eq!(row.scale, fmax);
}

#[test]
fn iterations_count_unless_ignored() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    baseline(d, "base.json", &[]);
    edit(&d.join("base.json"), &d.join("new.json"), |v| {
        let it = &mut v["steps"][3]["iterations"];
        *it = (it.as_u64().unwrap() + 1).into();
    });
    let r = tribo(d, &["compare", "base.json", "new.json"]);
    assert_eq!(r.code, 1);
    assert!(
        r.stdout.lines().nth(1).unwrap().starts_with("iterations"),
        "{}",
        r.stdout
    );
    let r = tribo(
        d,
        &["compare", "base.json", "new.json", "--ignore-iterations"],
    );
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert!(r.stdout.contains("iterations ignored"));
}

#[test]
fn reports_that_cannot_be_compared_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    baseline(d, "base.json", &[]);
    baseline(d, "short.json", &["--steps", "36"]);
    let check = |args: &[&str], needle: &str| {
        let r = tribo(d, args);
        assert_eq!(r.code, 2, "{args:?}: {}{}", r.stdout, r.stderr);
        assert!(r.stdout.is_empty());
        assert!(r.stderr.contains(needle), "{args:?}: {}", r.stderr);
        assert_eq!(r.stderr.lines().count(), 1, "one plain line: {}", r.stderr);
    };
    check(
        &["compare", "base.json", "short.json"],
        "different numbers of samples: 72 in the baseline, 36 in the new report",
    );
    check(
        &["compare", "base.json", "missing.json"],
        "cannot read the report missing.json",
    );
    std::fs::write(
        d.join("broken.json"),
        "{\n  \"schema\": \"tribo.report/1\",\n  \"steps\": [1,\n",
    )
    .unwrap();
    let r = tribo(d, &["compare", "base.json", "broken.json"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.starts_with("broken.json:4:1: invalid JSON: EOF"),
        "{}",
        r.stderr
    );
    std::fs::write(d.join("other.json"), r#"{"schema": "tribo.report/9"}"#).unwrap();
    check(
        &["compare", "base.json", "other.json"],
        "\"tribo.report/9\"",
    );
    std::fs::write(d.join("plain.json"), r#"{"steps": []}"#).unwrap();
    check(
        &["compare", "plain.json", "base.json"],
        "not a tribo report",
    );
    edit(&d.join("base.json"), &d.join("nosteps.json"), |v| {
        v.as_object_mut().unwrap().remove("steps");
    });
    check(
        &["compare", "base.json", "nosteps.json"],
        "missing field `steps`",
    );
    edit(&d.join("base.json"), &d.join("renamed.json"), |v| {
        for s in v["steps"].as_array_mut().unwrap() {
            let j = s["joints"].as_object_mut().unwrap();
            let pin = j.remove("crank_pin").unwrap();
            j.insert("big_end".into(), pin);
        }
    });
    check(
        &["compare", "base.json", "renamed.json"],
        "different joints: only in the baseline: crank_pin; only in the new report: big_end",
    );
    check(
        &["compare", "base.json", "base.json", "--rtol", "-1"],
        "--rtol -1",
    );
}

#[test]
fn fail_above_writes_the_report_then_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let report = read(&baseline(d, "base.json", &[]));
    let peak = Metric::PeakDriveEffort.evaluate(&report, None).unwrap();
    let pin = Metric::PeakForce
        .evaluate(&report, Some("crank_pin"))
        .unwrap();
    let loss = Metric::MeanFrictionPower.evaluate(&report, None).unwrap();
    // The figures from the report by hand.
    let by_hand = report
        .steps
        .iter()
        .map(|s| s.drive_efforts.0[0].1.abs())
        .fold(0.0, f64::max);
    assert_eq!(peak, by_hand);
    let mean: f64 = report
        .steps
        .iter()
        .map(|s| {
            s.joints
                .0
                .iter()
                .map(|(_, j)| -j.friction * j.relative_velocity)
                .sum::<f64>()
        })
        .sum::<f64>()
        / 72.0;
    assert!((loss - mean).abs() <= 1e-12 * mean);
    assert!(loss > 0.0);

    let urdf = robot("slider_crank.urdf");
    let scenario = robot("slider_crank.json");
    let run = |thresholds: &[String]| {
        let _ = std::fs::remove_file(d.join("out.json"));
        let mut args: Vec<&str> = vec![
            "analyse",
            &urdf,
            "--scenario",
            &scenario,
            "--format",
            "json",
            "-o",
            "out.json",
        ];
        for t in thresholds {
            args.push("--fail-above");
            args.push(t);
        }
        tribo(d, &args)
    };
    let under = [
        format!("peak_drive_effort={}", peak * 1.01),
        format!("peak_force:crank_pin={}", pin * 1.01),
        format!("mean_friction_power={}", loss * 1.01),
    ];
    let r = run(&under);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.is_empty());
    let over = [
        format!("peak_drive_effort={}", peak * 1.01),
        format!("peak_force:crank_pin={}", pin * 0.99),
        format!("mean_friction_power={}", loss * 0.99),
    ];
    let r = run(&over);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(d.join("out.json").exists(), "the report is written first");
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{}", r.stderr);
    assert!(
        lines[0].starts_with("threshold exceeded: peak_force:crank_pin = "),
        "{}",
        lines[0]
    );
    assert!(
        lines[1].starts_with("threshold exceeded: mean_friction_power = "),
        "{}",
        lines[1]
    );

    // Unknown names are bad input, found before any analysis.
    for (t, needle) in [
        ("peak_torque=5", "unknown quantity `peak_torque`"),
        (
            "peak_force:crank=5",
            "unknown joint `crank` (the joints are: crank_joint, crank_pin, slider, piston_pin)",
        ),
        (
            "peak_drive_effort:slider=5",
            "unknown joint `slider` (the driven joints are: crank_joint)",
        ),
        ("total_iterations:slider=5", "applies to the whole analysis"),
        ("peak_force=lots", "not a finite number"),
    ] {
        let r = run(&[t.to_string()]);
        assert_eq!(r.code, 2, "{t}: {}", r.stderr);
        assert!(r.stderr.contains(needle), "{t}: {}", r.stderr);
        assert!(!d.join("out.json").exists(), "{t}: no report on bad input");
    }
}

#[test]
fn thresholds_parse() {
    let t: Threshold = "mean_friction_power = 100".parse().unwrap();
    assert_eq!(
        (t.metric, t.joint, t.limit),
        (Metric::MeanFrictionPower, None, 100.0)
    );
    assert!("peak_force".parse::<Threshold>().is_err());
    for m in Metric::ALL {
        assert_eq!(m.name().parse::<Metric>().unwrap(), m);
    }
}

#[test]
fn input_errors_keep_their_plain_first_line_off_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("s.json"),
        "{\n  \"drive\": {\"joint\": \"crank_joint\", \"speed\": \"2000rpmm\", \"step\": \"5deg\", \"steps\": 3}\n}\n",
    )
    .unwrap();
    let urdf = robot("slider_crank.urdf");
    let r = tribo(d, &["analyse", &urdf, "--scenario", "s.json"]);
    assert_eq!(r.code, 2);
    assert_eq!(
        r.stderr,
        "s.json:2:46: `drive.speed`: unknown unit `rpmm` in `2000rpmm`; use one of rad, deg, rev, m, cm, mm, rad/s, deg/s, rpm, rev/s, m/s, cm/s, mm/s, s, ms\n"
    );
}
