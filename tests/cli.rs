//! The command line as a user meets it (contract `/work/shared/spec/interface.md` §3 and §4):
//! the three output formats and their structure, the analysis flags, `tribo check`, and every exit
//! code with its message (`file:line:col: ` where the input has a position, the sample where a
//! solution fails). Nothing here uses the library: the binary is run and its output read back.
//!
//! Fixtures live in `tests/fixtures/cli/`; the commands run in that directory with relative file
//! names, so that messages read `negative_mu.urdf:10:39: ...` exactly. The shipped robots are passed
//! by absolute path.

use assert_cmd::Command;
use serde_json::Value;
use std::collections::BTreeSet;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use tempfile::TempDir;

// ------------------------------------------------------------------------------------------------
// Running the binary
// ------------------------------------------------------------------------------------------------

fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The directory of this file's fixtures, where every command runs.
fn fixtures() -> PathBuf {
    manifest_dir().join("tests/fixtures/cli")
}

/// A shipped file under `robots/`, as an absolute path.
fn robot(name: &str) -> String {
    manifest_dir()
        .join("robots")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn slider_crank() -> String {
    robot("slider_crank.urdf")
}

fn slider_crank_scenario() -> String {
    robot("slider_crank.json")
}

/// What one run of `tribo` produced.
struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

/// Runs `tribo ARGS` in the fixtures directory. Never a panic, whatever the outcome.
fn tribo<I, S>(args: I) -> Run
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let args: Vec<_> = args.into_iter().map(|a| a.as_ref().to_owned()).collect();
    let out = Command::cargo_bin("tribo")
        .expect("the tribo binary is built")
        .current_dir(fixtures())
        .args(&args)
        .output()
        .expect("tribo runs");
    let run = Run {
        code: out
            .status
            .code()
            .unwrap_or_else(|| panic!("tribo {args:?} was killed by a signal")),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(
        !run.stderr.contains("panicked") && !run.stdout.contains("panicked"),
        "tribo {args:?} panicked:\n{}",
        run.stderr
    );
    run
}

/// A run that must succeed.
fn ok<I, S>(args: I) -> Run
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let args: Vec<_> = args.into_iter().map(|a| a.as_ref().to_owned()).collect();
    let run = tribo(&args);
    assert_eq!(
        run.code, 0,
        "tribo {args:?} failed with exit code {}:\n{}",
        run.code, run.stderr
    );
    run
}

/// A run that must fail with `code`, its message starting with `prefix` (a `file:line:col: `, or
/// `error: ` / `no solution: `) and holding each of `words`. A failed run prints no report.
fn fails<I, S>(args: I, code: i32, prefix: &str, words: &[&str]) -> Run
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let args: Vec<_> = args.into_iter().map(|a| a.as_ref().to_owned()).collect();
    let run = tribo(&args);
    assert_eq!(
        run.code, code,
        "tribo {args:?}: expected exit code {code}, got {}\nstdout:\n{}\nstderr:\n{}",
        run.code, run.stdout, run.stderr
    );
    assert!(
        run.stderr.starts_with(prefix),
        "tribo {args:?}: the message should start with `{prefix}`:\n{}",
        run.stderr
    );
    for w in words {
        assert!(
            run.stderr.contains(w),
            "tribo {args:?}: the message should mention `{w}`:\n{}",
            run.stderr
        );
    }
    assert!(
        run.stdout.trim().is_empty(),
        "tribo {args:?} failed but printed on stdout:\n{}",
        run.stdout
    );
    run
}

fn json(run: &Run) -> Value {
    serde_json::from_str(&run.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}):\n{}", run.stdout))
}

/// The shipped slider-crank's JSON report with extra flags.
fn slider_crank_report(extra: &[&str]) -> Value {
    let mut args = vec![
        "analyse".to_string(),
        slider_crank(),
        "--scenario".into(),
        slider_crank_scenario(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    json(&ok(&args))
}

/// Names of the joints and loop joints of a URDF, in file order, read from its text.
fn urdf_joint_names(path: &str) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("the URDF reads");
    let mut names = Vec::new();
    for line in text.lines() {
        let line = line.trim_start();
        for opening in ["<joint name=\"", "<tribo:loop_joint name=\""] {
            if let Some(rest) = line.strip_prefix(opening) {
                names.push(rest[..rest.find('"').expect("a closing quote")].to_string());
            }
        }
    }
    names
}

fn keys(v: &Value) -> BTreeSet<&str> {
    v.as_object()
        .unwrap_or_else(|| panic!("not an object: {v}"))
        .keys()
        .map(String::as_str)
        .collect()
}

fn set<'a>(items: &[&'a str]) -> BTreeSet<&'a str> {
    items.iter().copied().collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// An array of three finite numbers.
fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    assert_eq!(a.len(), 3, "not a 3-vector: {v}");
    [num(&a[0]), num(&a[1]), num(&a[2])]
}

/// Every value in the document is a finite number, a string, a boolean, an array or an object:
/// no `null` (serde_json writes NaN and infinities as null).
fn assert_no_null(v: &Value, path: &str) {
    match v {
        Value::Null => panic!("null (NaN or infinite?) at {path}"),
        Value::Number(n) => assert!(
            n.as_f64().is_some_and(f64::is_finite),
            "not finite at {path}: {n}"
        ),
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                assert_no_null(item, &format!("{path}[{i}]"));
            }
        }
        Value::Object(map) => {
            for (k, item) in map {
                assert_no_null(item, &format!("{path}.{k}"));
            }
        }
        Value::String(_) | Value::Bool(_) => {}
    }
}

// ------------------------------------------------------------------------------------------------
// 1. Output formats on the shipped slider-crank
// ------------------------------------------------------------------------------------------------

