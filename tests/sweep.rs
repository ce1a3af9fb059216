//! Sweeps (`tribo::sweep`, `tribo sweep`): each case equals a single analysis of the modified
//! mechanism or scenario; a case without a solution is a row, not the end of the sweep; bad input
//! stops it with exit 2; the output formats; nothing on stderr off a terminal.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};
use tribo::analysis::{Analysis, Options};
use tribo::model::Mechanism;
use tribo::scenario::{Drive, ForceValue, Load, Scenario};
use tribo::scene::{ModelChoice, Scene};
use tribo::sweep::{run, CaseSummary, Parameter, Sweep, SweepSpec};
use tribo::units::Quantity;

fn robot(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(name)
}

fn slider_crank() -> (Mechanism, Scenario) {
    (
        tribo::urdf::read_urdf(&robot("slider_crank.urdf")).unwrap(),
        tribo::scenario::read::read_scenario(&robot("slider_crank.json")).unwrap(),
    )
}

fn single(mech: Mechanism, scenario: &Scenario) -> CaseSummary {
    let scene = Scene::new(mech, scenario, ModelChoice::Auto).unwrap();
    CaseSummary::of(&Analysis::new(&scene).run(&Options::default()).unwrap())
}

fn sweep(spec: &str, joints: Option<Vec<&str>>) -> Sweep {
    let (mech, scenario) = slider_crank();
    let mut spec: SweepSpec = spec.parse().unwrap();
    spec.joints = joints.map(|j| j.into_iter().map(String::from).collect());
    run(
        &mech,
        &scenario,
        &spec,
        ModelChoice::Auto,
        &Options::default(),
        None,
        &|| {},
    )
    .unwrap()
}

#[test]
fn specs_parse_ranges_lists_and_units() {
    let s: SweepSpec = "mu=0.05:0.5:10".parse().unwrap();
    assert_eq!(s.parameter, Parameter::Mu);
    let v: Vec<f64> = s.values.iter().map(|v| v.value).collect();
    assert_eq!(v.len(), 10);
    assert_eq!((v[0], v[9]), (0.05, 0.5));
    assert!((v[1] - 0.1).abs() < 1e-15);
    assert_eq!(s.values[2].label, "0.15");
    let s: SweepSpec = "speed=500rpm:3000rpm:6".parse().unwrap();
    let labels: Vec<&str> = s.values.iter().map(|v| v.label.as_str()).collect();
    assert_eq!(
        labels,
        ["500rpm", "1000rpm", "1500rpm", "2000rpm", "2500rpm", "3000rpm"]
    );
    assert!((s.values[3].value - 2000.0 * std::f64::consts::PI / 30.0).abs() < 1e-12);
    let s: SweepSpec = "load_scale=0.5,1,1.5".parse().unwrap();
    assert_eq!(s.parameter, Parameter::LoadScale);
    assert_eq!(s.values.len(), 3);
    let s: SweepSpec = "mu=0.2:0.2:1".parse().unwrap();
    assert_eq!(s.values.len(), 1);
    for (bad, needle) in [
        ("friction=0:1:3", "unknown sweep parameter `friction`"),
        ("mu", "expected PARAM=START:END:COUNT"),
        ("mu=0:1:0", "positive integer"),
        ("mu=0:1", "expected START:END:COUNT"),
        ("mu=-0.1:0.3:3", "μ must be ≥ 0"),
        ("mu=0.1deg:0.3:3", "plain numbers"),
        ("speed=5deg:10deg:2", "not a speed"),
        ("speed=0rpm:100rpm:2", "must not be zero"),
        ("load_scale=a:b:3", "not a number"),
    ] {
        let e = bad.parse::<SweepSpec>().unwrap_err();
        assert!(e.contains(needle), "{bad}: {e}");
    }
}

