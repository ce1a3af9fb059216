//! `tribo schema report|scenario`: both are valid JSON Schemas (draft 2020-12); real reports from
//! `tribo analyse --format json` validate against the report's; every shipped and fixture
//! scenario gets the same verdict from the scenario's schema as from tribo's reader, and so do a
//! table of small scenarios, valid and not. Also `tribo completions`.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};
use tribo::scenario::read::parse_scenario;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tribo(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("tribo")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

fn schema(which: &str) -> Value {
    let (code, out, err) = tribo(&root(), &["schema", which]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty());
    let v: Value = serde_json::from_str(&out).expect("the schema is JSON");
    assert!(
        jsonschema::meta::is_valid(&v),
        "{which}: not a valid JSON Schema"
    );
    assert_eq!(v, {
        match which {
            "report" => tribo::report::schema::report_schema(),
            _ => tribo::report::schema::scenario_schema(),
        }
    });
    v
}

fn errors(validator: &jsonschema::Validator, v: &Value) -> Vec<String> {
    validator
        .iter_errors(v)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect()
}

fn analyse(dir: &Path, args: &[&str]) -> Value {
    let mut all = vec!["analyse"];
    all.extend(args);
    all.extend(["--format", "json"]);
    let (code, out, err) = tribo(dir, &all);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn real_reports_validate_against_the_report_schema() {
    let validator = jsonschema::validator_for(&schema("report")).unwrap();
    let robots = root().join("robots");
    let r = |n: &str| robots.join(n).to_string_lossy().into_owned();
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("time,crank_joint\n");
    for k in 0..10 {
        let t = 0.01 * k as f64;
        csv.push_str(&format!("{t},{}\n", 20.0 * t + 50.0 * t * t));
    }
    std::fs::write(dir.path().join("t.csv"), csv).unwrap();
    std::fs::write(
        dir.path().join("t.json"),
        r#"{"trajectory": {"csv": "t.csv"}, "gravity": [0, -9.81, 0]}"#,
    )
    .unwrap();
    let reports = [
        analyse(
            dir.path(),
            &[
                &r("slider_crank.urdf"),
                "--scenario",
                &r("slider_crank.json"),
            ],
        ),
        analyse(
            dir.path(),
            &[
                &r("slider_crank.urdf"),
                "--scenario",
                &r("slider_crank.json"),
                "--link-states",
                "--method",
                "paper",
            ],
        ),
        analyse(
            dir.path(),
            &[&r("four_bar.urdf"), "--scenario", &r("four_bar.json")],
        ),
        analyse(
            dir.path(),
            &[&r("slider_crank.urdf"), "--scenario", "t.json"],
        ),
        // Out-of-plane gravity: a report with warnings.
        analyse(
            dir.path(),
            &[
                &r("slider_crank.urdf"),
                "--scenario",
                &r("slider_crank.json"),
                "--gravity",
                "0,-9.81,-1",
                "--steps",
                "3",
            ],
        ),
        // A fully driven tree: the extension `summary.dynamics`.
        analyse(
            dir.path(),
            &[&r("arm6.urdf"), "--scenario", &r("arm6.json")],
        ),
    ];
    assert_eq!(reports[5]["summary"]["dynamics"], "tree");
    assert!(reports[0]["summary"].get("dynamics").is_none());
    assert!(reports[1]["steps"][0]["links"].is_object());
    assert!(!reports[4]["summary"]["warnings"]
        .as_array()
        .unwrap()
        .is_empty());
    for (k, report) in reports.iter().enumerate() {
        let e = errors(&validator, report);
        assert!(e.is_empty(), "report {k}: {e:#?}");
        // What the schema fixes is what tribo reads back.
        let back: tribo::report::Report = serde_json::from_value(report.clone()).unwrap();
        assert_eq!(back.steps.len(), report["steps"].as_array().unwrap().len());
    }
    // And it is not vacuous.
    let mut bad = reports[0].clone();
    bad["schema"] = "tribo.report/2".into();
    assert!(!validator.is_valid(&bad));
    let mut bad = reports[0].clone();
    bad["steps"][0]["joints"]["crank_pin"]["force"] = serde_json::json!([1.0, 2.0]);
    assert!(!validator.is_valid(&bad));
    let mut bad = reports[0].clone();
    bad.as_object_mut().unwrap().remove("summary");
    assert!(!validator.is_valid(&bad));
    let mut bad = reports[0].clone();
    bad["steps"][3]["drive_efforts"]["crank_joint"] = "400 N·m".into();
    assert!(!validator.is_valid(&bad));
    let mut bad = reports[5].clone();
    bad["summary"]["dynamics"] = "fast".into();
    assert!(!validator.is_valid(&bad));
}

/// The reader's verdict on a scenario text (as if the file were in `robots/`, so that the shipped
/// CSV tables are found). Only the reader: names are resolved later, against a mechanism.
fn reader_accepts(text: &str) -> Result<(), String> {
    parse_scenario(text, &root().join("robots/snippet.json"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn every_shipped_and_fixture_scenario_gets_the_readers_verdict() {
    let validator = jsonschema::validator_for(&schema("scenario")).unwrap();
    let mut files = Vec::new();
    for dir in ["robots", "tests/fixtures/scenario", "tests/fixtures/cli"] {
        for entry in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "json") {
                files.push(p);
            }
        }
    }
    assert!(files.len() >= 8, "{files:?}");
    let mut valid = 0;
    for p in &files {
        let text = std::fs::read_to_string(p).unwrap();
        let reader = tribo::scenario::read::read_scenario(p).map(|_| ());
        let v: Value = serde_json::from_str(&text).unwrap();
        let e = errors(&validator, &v);
        assert_eq!(
            reader.is_ok(),
            e.is_empty(),
            "{}: reader {reader:?}, schema {e:#?}",
            p.display()
        );
        valid += usize::from(e.is_empty());
    }
    assert!(valid >= files.len() - 2, "most fixtures are valid input");
    // The shipped ones are all valid.
    for n in ["slider_crank.json", "four_bar.json"] {
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(root().join("robots").join(n)).unwrap())
                .unwrap();
        assert!(validator.is_valid(&v), "{n}");
    }
}

#[test]
fn the_scenario_schema_agrees_with_the_reader() {
    let validator = jsonschema::validator_for(&schema("scenario")).unwrap();
    const D: &str =
        r#""drive": {"joint": "crank_joint", "speed": "2000rpm", "step": "5deg", "steps": 3}"#;
    let with_loads = |loads: &str| format!("{{{D}, \"loads\": [{loads}]}}");
    let cases: Vec<(String, bool)> = vec![
        // Valid.
        (format!("{{{D}}}"), true),
        (format!(r#"{{"schema": "tribo.scenario/1", "description": "x", "gravity": [0, -9.81, 0], {D}}}"#), true),
        (r#"{"drive": {"joint": "j", "speed": -3, "start": "2.5 deg", "step": -0.1, "steps": 1}}"#.into(), true),
        (r#"{"drive": {"joint": "s", "speed": "0.5m/s", "start": "1e-3m", "step": "1cm", "steps": 4}}"#.into(), true),
        (r#"{"drive": {"joint": "j", "speed": "3", "step": "0.1", "steps": 4}}"#.into(), true),
        (with_loads(r#"{"link": "piston", "force": [-5000, 0, 0]}"#), true),
        (with_loads(r#"{"link": "piston", "force": [1, 0, 0], "point": ["5cm", 0, "1mm"]}"#), true),
        (with_loads(r#"{"link": "p", "direction": [-1, 0, 0], "magnitude": {"points": [[0, 1], [90, 2]], "against": "angle", "unit": "deg"}}"#), true),
        (with_loads(r#"{"link": "p", "direction": [-1, 0, 0], "magnitude": {"csv": "slider_crank_pressure.csv", "against": "angle", "unit": "deg", "column": "pressure_Pa", "scale": 0.003, "periodic": true}}"#), true),
        (with_loads(r#"{"link": "p", "direction": [0, 1, 0], "magnitude": {"points": [[0, 1], [10, 2]], "against": "time", "unit": "ms", "periodic": false}}"#), true),
        (with_loads(r#"{"spring": {"a": {"link": "rod", "point": [0.1, 0, 0]}, "b": {"link": "world"}, "stiffness": 400, "rest_length": "30cm", "damping": 5}}"#), true),
        // Invalid.
        (format!(r#"{{"gravty": [0, 0, -9.81], {D}}}"#), false),
        (format!(r#"{{"schema": "tribo.scenario/2", {D}}}"#), false),
        (format!(r#"{{{D}, "trajectory": {{"csv": "slider_crank_pressure.csv"}}}}"#), false),
        (r#"{"gravity": [0, 0, -9.81]}"#.into(), false),
        (r#"[1, 2]"#.into(), false),
        (r#"{"drive": {"joint": "j", "speed": "2000rpmm", "step": "5deg", "steps": 3}}"#.into(), false),
        (r#"{"drive": {"joint": "j", "speed": "5deg", "step": "5deg", "steps": 3}}"#.into(), false),
        (r#"{"drive": {"joint": "j", "speed": 0, "step": "5deg", "steps": 3}}"#.into(), false),
        (r#"{"drive": {"joint": "j", "speed": "2000rpm", "step": 0, "steps": 3}}"#.into(), false),
        (r#"{"drive": {"joint": "j", "speed": "2000rpm", "step": "5rpm", "steps": 3}}"#.into(), false),
        (r#"{"drive": {"joint": "j", "speed": "2000rpm", "step": "5deg", "steps": 0}}"#.into(), false),
        (r#"{"drive": {"joint": "j", "speed": "2000rpm", "step": "5deg", "steps": 2.5}}"#.into(), false),
        (r#"{"drive": {"joint": "j", "speed": "2000rpm", "step": "5deg"}}"#.into(), false),
        (r#"{"drive": {"joint": " ", "speed": "2000rpm", "step": "5deg", "steps": 3}}"#.into(), false),
        (r#"{"drive": {"joint": "j", "sped": "2000rpm", "step": "5deg", "steps": 3}}"#.into(), false),
        (format!(r#"{{"gravity": [0, -9.81], {D}}}"#), false),
        (format!(r#"{{{D}, "loads": {{}}}}"#), false),
        (with_loads(r#"{"link": "p", "force": ["1", 0, 0]}"#), false),
        (with_loads(r#"{"link": "p", "force": [1, 0, 0], "point": ["5deg", 0, 0]}"#), false),
        (with_loads(r#"{"link": "p", "force": [1, 0, 0], "direction": [1, 0, 0]}"#), false),
        (with_loads(r#"{"link": "p", "force": [1, 0, 0], "magnitude": {"points": [[0, 1]], "against": "time"}}"#), false),
        (with_loads(r#"{"link": "p"}"#), false),
        (with_loads(r#"{"link": "p", "magnitude": {"points": [[0, 1]], "against": "time"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [[0, 1]], "csv": "slider_crank_pressure.csv", "against": "angle"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [[0, 1]], "column": "y", "against": "angle"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [[0, 1]], "against": "angle", "unit": "s"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [[0, 1]], "against": "time", "unit": "deg"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [[0, 1]], "against": "distance"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [[0, 1, 2]], "against": "time"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [], "against": "time"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [[0, 1]], "against": "time", "periodic": "yes"}}"#), false),
        (with_loads(r#"{"link": "p", "direction": [1, 0, 0], "magnitude": {"points": [[0, 1]]}}"#), false),
        (with_loads(r#"{"spring": {"a": {"link": "rod"}, "b": {"link": "world"}, "stiffness": 1, "rest_length": 1}, "link": "rod"}"#), false),
        (with_loads(r#"{"spring": {"a": {"link": "rod"}, "b": {"link": "world"}, "stiffness": -1, "rest_length": 1}}"#), false),
        (with_loads(r#"{"spring": {"a": {"link": "rod"}, "b": {"link": "world"}, "stiffness": 1, "rest_length": -1}}"#), false),
        (with_loads(r#"{"spring": {"a": {"point": [0, 0, 0]}, "b": {"link": "world"}, "stiffness": 1, "rest_length": 1}}"#), false),
        (with_loads(r#"{"spring": {"a": {"link": "rod"}, "b": {"link": "world"}, "rest_length": 1}}"#), false),
    ];
    for (text, expect) in &cases {
        let reader = reader_accepts(text);
        assert_eq!(reader.is_ok(), *expect, "reader on {text}: {reader:?}");
        let v: Value = serde_json::from_str(text).unwrap();
        let e = errors(&validator, &v);
        assert_eq!(
            e.is_empty(),
            *expect,
            "schema on {text}: {e:#?} (reader: {reader:?})"
        );
    }
}

#[test]
fn completions_name_every_command() {
    for shell in ["bash", "zsh", "fish"] {
        let (code, out, err) = tribo(&root(), &["completions", shell]);
        assert_eq!(code, 0, "{err}");
        for word in [
            "analyse",
            "check",
            "compare",
            "sweep",
            "schema",
            "fail-above",
            "plot",
        ] {
            assert!(out.contains(word), "{shell}: no `{word}`");
        }
    }
    let (code, _, err) = tribo(&root(), &["completions", "tcsh"]);
    assert_eq!(code, 2);
    assert!(err.contains("invalid value 'tcsh'"), "{err}");
}