/// The keys of a report step that contract §4 fixes.
const STEP_KEYS: &[&str] = &[
    "index",
    "time",
    "drive_positions",
    "drive_efforts",
    "joints",
    "iterations",
    "residual",
    "flags",
];

/// Report extensions a step may carry besides (the contract allows additions): always
/// `frictionless_drive_efforts`; `links` only with `--link-states`.
const STEP_EXTENSIONS: &[&str] = &["frictionless_drive_efforts"];

/// The contract's §4 structure on every step: each fixed key with its type, and nothing else but
/// the known extensions (an unknown key fails, so that a new one is added here knowingly).
fn assert_report_structure(report: &Value, method: &str, joints: &[String], samples: usize) {
    assert_eq!(
        keys(report),
        set(&["schema", "model", "method", "steps", "summary"])
    );
    assert_eq!(report["schema"], "tribo.report/1");
    assert_eq!(report["model"], "planar");
    assert_eq!(report["method"], method);
    let steps = report["steps"].as_array().expect("steps is an array");
    assert_eq!(steps.len(), samples);
    let joint_set: BTreeSet<&str> = joints.iter().map(String::as_str).collect();
    let mut iterations = 0;
    for (i, step) in steps.iter().enumerate() {
        let present = keys(step);
        for k in STEP_KEYS {
            assert!(present.contains(k), "step {i}: no `{k}`");
        }
        for k in &present {
            assert!(
                STEP_KEYS.contains(k) || STEP_EXTENSIONS.contains(k),
                "step {i}: unexpected key `{k}`"
            );
        }
        if let Some(e) = step.get("frictionless_drive_efforts") {
            assert_eq!(keys(e), set(&["crank_joint"]), "step {i}");
            num(&e["crank_joint"]);
        }
        assert_eq!(step["index"].as_u64(), Some(i as u64), "step {i}");
        assert!(num(&step["time"]) >= 0.0, "step {i}");
        assert_eq!(keys(&step["drive_positions"]), set(&["crank_joint"]));
        assert_eq!(keys(&step["drive_efforts"]), set(&["crank_joint"]));
        num(&step["drive_positions"]["crank_joint"]);
        num(&step["drive_efforts"]["crank_joint"]);
        assert_eq!(keys(&step["joints"]), joint_set, "step {i}: every joint");
        for (name, j) in step["joints"].as_object().unwrap() {
            // The contract's keys, plus the extension `friction_range` exactly where the joint is
            // flagged at rest.
            let at_rest = step["flags"]
                .as_array()
                .unwrap()
                .iter()
                .any(|f| f.as_str() == Some(&format!("zero_relative_velocity:{name}")));
            let mut expected = vec!["force", "moment", "friction", "relative_velocity"];
            if at_rest {
                expected.push("friction_range");
                let r = j["friction_range"].as_array().unwrap();
                assert!(
                    r.len() == 2 && num(&r[0]) <= num(&r[1]),
                    "step {i}, joint {name}"
                );
            }
            assert_eq!(keys(j), set(&expected), "step {i}, joint {name}");
            let f = vec3(&j["force"]);
            let m = vec3(&j["moment"]);
            // Planar in the world xy plane: forces in the plane, moments about z.
            assert_eq!(f[2], 0.0, "step {i}, joint {name}: force {f:?}");
            assert_eq!(
                [m[0], m[1]],
                [0.0, 0.0],
                "step {i}, joint {name}: moment {m:?}"
            );
            num(&j["friction"]);
            num(&j["relative_velocity"]);
        }
        iterations += step["iterations"]
            .as_u64()
            .unwrap_or_else(|| panic!("step {i}: iterations is not a count"));
        assert!(num(&step["residual"]) >= 0.0, "step {i}");
        for flag in step["flags"].as_array().expect("flags is an array") {
            assert!(flag.is_string(), "step {i}: flag {flag}");
        }
    }
    let summary = &report["summary"];
    assert_eq!(
        keys(summary),
        set(&["samples", "total_iterations", "solve_seconds", "warnings"])
    );
    assert_eq!(summary["samples"].as_u64(), Some(samples as u64));
    assert_eq!(summary["total_iterations"].as_u64(), Some(iterations));
    assert!(num(&summary["solve_seconds"]) >= 0.0);
    for w in summary["warnings"]
        .as_array()
        .expect("warnings is an array")
    {
        assert_eq!(keys(w), set(&["code", "message"]), "warning {w}");
        assert!(w["code"].is_string() && w["message"].is_string(), "{w}");
    }
    assert_no_null(report, "report");
}

/// A fully driven tree (the shipped arm) takes the fast path under every method: the report says
/// so (extension `summary.dynamics`) and no sample iterates; a mechanism with loops does not.
#[test]
fn a_fully_driven_tree_takes_the_fast_path() {
    for method in ["newton", "paper", "fixed-point"] {
        let report = json(&ok([
            "analyse",
            &robot("arm6.urdf"),
            "--scenario",
            &robot("arm6.json"),
            "--format",
            "json",
            "--method",
            method,
        ]));
        assert_eq!(report["model"], "spatial");
        assert_eq!(report["method"], method);
        assert_eq!(report["summary"]["dynamics"], "tree", "{method}");
        assert_eq!(report["summary"]["total_iterations"], 0, "{method}");
        let steps = report["steps"].as_array().unwrap();
        assert_eq!(steps.len(), 101);
        // Friction is on, and the efforts include it.
        let moving = &steps[50];
        let f = num(&moving["joints"]["elbow"]["friction"]);
        assert!(f != 0.0);
        let with = num(&moving["drive_efforts"]["elbow"]);
        let without = num(&moving["frictionless_drive_efforts"]["elbow"]);
        assert!((with - (without - f)).abs() <= 1e-9 * with.abs().max(1.0));
    }
    let looped = json(&ok([
        "analyse",
        &robot("rsur.urdf"),
        "--scenario",
        &robot("rsur.json"),
        "--format",
        "json",
    ]));
    assert!(looped["summary"].get("dynamics").is_none());
}