#[test]
fn each_case_is_the_analysis_of_the_modified_model() {
    let (mech, scenario) = slider_crank();
    // μ of every joint with friction.
    let s = sweep("mu=0:0.4:3", None);
    assert_eq!(s.cases.len(), 3);
    for case in &s.cases {
        let mut m = mech.clone();
        for j in &mut m.joints {
            if let Some(f) = &mut j.friction {
                f.mu = case.value;
            }
        }
        assert_eq!(case.outcome.as_ref().unwrap(), &single(m, &scenario));
    }
    let fig = |k: usize| s.cases[k].outcome.as_ref().unwrap().clone();
    assert_eq!(fig(0).mean_friction_power, 0.0, "μ = 0: no friction loss");
    assert_eq!(fig(0).total_iterations, 0);
    assert!(fig(0).peak_drive_effort < fig(1).peak_drive_effort);
    assert!(fig(1).peak_drive_effort < fig(2).peak_drive_effort);
    assert!(fig(1).mean_friction_power < fig(2).mean_friction_power);
    assert_eq!(
        fig(1)
            .peak_force
            .0
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>(),
        ["crank_joint", "crank_pin", "slider", "piston_pin"]
    );

    // Only the listed joints.
    let s = sweep("mu=0.1", Some(vec!["crank_joint", "slider"]));
    let mut m = mech.clone();
    for j in &mut m.joints {
        if j.name == "crank_joint" || j.name == "slider" {
            j.friction.as_mut().unwrap().mu = 0.1;
        }
    }
    assert_eq!(s.cases[0].outcome.as_ref().unwrap(), &single(m, &scenario));

    // The drive speed.
    let s = sweep("speed=1000rpm,2000rpm", None);
    let base = single(mech.clone(), &scenario);
    assert_eq!(s.cases[1].outcome.as_ref().unwrap(), &base);
    let mut slow = scenario.clone();
    if let Drive::Constant { speed, .. } = &mut slow.drive {
        *speed = Quantity {
            value: 1000.0 * std::f64::consts::PI / 30.0,
            dim: speed.dim,
        };
    }
    assert_eq!(
        s.cases[0].outcome.as_ref().unwrap(),
        &single(mech.clone(), &slow)
    );

    // Every load scaled (the gas force is a table).
    let s = sweep("load_scale=1,2", None);
    assert_eq!(s.cases[0].outcome.as_ref().unwrap(), &base);
    let mut heavy = scenario.clone();
    for l in &mut heavy.loads {
        if let Load::Force {
            force: ForceValue::Table(t),
            ..
        } = l
        {
            t.y.iter_mut().for_each(|y| *y *= 2.0);
        }
    }
    assert_eq!(
        s.cases[1].outcome.as_ref().unwrap(),
        &single(mech.clone(), &heavy)
    );
    assert_ne!(s.cases[1].outcome, s.cases[0].outcome);

    // One thread or all: the same rows, in the order of the values.
    let spec: SweepSpec = "mu=0.1:0.5:5".parse().unwrap();
    let one = run(
        &mech,
        &scenario,
        &spec,
        ModelChoice::Auto,
        &Options::default(),
        Some(1),
        &|| {},
    )
    .unwrap();
    let all = run(
        &mech,
        &scenario,
        &spec,
        ModelChoice::Auto,
        &Options::default(),
        None,
        &|| {},
    )
    .unwrap();
    assert_eq!(one, all);
    let count = std::sync::atomic::AtomicUsize::new(0);
    run(
        &mech,
        &scenario,
        &spec,
        ModelChoice::Auto,
        &Options::default(),
        Some(2),
        &|| {
            count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        },
    )
    .unwrap();
    assert_eq!(count.into_inner(), 5, "one tick a case");
}

#[test]
fn a_case_without_solution_is_a_row() {
    let s = sweep("mu=0.1,3,0.2", None);
    assert_eq!(s.failures(), 1);
    assert!(s.cases[0].outcome.is_ok() && s.cases[2].outcome.is_ok());
    let why = s.cases[1].outcome.as_ref().unwrap_err();
    assert!(
        why.contains("self-locking") && why.starts_with("sample "),
        "{why}"
    );
    let mut out = Vec::new();
    s.write_table(&mut out).unwrap();
    let table = String::from_utf8(out).unwrap();
    assert!(table.contains("3 cases, 1 failed"), "{table}");
    assert!(table.contains("mu = 3: sample "), "{table}");
}