#[test]
fn json_report_has_the_contract_structure() {
    let report = slider_crank_report(&["--format", "json"]);
    let joints = urdf_joint_names(&slider_crank());
    assert_eq!(joints, ["crank_joint", "crank_pin", "slider", "piston_pin"]);
    assert_report_structure(&report, "newton", &joints, 72);
    let steps = report["steps"].as_array().unwrap();
    // Time from 0; 5° steps at 2000 rpm.
    assert_eq!(num(&steps[0]["time"]), 0.0);
    let dt = 5f64.to_radians() / (2000.0 * std::f64::consts::TAU / 60.0);
    for (k, s) in steps.iter().enumerate() {
        let t = num(&s["time"]);
        assert!((t - k as f64 * dt).abs() < 1e-12, "step {k}: time {t}");
        let p = num(&s["drive_positions"]["crank_joint"]);
        assert!(
            (p - (k as f64 * 5.0).to_radians()).abs() < 1e-12,
            "step {k}: drive position {p}"
        );
    }
    // The loop joint carries the gas force: a reaction of kN, not zero.
    let peak = steps
        .iter()
        .map(|s| vec3(&s["joints"]["piston_pin"]["force"])[0].abs())
        .fold(0.0, f64::max);
    assert!(peak > 1000.0, "piston pin force peaks at {peak} N");
}

#[test]
fn default_format_off_a_terminal_is_json() {
    // assert_cmd captures stdout through a pipe: not a terminal.
    let default = slider_crank_report(&[]);
    let explicit = slider_crank_report(&["--format", "json"]);
    assert_eq!(default["schema"], "tribo.report/1");
    let steps = |r: &Value| r["steps"].clone();
    assert_eq!(steps(&default), steps(&explicit));
}

#[test]
fn csv_report_has_units_and_finite_cells() {
    let run = ok([
        "analyse".to_string(),
        slider_crank(),
        "--scenario".into(),
        slider_crank_scenario(),
        "--format".into(),
        "csv".into(),
    ]);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(lines.len(), 73, "a header and 72 rows:\n{}", run.stdout);
    let header: Vec<&str> = lines[0].split(',').collect();
    // Units in brackets on every physical column; the counts and the flags have none.
    let unitless = ["index", "iterations", "residual", "flags"];
    for h in &header {
        if unitless.contains(h) {
            continue;
        }
        let open = h
            .find('[')
            .unwrap_or_else(|| panic!("column `{h}` has no [unit]"));
        assert!(
            h.ends_with(']') && open + 2 < h.len(),
            "column `{h}` has no [unit]"
        );
    }
    for expected in [
        "time[s]",
        "crank_joint.position[rad]",
        "crank_joint.effort[N*m]",
        "crank_pin.friction[N*m]",
        "slider.friction[N]",
        "slider.relative_velocity[m/s]",
        "piston_pin.relative_velocity[rad/s]",
    ] {
        assert!(
            header.contains(&expected),
            "no column {expected}: {header:?}"
        );
    }
    for joint in urdf_joint_names(&slider_crank()) {
        for q in ["force_x[N]", "force_y[N]", "moment_z[N*m]"] {
            let col = format!("{joint}.{q}");
            assert!(header.contains(&col.as_str()), "no column {col}");
        }
    }
    let flags = header.iter().position(|h| *h == "flags");
    for (r, line) in lines[1..].iter().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(
            cells.len(),
            header.len(),
            "row {r} has {} cells, the header {}: {line}",
            cells.len(),
            header.len()
        );
        for (c, cell) in cells.iter().enumerate() {
            if Some(c) == flags {
                continue;
            }
            let v: f64 = cell
                .parse()
                .unwrap_or_else(|_| panic!("row {r}, column {}: `{cell}`", header[c]));
            assert!(v.is_finite(), "row {r}, column {}: {v}", header[c]);
        }
        assert_eq!(cells[0].parse::<usize>().ok(), Some(r), "index of row {r}");
    }
    let time = header.iter().position(|h| *h == "time[s]").unwrap();
    assert_eq!(
        lines[1].split(',').nth(time).unwrap().parse::<f64>(),
        Ok(0.0)
    );
}

#[test]
fn table_report_is_readable() {
    let run = ok([
        "analyse".to_string(),
        slider_crank(),
        "--scenario".into(),
        slider_crank_scenario(),
        "--format".into(),
        "table".into(),
    ]);
    assert!(
        !run.stdout.trim_start().starts_with('{'),
        "a table, not JSON"
    );
    assert!(run.stdout.lines().count() >= 73, "{}", run.stdout);
    let head = run.stdout.lines().next().unwrap();
    for joint in urdf_joint_names(&slider_crank()) {
        assert!(head.contains(&joint), "the header names {joint}: {head}");
    }
    assert!(run.stdout.contains("72 samples"), "{}", run.stdout);
    assert!(run.stdout.contains("newton"), "{}", run.stdout);
}

#[test]
fn output_file_is_written_and_stdout_stays_empty() {
    let dir = TempDir::new().unwrap();
    for (format, name) in [
        ("json", "report.json"),
        ("csv", "report.csv"),
        ("table", "report.txt"),
    ] {
        let path = dir.path().join(name);
        let run = ok([
            "analyse".to_string(),
            slider_crank(),
            "--scenario".into(),
            slider_crank_scenario(),
            "--format".into(),
            format.into(),
            "--output".into(),
            path.to_string_lossy().into_owned(),
        ]);
        assert!(
            run.stdout.is_empty(),
            "--output {format}: stdout:\n{}",
            run.stdout
        );
        let text = std::fs::read_to_string(&path).expect("the report file is written");
        match format {
            "json" => {
                let v: Value = serde_json::from_str(&text).expect("the file is JSON");
                assert_eq!(v["steps"].as_array().map(Vec::len), Some(72));
            }
            "csv" => assert_eq!(text.lines().count(), 73),
            _ => assert!(text.contains("crank_pin")),
        }
    }
    // Without --format, a file gets JSON too.
    let path = dir.path().join("default.out");
    let run = ok([
        "analyse".to_string(),
        slider_crank(),
        "--scenario".into(),
        slider_crank_scenario(),
        "-o".into(),
        path.to_string_lossy().into_owned(),
    ]);
    assert!(run.stdout.is_empty());
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["schema"], "tribo.report/1");
}

// ------------------------------------------------------------------------------------------------
// 2. --method, --tol, --link-states
// ------------------------------------------------------------------------------------------------

fn max_residual(report: &Value) -> f64 {
    report["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| num(&s["residual"]))
        .fold(0.0, f64::max)
}

fn efforts(report: &Value) -> Vec<f64> {
    report["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| num(&s["drive_efforts"]["crank_joint"]))
        .collect()
}

#[test]
fn each_method_solves_to_the_same_answer() {
    let joints = urdf_joint_names(&slider_crank());
    let reference = slider_crank_report(&["--method", "newton"]);
    for method in ["newton", "paper", "fixed-point"] {
        let report = slider_crank_report(&["--method", method]);
        assert_report_structure(&report, method, &joints, 72);
        let r = max_residual(&report);
        assert!(
            r <= 1e-10,
            "--method {method}: residual {r} above the default tolerance"
        );
        for (k, (a, b)) in efforts(&reference).iter().zip(efforts(&report)).enumerate() {
            assert!(
                (a - b).abs() <= 1e-6 * a.abs().max(1.0),
                "--method {method}, sample {k}: effort {b} vs newton {a}"
            );
        }
    }
}

#[test]
fn tolerance_bounds_the_residual() {
    let total = |r: &Value| r["summary"]["total_iterations"].as_u64().unwrap();
    for method in ["newton", "paper"] {
        let loose = slider_crank_report(&["--method", method, "--tol", "1e-3"]);
        let tight = slider_crank_report(&["--method", method, "--tol", "1e-12"]);
        assert!(
            max_residual(&loose) <= 1e-3,
            "{method}: {}",
            max_residual(&loose)
        );
        assert!(
            max_residual(&tight) <= 1e-12,
            "{method}: {}",
            max_residual(&tight)
        );
        assert!(
            total(&loose) <= total(&tight),
            "{method}: {} iterations at 1e-3, {} at 1e-12",
            total(&loose),
            total(&tight)
        );
        if method == "paper" {
            // A linearly converging method needs visibly more iterations for 9 more digits.
            assert!(total(&loose) < total(&tight));
        }
    }
    for bad in [
        &["--tol", "0"][..],
        &["--tol", "1"],
        &["--tol=-1e-3"],
        &["--tol", "nan"],
        &["--tol", "inf"],
    ] {
        fails(slider_crank_with(bad), 2, "error: ", &["--tol", "(0, 1)"]);
    }
    fails(
        slider_crank_with(&["--tol", "tiny"]),
        2,
        "error: ",
        &["--tol", "tiny"],
    );
}

#[test]
fn link_states_only_when_asked() {
    let plain = slider_crank_report(&[]);
    for step in plain["steps"].as_array().unwrap() {
        assert!(step.get("links").is_none(), "links without --link-states");
    }
    let report = slider_crank_report(&["--link-states"]);
    assert_no_null(&report, "report");
    let omega = 2000.0 * std::f64::consts::TAU / 60.0;
    for (k, step) in report["steps"].as_array().unwrap().iter().enumerate() {
        let links = &step["links"];
        assert_eq!(keys(links), set(&["crank", "rod", "piston"]), "step {k}");
        for (name, l) in links.as_object().unwrap() {
            assert_eq!(
                keys(l),
                set(&[
                    "com",
                    "velocity",
                    "acceleration",
                    "angular_velocity",
                    "angular_acceleration"
                ]),
                "step {k}, link {name}"
            );
            for q in keys(l) {
                vec3(&l[q]);
            }
        }
        // The crank's centre of mass turns on a 3.81 cm circle at the drive speed; the piston
        // slides on the x axis without turning.
        let theta = (k as f64 * 5.0).to_radians();
        let com = vec3(&links["crank"]["com"]);
        assert!(
            (com[0] - 0.0381 * theta.cos()).abs() < 1e-9,
            "step {k}: {com:?}"
        );
        assert!(
            (com[1] - 0.0381 * theta.sin()).abs() < 1e-9,
            "step {k}: {com:?}"
        );
        let w = vec3(&links["crank"]["angular_velocity"]);
        assert!((w[2] - omega).abs() < 1e-9, "step {k}: {w:?}");
        assert_eq!(vec3(&links["piston"]["com"])[1], 0.0, "step {k}");
        assert_eq!(
            vec3(&links["piston"]["angular_velocity"])[2],
            0.0,
            "step {k}"
        );
    }
}

// ------------------------------------------------------------------------------------------------
// 3. tribo check
// ------------------------------------------------------------------------------------------------

/// The line of `out` that lists joint `name`, and the line after it (its friction).
fn joint_lines<'a>(out: &'a str, name: &str) -> (&'a str, &'a str) {
    let lines: Vec<&str> = out.lines().collect();
    let i = lines
        .iter()
        .position(|l| l.trim_start().starts_with(&format!("{name} ")))
        .unwrap_or_else(|| panic!("joint {name} is not listed:\n{out}"));
    (lines[i], lines.get(i + 1).copied().unwrap_or(""))
}

#[test]
fn check_the_slider_crank() {
    let out = ok(["check".to_string(), slider_crank()]).stdout;
    for expected in [
        "planar",
        "degrees of freedom: 1",
        "bodies (3",
        "joints (3)",
        "loop joints (1)",
    ] {
        assert!(out.contains(expected), "`{expected}` missing:\n{out}");
    }
    for body in ["crank", "rod", "piston"] {
        assert!(
            out.lines()
                .any(|l| l.trim_start().starts_with(body) && l.contains("mass")),
            "body {body} missing:\n{out}"
        );
    }
    for joint in ["crank_joint", "crank_pin", "piston_pin"] {
        let (line, friction) = joint_lines(&out, joint);
        assert!(line.contains("axis [0.000, 0.000, 1.000]"), "{line}");
        for word in [
            "mu 0.3 (tag)",
            "pin_radius 0.025 m (tag)",
            "model friction_circle",
        ] {
            assert!(
                friction.contains(word),
                "{joint}: `{word}` missing: {friction}"
            );
        }
    }
    let (line, friction) = joint_lines(&out, "slider");
    assert!(
        line.contains("prismatic") && line.contains("ground -> piston"),
        "{line}"
    );
    assert!(friction.contains("mu 0.3 (tag)"), "{friction}");
    assert!(friction.contains("reaction_arm"), "{friction}");
    // The loop joint is listed under "loop joints", after the tree joints.
    let loops = out.find("loop joints").unwrap();
    assert!(out[loops..].contains("piston_pin"));
    assert!(!out[loops..].contains("crank_pin"));
    // With the scenario: its samples and drive.
    let out = ok([
        "check".to_string(),
        slider_crank(),
        "--scenario".into(),
        slider_crank_scenario(),
    ])
    .stdout;
    assert!(
        out.contains("72 samples") && out.contains("drives crank_joint"),
        "{out}"
    );
}

#[test]
fn check_the_four_bar() {
    let out = ok(["check".to_string(), robot("four_bar.urdf")]).stdout;
    for expected in [
        "planar",
        "degrees of freedom: 1",
        "bodies (3",
        "joints (3)",
        "loop joints (1)",
    ] {
        assert!(out.contains(expected), "`{expected}` missing:\n{out}");
    }
    for body in ["crank", "coupler", "rocker"] {
        assert!(out.contains(body), "body {body} missing:\n{out}");
    }
    for joint in urdf_joint_names(&robot("four_bar.urdf")) {
        let (_, friction) = joint_lines(&out, &joint);
        for word in [
            "mu 0.2 (tag)",
            "pin_radius 0.01 m (tag)",
            "model friction_circle",
        ] {
            assert!(
                friction.contains(word),
                "{joint}: `{word}` missing: {friction}"
            );
        }
    }
    assert!(out[out.find("loop joints").unwrap()..].contains("rocker_pin"));
}

#[test]
fn check_names_geometry_as_the_source() {
    let out = ok(["check", "pin_from_geometry.urdf"]).stdout;
    assert!(out.contains("degrees of freedom: 2"), "{out}");
    let (_, friction) = joint_lines(&out, "hinge");
    assert!(friction.contains("mu 0.2 (tag)"), "{friction}");
    assert!(
        friction.contains("pin_radius 0.012 m (geometry: collision cylinder #1 of link arm)"),
        "{friction}"
    );
    let (_, friction) = joint_lines(&out, "guide");
    assert!(
        friction.contains("reaction_arm 0.08 m (geometry"),
        "{friction}"
    );
    assert!(friction.contains("preload 0.5"), "{friction}");
}

// ------------------------------------------------------------------------------------------------
// 4. Exit codes: bad URDF input (2, at file:line:col)
// ------------------------------------------------------------------------------------------------

/// Each class of bad URDF: (file, line, column, key words of the message).
const BAD_URDF: &[(&str, u32, u32, &[&str])] = &[
    (
        "unknown_link.urdf",
        13,
        12,
        &["hinge", "unknown child link", "armm"],
    ),
    (
        "two_parents.urdf",
        19,
        5,
        &["link 'b'", "two parents", "j3", "j2", "loop_joint"],
    ),
    ("cycle.urdf", 12, 3, &["cycle", "a -> b -> a", "'ba'"]),
    (
        "negative_mass.urdf",
        7,
        13,
        &["mass must be positive", "-2"],
    ),
    (
        "bad_inertia.urdf",
        8,
        7,
        &["inertia is not physical", "triangle inequality"],
    ),
    ("zero_axis.urdf", 9, 11, &["hinge", "zero axis"]),
    (
        "non_finite.urdf",
        9,
        13,
        &["xyz", "inf", "not a finite number"],
    ),
    (
        "negative_mu.urdf",
        10,
        39,
        &["mu", "must not be negative", "-1"],
    ),
    (
        "misplaced_tag.urdf",
        6,
        5,
        &["tribo:friction", "inside a <joint>"],
    ),
    (
        "unknown_attribute.urdf",
        10,
        30,
        &["unknown attribute 'radius'", "pin_radius"],
    ),
    (
        "no_pin_radius.urdf",
        10,
        5,
        &["hinge", "pin_radius", "collision cylinder"],
    ),
    ("floating.urdf", 6, 22, &["floating", "not supported"]),
    ("garbage.urdf", 1, 1, &["not well-formed XML"]),
];

#[test]
fn bad_urdf_is_reported_at_its_position() {
    for (file, line, col, words) in BAD_URDF {
        let prefix = format!("{file}:{line}:{col}: ");
        fails(["check", file], 2, &prefix, words);
        // `analyse` reads the URDF first: the same message, whatever the drive.
        fails(
            ["analyse", file, "--drive", "hinge=60rpm"],
            2,
            &prefix,
            words,
        );
    }
}

#[test]
fn unreadable_urdf_is_bad_input_not_a_panic() {
    fails(
        ["check", "truncated.urdf"],
        2,
        "truncated.urdf:",
        &["never closed"],
    );
    let dir = TempDir::new().unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_string_lossy().into_owned()
    };
    // Binary garbage after a valid start: the position of the first bad byte.
    let binary = write(
        "binary.urdf",
        b"<robot name=\"x\">\n  \xff\xfe\x00\x89PNG\r\n\x1a\n",
    );
    fails(
        ["check", &binary],
        2,
        &format!("{binary}:2:3: "),
        &["not UTF-8"],
    );
    let empty = write("empty.urdf", b"");
    fails(["check", &empty], 2, &format!("{empty}:1:1: "), &["empty"]);
    let html = write(
        "page.urdf",
        b"<?xml version=\"1.0\"?>\n<html><body/></html>\n",
    );
    fails(
        ["check", &html],
        2,
        &format!("{html}:2:1: "),
        &["<robot>", "html"],
    );
    // A file that is not there: exit 2, and the message names it.
    fails(
        ["check", "no_such_robot.urdf"],
        2,
        "error: ",
        &["no_such_robot.urdf", "cannot read"],
    );
    fails(
        ["analyse", "no_such_robot.urdf", "--drive", "j=1rpm"],
        2,
        "error: ",
        &["no_such_robot.urdf"],
    );
    fails(
        [
            "analyse".to_string(),
            slider_crank(),
            "--scenario".into(),
            "no_such_scenario.json".into(),
        ],
        2,
        "error: ",
        &["no_such_scenario.json", "cannot read"],
    );
}