fn tribo(args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("tribo")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn the_command_writes_rows_in_each_format() {
    let urdf = robot("slider_crank.urdf").to_string_lossy().into_owned();
    let scen = robot("slider_crank.json").to_string_lossy().into_owned();
    let base = ["sweep", urdf.as_str(), "--scenario", scen.as_str()];
    let with = |extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend(extra);
        tribo(&a)
    };
    // JSON off a terminal by default; nothing on stderr.
    let (code, out, err) = with(&["--param", "mu=0.1:0.3:3"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "no progress bar off a terminal: {err:?}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["schema"], "tribo.sweep/1");
    assert_eq!(v["parameter"], "mu");
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    let lib = sweep("mu=0.1:0.3:3", None);
    for (c, l) in cases.iter().zip(&lib.cases) {
        let f = l.outcome.as_ref().unwrap();
        assert_eq!(c["value"].as_f64().unwrap(), l.value);
        // The binary and this test are compiled separately: equal to rounding.
        let close = |a: &Value, b: f64| (a.as_f64().unwrap() - b).abs() <= 1e-12 * b.abs();
        assert!(close(&c["peak_drive_effort"], f.peak_drive_effort));
        assert!(close(&c["mean_friction_power"], f.mean_friction_power));
        assert!(close(
            &c["peak_force"]["crank_pin"],
            *f.peak_force.get("crank_pin").unwrap()
        ));
        assert!(c["error"].is_null());
    }
    // CSV: a header with units, a row a case.
    let (code, out, _) = with(&["--param", "speed=1000rpm:2000rpm:2", "--format", "csv"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "speed,label,peak_drive_effort[N*m],mean_friction_power[W],crank_joint.peak_force[N],crank_pin.peak_force[N],slider.peak_force[N],piston_pin.peak_force[N],total_iterations,error"
    );
    assert_eq!(lines.len(), 3);
    assert!(lines[2].contains(",2000rpm,"));
    // Table.
    let (code, out, _) = with(&["--param", "load_scale=1", "--format", "table"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("load_scale  peak |effort| [N·m]"), "{out}");
    // A failed case: every row written, then exit 3.
    let (code, out, err) = with(&["--param", "mu=0.1,3", "--format", "json", "--jobs", "1"]);
    assert_eq!(code, 3, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(v["cases"][0]["error"].is_null());
    assert!(v["cases"][1]["error"]
        .as_str()
        .unwrap()
        .contains("self-locking"));
    assert!(v["cases"][1].get("peak_drive_effort").is_none());
    assert_eq!(err, "no solution in 1 of 2 cases (see their rows)\n");
}

#[test]
fn bad_sweeps_are_bad_input() {
    let urdf = robot("slider_crank.urdf").to_string_lossy().into_owned();
    let scen = robot("slider_crank.json").to_string_lossy().into_owned();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("t.csv"),
        "time,crank_joint\n0,0\n0.01,0.1\n0.02,0.2\n",
    )
    .unwrap();
    let traj = dir.path().join("t.json");
    std::fs::write(&traj, r#"{"trajectory": {"csv": "t.csv"}}"#).unwrap();
    let traj = traj.to_string_lossy().into_owned();
    for (args, needle) in [
        (
            vec!["--scenario", &scen, "--param", "nu=0:1:2"],
            "unknown sweep parameter `nu`",
        ),
        (
            vec![
                "--scenario",
                &scen,
                "--param",
                "mu=0.1",
                "--joints",
                "crank",
            ],
            "--joints: unknown joint `crank`",
        ),
        (
            vec![
                "--scenario",
                &scen,
                "--param",
                "speed=1000rpm",
                "--joints",
                "slider",
            ],
            "--joints chooses",
        ),
        (
            vec!["--scenario", &scen, "--param", "speed=-1000rpm"],
            "has not the sign of the drive's step",
        ),
        (
            vec!["--scenario", &scen, "--param", "speed=1m/s"],
            "must be an angular speed",
        ),
        (
            vec!["--scenario", &traj, "--param", "speed=1000rpm"],
            "needs a constant-speed drive",
        ),
        (
            vec!["--scenario", &traj, "--param", "load_scale=2"],
            "has no loads",
        ),
        (
            vec!["--scenario", &scen, "--param", "mu=0.1", "--jobs", "0"],
            "--jobs must be at least 1",
        ),
    ] {
        let mut a = vec!["sweep", urdf.as_str()];
        a.extend(args.iter().copied());
        let (code, out, err) = tribo(&a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(out.is_empty());
        assert!(err.contains(needle), "{a:?}: {err}");
    }
}