// ------------------------------------------------------------------------------------------------
// 4. Exit codes: bad scenarios and flags (2)
// ------------------------------------------------------------------------------------------------

fn on_slider_crank(scenario: &str) -> [Vec<String>; 2] {
    let args = |cmd: &str| {
        vec![
            cmd.to_string(),
            slider_crank(),
            "--scenario".into(),
            scenario.into(),
        ]
    };
    [args("analyse"), args("check")]
}

#[test]
fn scenario_naming_an_unknown_joint() {
    for args in on_slider_crank("unknown_joint.json") {
        fails(
            &args,
            2,
            "unknown_joint.json:5:14: ",
            &["unknown joint", "`crank`", "crank_joint"],
        );
    }
    // The same from the command line, without a position.
    fails(
        [
            "analyse".to_string(),
            slider_crank(),
            "--drive".into(),
            "nope=2000rpm".into(),
        ],
        2,
        "error: ",
        &["unknown joint", "`nope`"],
    );
}

#[test]
fn scenario_load_on_an_unknown_link() {
    for args in on_slider_crank("unknown_load_link.json") {
        fails(
            &args,
            2,
            "unknown_load_link.json:7:14: ",
            &["unknown link", "`pistn`", "piston"],
        );
    }
}

#[test]
fn scenario_with_a_bad_unit() {
    for args in on_slider_crank("bad_unit.json") {
        fails(
            &args,
            2,
            "bad_unit.json:5:14: ",
            &["drive.speed", "unknown unit", "`rpmm`", "rpm"],
        );
    }
    fails(
        [
            "analyse".to_string(),
            slider_crank(),
            "--drive".into(),
            "crank_joint=2000rpmm".into(),
        ],
        2,
        "error: ",
        &["--drive", "unknown unit", "`rpmm`"],
    );
}

#[test]
fn scenario_with_a_unit_of_the_wrong_dimension() {
    // "0.5m/s" for the crank. The message points at the drive's line (at the joint's name).
    for args in on_slider_crank("wrong_dimension.json") {
        fails(
            &args,
            2,
            "wrong_dimension.json:4:",
            &["crank_joint", "angular speed"],
        );
    }
    fails(
        [
            "analyse".to_string(),
            slider_crank(),
            "--drive".into(),
            "crank_joint=0.5m/s".into(),
        ],
        2,
        "error: ",
        &["crank_joint", "angular speed"],
    );
}

#[test]
fn under_driven_mechanism() {
    let out = ok(["check", "double_pendulum.urdf"]).stdout;
    assert!(out.contains("degrees of freedom: 2"), "{out}");
    for cmd in ["analyse", "check"] {
        fails(
            [
                cmd,
                "double_pendulum.urdf",
                "--scenario",
                "double_pendulum.json",
            ],
            2,
            "double_pendulum.json:4:12: ",
            &["2 degrees of freedom", "drives 1", "shoulder"],
        );
    }
    fails(
        ["analyse", "double_pendulum.urdf", "--drive", "elbow=10rpm"],
        2,
        "error: ",
        &["2 degrees of freedom", "drives 1", "elbow"],
    );
}

#[test]
fn spatial_mechanism_must_be_fully_driven() {
    // `check` describes it as spatial; `analyse` with one drive for its two freedoms is refused
    // with the count (the spatial model exists: the contract's drive rule applies).
    let out = ok(["check", "spatial.urdf"]).stdout;
    assert!(out.contains("spatial") && out.contains("j_roll"), "{out}");
    fails(
        ["analyse", "spatial.urdf", "--drive", "j_yaw=60rpm"],
        2,
        "error: ",
        &["2 degrees of freedom", "j_yaw"],
    );
    // The planar slider-crank analysed with the spatial model: redundant, and said so.
    let run = ok([
        "analyse".to_string(),
        slider_crank(),
        "--scenario".into(),
        slider_crank_scenario(),
        "--model".into(),
        "spatial".into(),
        "--format".into(),
        "json".into(),
    ]);
    let report: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(report["model"], "spatial");
    assert!(report["summary"]["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w["code"] == "redundant_constraints"));
}

#[test]
fn usage_errors() {
    fails(["analyse"], 2, "error: ", &["<URDF>", "Usage"]);
    fails(
        [
            "analyse".to_string(),
            slider_crank(),
            "--method".into(),
            "bogus".into(),
        ],
        2,
        "error: ",
        &["bogus", "newton", "paper", "fixed-point"],
    );
    fails(
        [
            "analyse".to_string(),
            slider_crank(),
            "--format".into(),
            "xml".into(),
        ],
        2,
        "error: ",
        &["xml", "json"],
    );
    fails(["frobnicate"], 2, "error: ", &["frobnicate"]);
    fails(
        [
            "analyse".to_string(),
            slider_crank(),
            "--no-such-flag".into(),
        ],
        2,
        "error: ",
        &["--no-such-flag"],
    );
    fails([] as [&str; 0], 2, "", &["Usage"]);
    // Nothing to drive.
    fails(
        ["analyse".to_string(), slider_crank()],
        2,
        "error: ",
        &["nothing drives", "--drive"],
    );
    // A report that cannot be written.
    fails(
        [
            "analyse".to_string(),
            slider_crank(),
            "--scenario".into(),
            slider_crank_scenario(),
            "--output".into(),
            "no/such/dir/report.json".into(),
        ],
        2,
        "error: ",
        &["cannot write", "no/such/dir/report.json"],
    );
    // Help and version are not errors.
    assert!(ok(["--help"]).stdout.contains("analyse"));
    assert!(ok(["analyse", "--help"]).stdout.contains("--method"));
    assert!(ok(["--version"]).stdout.contains("tribo"));
}

/// The shipped slider-crank and its scenario with `flags` added.
fn slider_crank_with(flags: &[&str]) -> Vec<String> {
    let mut args = vec![
        "analyse".to_string(),
        slider_crank(),
        "--scenario".into(),
        slider_crank_scenario(),
    ];
    args.extend(flags.iter().map(|s| s.to_string()));
    args
}

#[test]
fn bad_scenario_flags() {
    let cases: &[(&[&str], &[&str])] = &[
        (&["--steps", "0"], &["--steps", "between 1 and"]),
        (&["--step=-5deg"], &["--step", "sign"]),
        (&["--gravity", "1,2"], &["--gravity", "three"]),
        (&["--gravity", "1,x,2"], &["--gravity", "three"]),
        (&["--drive", "crank_joint"], &["--drive", "JOINT=SPEED"]),
        (&["--drive", "crank_joint=0rpm"], &["--drive", "zero"]),
    ];
    for (flags, words) in cases {
        fails(slider_crank_with(flags), 2, "error: ", words);
    }
}

// Regression: a bad `--start` given on the command line was reported at the scenario file's
// position of the drive's joint, as if the file were wrong; it must name `--start` and carry no file
// position.
#[test]
fn bad_start_flag_is_not_blamed_on_the_scenario() {
    fails(
        slider_crank_with(&["--start", "1m"]),
        2,
        "error: ",
        &["--start", "angle"],
    );
}

// ------------------------------------------------------------------------------------------------
// 4. Exit codes: no solution (3, naming the sample)
// ------------------------------------------------------------------------------------------------

#[test]
fn loop_that_cannot_close() {
    fails(
        [
            "analyse".to_string(),
            "four_bar_short_coupler.urdf".into(),
            "--scenario".into(),
            robot("four_bar.json"),
        ],
        3,
        "no solution: ",
        &["sample 0", "cannot assemble", "cannot close"],
    );
}

#[test]
fn crank_longer_than_the_rod_locks_mid_revolution() {
    // Reachable up to 48.59°: the first ten samples (0°…45°) solve, sample 10 (50°) has no assembly.
    let args = |steps: &'static str| {
        [
            "analyse",
            "long_crank.urdf",
            "--drive",
            "crank_joint=60rpm",
            "--step",
            "5deg",
            "--steps",
            steps,
        ]
    };
    let report = json(&ok(args("10")));
    assert_eq!(report["steps"].as_array().map(Vec::len), Some(10));
    assert_no_null(&report, "report");
    fails(
        args("72"),
        3,
        "no solution: ",
        &[
            "sample 10 ",
            "crank_joint = 50.0000°",
            "no assembly",
            "out of reach",
        ],
    );
}

/// The shipped slider-crank with μ = 5 in the slider, in `dir`.
fn self_locking_slider_crank(dir: &Path) -> String {
    let text = std::fs::read_to_string(slider_crank()).unwrap();
    let slider_tag = "<tribo:friction mu=\"0.3\"/>";
    assert_eq!(
        text.matches(slider_tag).count(),
        1,
        "the slider's friction tag"
    );
    let path = dir.join("slider_crank_mu5.urdf");
    std::fs::write(
        &path,
        text.replace(slider_tag, "<tribo:friction mu=\"5\"/>"),
    )
    .unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn self_locking_slider_has_no_solution() {
    // With μ = 5 the slider jams between 30° and 35°: past the point where the friction-augmented
    // matrix is singular, the friction equations have no solution at all (checked independently:
    // the slider's friction would have to exceed what its own normal force allows). The
    // analyser must stop at sample 7 (35°) with exit code 3, whichever method.
    let dir = TempDir::new().unwrap();
    let urdf = self_locking_slider_crank(dir.path());
    for method in ["newton", "paper", "fixed-point"] {
        fails(
            [
                "analyse".to_string(),
                urdf.clone(),
                "--scenario".into(),
                slider_crank_scenario(),
                "--method".into(),
                method.into(),
            ],
            3,
            "no solution: ",
            &["sample 7 ", "crank_joint = 35.0000°"],
        );
    }
    // Up to 30° it solves, with the friction of the jamming slider far above the frictionless
    // reactions.
    let report = json(&ok([
        "analyse".to_string(),
        urdf,
        "--scenario".into(),
        slider_crank_scenario(),
        "--steps".into(),
        "7".into(),
    ]));
    assert_no_null(&report, "report");
    assert_eq!(report["steps"].as_array().map(Vec::len), Some(7));
}

// Regression: with μ = 5 in the slider, `--method newton` failed at sample 7 with a generic "did
// not converge ... try --method newton"; past self-locking Newton finds no solution rather than a
// singular matrix, and the message must still name the joint and the cause.
#[test]
fn self_locking_names_the_joint_and_the_cause() {
    let dir = TempDir::new().unwrap();
    let urdf = self_locking_slider_crank(dir.path());
    let run = fails(
        [
            "analyse".to_string(),
            urdf,
            "--scenario".into(),
            slider_crank_scenario(),
            "--method".into(),
            "newton".into(),
        ],
        3,
        "no solution: ",
        &["sample 7 ", "self-locking", "`slider`"],
    );
    assert!(
        !run.stderr.contains("near self-locking") && !run.stderr.contains("try --method newton"),
        "{}",
        run.stderr
    );
}

// The paper's method and the fixed point fall back to Newton where they give up: past true
// self-locking Newton fails too, and the diagnosis is the same as with `--method newton` (not
// "try --method newton", not a number).
#[test]
fn self_locking_is_confirmed_by_newton_for_the_other_methods() {
    let dir = TempDir::new().unwrap();
    let urdf = self_locking_slider_crank(dir.path());
    for method in ["paper", "fixed-point"] {
        let run = fails(
            [
                "analyse".to_string(),
                urdf.clone(),
                "--scenario".into(),
                slider_crank_scenario(),
                "--method".into(),
                method.into(),
            ],
            3,
            "no solution: ",
            &["sample 7 ", "self-locking", "`slider`"],
        );
        assert!(
            !run.stderr.contains("try --method newton") && !run.stderr.contains("diverged"),
            "{method}: {}",
            run.stderr
        );
    }
}

#[test]
fn check_reports_critical_friction_per_joint() {
    let out = ok([
        "check".to_string(),
        slider_crank(),
        "--scenario".into(),
        slider_crank_scenario(),
        "--critical-friction".into(),
    ])
    .stdout;
    assert!(
        out.lines()
            .any(|l| l.trim_start().starts_with("slider ") && l.contains("locks at mu = 3.")),
        "{out}"
    );
    assert!(
        out.lines()
            .any(|l| l.contains("crank_joint") && l.contains("does not lock")),
        "{out}"
    );
    // The flag needs a scenario, and --package-path needs NAME=DIR.
    fails(
        [
            "check".to_string(),
            slider_crank(),
            "--critical-friction".into(),
        ],
        2,
        "error: ",
        &["--scenario"],
    );
    fails(
        [
            "check".to_string(),
            slider_crank(),
            "--package-path".into(),
            "nodir".into(),
        ],
        2,
        "error: ",
        &["NAME=DIR"],
    );
}

/// Regression: the report's maps came out sorted by name (through serde_json's default map),
/// not in URDF order as the report promises ("joints in URDF order").
#[test]
fn report_joints_come_in_urdf_order() {
    let report = slider_crank_report(&["--format", "json"]);
    let order = urdf_joint_names(&slider_crank());
    let steps = report["steps"].as_array().expect("steps");
    for step in [&steps[0], steps.last().expect("a last step")] {
        let joints: Vec<&str> = step["joints"]
            .as_object()
            .expect("joints")
            .keys()
            .map(String::as_str)
            .collect();
        assert_eq!(joints, order, "joint order in the report");
    }
    let top: Vec<&str> = report
        .as_object()
        .expect("report")
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(top.first(), Some(&"schema"), "schema tag first: {top:?}");
}

/// `check` says where every friction parameter came from, defaults included, with units
/// (it once printed `preload 15` and `dynamics: friction 0.3 , damping 0.002` bare, and no
/// source for an untagged `model`).
#[test]
fn check_shows_defaults_and_units() {
    let dir = TempDir::new().unwrap();
    let urdf = dir.path().join("slide.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="slide" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <link name="block"><inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="pivot" type="continuous"><parent link="ground"/><child link="arm"/><axis xyz="0 0 1"/>
    <dynamics friction="0.3" damping="0.002"/>
    <tribo:friction mu="0.2" pin_radius="0.01"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="block"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <tribo:friction mu="0.1" preload="15" stiction_velocity="0.001"/></joint>
</robot>"#,
    )
    .unwrap();
    let out = ok(["check".to_string(), urdf.to_string_lossy().into_owned()]).stdout;
    let (_, pivot) = joint_lines(&out, "pivot");
    for word in [
        "model friction_circle (default)",
        "preload 0 (default)",
        "stiction_velocity 0: exact sign (default)",
    ] {
        assert!(pivot.contains(word), "pivot: `{word}` missing: {pivot}");
    }
    assert!(
        out.contains("dynamics: friction 0.3 N·m, damping 0.002 N·m·s/rad (URDF <dynamics>)"),
        "{out}"
    );
    let (_, slide) = joint_lines(&out, "slide");
    for word in ["preload 15 N (tag)", "stiction_velocity 0.001 m/s (tag)"] {
        assert!(slide.contains(word), "slide: `{word}` missing: {slide}");
    }
}

/// Regression: the arm's frictionless efforts at rest came out as `-0` in CSV (and `-0.0` in
/// JSON), the same number as 0 but read as a sign.
#[test]
fn reports_print_no_negative_zero() {
    for format in ["csv", "json"] {
        let run = ok([
            "analyse",
            &robot("arm6.urdf"),
            "--scenario",
            &robot("arm6.json"),
            "--format",
            format,
        ]);
        let negative_zero = run
            .stdout
            .split(|c: char| c == ',' || c == '\n' || c.is_whitespace() || c == '[' || c == ']')
            .any(|cell| cell == "-0" || cell == "-0.0");
        assert!(!negative_zero, "{format}: a negative zero in the report");
    }
}
