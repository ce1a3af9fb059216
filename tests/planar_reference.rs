//! tribo's report against independent planar references (`scripts/planar_reference.py`).
//!
//! Each directory of `tests/fixtures/reference/` holds a mechanism (`mechanism.urdf`), a scenario
//! (`scenario.json`, possibly with a `trajectory.csv`) and the report a per-body Newton–Euler
//! solution gives (`expected.json`). The script derives that solution from the contract
//! (`/work/shared/spec/interface.md`) and textbook mechanics only: joint-coordinate kinematics with
//! exact derivatives, one force and moment balance per body, the unknowns being every joint's
//! reaction of the parent on the child at the joint origin and the drive effort, the friction laws
//! of contract §1.1 solved by fixed-point iteration. CI does not need Python: the fixtures are
//! committed; regenerate them with `python3 scripts/planar_reference.py`.
//!
//! The features covered, one case each: friction in every joint of a four-bar with both revolute
//! models, a preload, `<dynamics friction damping>`, a loop joint whose axis is −z, an offset load
//! and spring-dampers link–link and link–world (`four_bar_friction`); the default gravity with the
//! mechanism in a vertical plane (root joint rpy = π/2 0 0) and a tabulated load against the crank
//! angle with a direction, periodic, at a negative speed (`four_bar_vertical`); the default gravity
//! out of the plane of an x-y mechanism (`four_bar_default_gravity`); a slider with `reaction_arm`,
//! `preload` and `<dynamics>` carrying a moment (`slider_crank_arm`); a trajectory CSV with and
//! without `.vel`/`.acc` columns starting at t = 0.2 s on a non-uniform grid, with an angle table
//! in revolutions and a time table (evaluated at the report's time, from 0)
//! (`four_bar_trajectory`, `four_bar_trajectory_positions`); a prismatic joint on a turning parent
//! with a tilted axis, the stiction ramp, a fixed joint and a driven joint whose axis is −z
//! and its pin radius from the ground's collision cylinder (`quick_return`); a prismatic drive, a
//! load tabulated against time from a CSV column, pin radii and a reaction arm from collision
//! geometry, a joint with `<dynamics>` only (`slider_driven`); a prismatic loop joint, whose
//! reaction is reported at the child's joint point (`slider_crank_loop`); `--drive`, `--start`,
//! `--step`, `--steps`, `--gravity` overriding the scenario (`four_bar_flags`); a `<mimic>` gear
//! with bearing friction (`four_bar_geared`); a massless link (`quick_return`'s block). Unit strings vary;
//! the four-bar's coupler sits in a parallel plane (a spring-damper's length is then the 3-D
//! distance of its points).
//!
//! Every reported quantity is compared — `time`, `drive_positions`, `drive_efforts`, and per joint
//! `force`, `moment`, `friction`, `relative_velocity` — to 1e-9 relative, scaled by the largest
//! magnitude of that quantity over the trajectory (over the three components for vectors), with
//! each of the three methods; so are the warnings (exactly), the flags (none: no joint is at rest
//! in these cases) and the residual (below `--tol 1e-12`).

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Relative tolerance of every comparison.
const RTOL: f64 = 1e-9;

fn case_dir(case: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/reference")
        .join(case)
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs `tribo analyse mechanism.urdf --scenario scenario.json --format json --method M ARGS` in
/// the case's directory and parses the report (`ARGS`: the case's command-line overrides).
fn analyse(dir: &Path, method: &str, args: &[String]) -> Value {
    let out = Command::cargo_bin("tribo")
        .expect("the tribo binary")
        .current_dir(dir)
        .args(["analyse", "mechanism.urdf", "--scenario", "scenario.json"])
        .args(["--format", "json", "--tol", "1e-12", "--method", method])
        .args(args)
        .output()
        .expect("tribo runs");
    assert!(
        out.status.success(),
        "tribo analyse in {} (method {method}) exited with {:?}:\n{}",
        dir.display(),
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the report is JSON")
}

/// The values of a scalar or a vector quantity at every step, flattened per step.
fn series(steps: &[Value], get: &dyn Fn(&Value) -> &Value, what: &str) -> Vec<Vec<f64>> {
    steps
        .iter()
        .map(|s| {
            let v = get(s);
            match v {
                Value::Array(a) => a
                    .iter()
                    .map(|x| x.as_f64().unwrap_or_else(|| panic!("{what}: not a number")))
                    .collect(),
                _ => vec![v
                    .as_f64()
                    .unwrap_or_else(|| panic!("{what}: not a number: {v}"))],
            }
        })
        .collect()
}

/// The largest magnitude of a quantity over the trajectory.
fn magnitude(steps: &[Value], get: &dyn Fn(&Value) -> &Value, what: &str) -> f64 {
    series(steps, get, what)
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Compares one quantity over the trajectory; returns a description of the worst step when it is
/// off by more than `RTOL` of the largest expected magnitude, or of `floor` when that is larger
/// (a quantity that is identically zero in the reference, such as a pin's reaction moment, is
/// measured against the joint's force times 1 m: its reported value is round-off).
fn compare(
    what: &str,
    expected: &[Value],
    got: &[Value],
    get: &dyn Fn(&Value) -> &Value,
    floor: f64,
) -> Option<String> {
    let e = series(expected, get, what);
    let g = series(got, get, what);
    let scale = magnitude(expected, get, what)
        .max(floor)
        .max(f64::MIN_POSITIVE);
    let mut worst = (0.0, 0, 0);
    for (k, (ek, gk)) in e.iter().zip(&g).enumerate() {
        assert_eq!(ek.len(), gk.len(), "{what} at step {k}: lengths differ");
        for (c, (x, y)) in ek.iter().zip(gk).enumerate() {
            let d = (x - y).abs() / scale;
            if d > worst.0 || d.is_nan() {
                worst = (d, k, c);
            }
        }
    }
    let (d, k, c) = worst;
    (d > RTOL || d.is_nan()).then(|| {
        format!(
            "{what}: step {k} component {c}: expected {:e}, got {:e} (relative {d:.2e} of {scale:e})",
            e[k][c], g[k][c]
        )
    })
}

/// Every reported quantity of `report` against the case's `expected.json`.
fn check_case(case: &str) {
    let dir = case_dir(case);
    let expected = read_json(&dir.join("expected.json"));
    let exp_steps = expected["steps"].as_array().expect("expected steps");
    let args: Vec<String> = expected["args"]
        .as_array()
        .expect("args")
        .iter()
        .map(|a| a.as_str().expect("an argument").to_owned())
        .collect();
    for method in ["newton", "paper", "fixed-point"] {
        let report = analyse(&dir, method, &args);
        let got = report["steps"].as_array().expect("report steps");
        assert_eq!(
            got.len(),
            exp_steps.len(),
            "{case} ({method}): number of steps"
        );
        let mut failures = Vec::new();
        let mut check = |what: String, get: &dyn Fn(&Value) -> &Value, floor: f64| {
            if let Some(f) = compare(&what, exp_steps, got, get, floor) {
                failures.push(f);
            }
        };
        check("time".into(), &|s| &s["time"], 0.0);
        let first = &exp_steps[0];
        for drive in first["drive_efforts"].as_object().expect("drives").keys() {
            let (pos, eff) = (
                format!("drive_positions.{drive}"),
                format!("drive_efforts.{drive}"),
            );
            check(pos, &|s| &s["drive_positions"][drive], 0.0);
            check(eff, &|s| &s["drive_efforts"][drive], 0.0);
        }
        let joints = first["joints"].as_object().expect("joints");
        assert_eq!(
            got[0]["joints"].as_object().expect("report joints").len(),
            joints.len(),
            "{case}: every joint is reported"
        );
        for joint in joints.keys() {
            let force_scale = magnitude(exp_steps, &|s| &s["joints"][joint]["force"], joint);
            for q in ["force", "moment", "friction", "relative_velocity"] {
                let floor = if q == "moment" {
                    force_scale * 1.0
                } else {
                    0.0
                };
                check(format!("{joint}.{q}"), &|s| &s["joints"][joint][q], floor);
            }
        }
        assert!(
            failures.is_empty(),
            "{case} (method {method}) disagrees with the reference:\n{}",
            failures.join("\n")
        );
        // exactly the expected warnings; no joint at rest in these cases, and every sample
        // converged to the requested tolerance
        let mut reported: Vec<&str> = report["summary"]["warnings"]
            .as_array()
            .expect("warnings")
            .iter()
            .map(|w| w["code"].as_str().expect("warning code"))
            .collect();
        let mut codes: Vec<&str> = expected["warnings"]
            .as_array()
            .expect("expected warnings")
            .iter()
            .map(|c| c.as_str().expect("code"))
            .collect();
        reported.sort_unstable();
        codes.sort_unstable();
        assert_eq!(reported, codes, "{case} ({method}): warnings");
        for (k, step) in got.iter().enumerate() {
            let flags = step["flags"].as_array().expect("flags");
            assert!(
                flags.is_empty(),
                "{case} ({method}) step {k}: unexpected flags {flags:?}"
            );
            let residual = step["residual"].as_f64().expect("residual");
            assert!(
                residual <= 1e-12,
                "{case} ({method}) step {k}: residual {residual:e} above --tol 1e-12"
            );
        }
    }
}

#[test]
fn four_bar_with_friction_in_every_joint_springs_and_an_offset_load() {
    check_case("four_bar_friction");
}

#[test]
fn four_bar_in_a_vertical_plane_under_default_gravity_with_a_tabulated_load() {
    check_case("four_bar_vertical");
}

#[test]
fn default_gravity_out_of_the_plane_does_no_work() {
    check_case("four_bar_default_gravity");
}

#[test]
fn slider_with_reaction_arm_preload_and_dynamics() {
    check_case("slider_crank_arm");
}

#[test]
fn trajectory_csv_with_velocity_and_acceleration_columns() {
    check_case("four_bar_trajectory");
}

/// Without `.vel`/`.acc` columns the reference differentiates as the README documents (the
/// parabola through three neighbouring samples), so the comparison is exact; on top of that the
/// driven joint's velocity is within the README's error bound of the analytic one.
#[test]
fn trajectory_csv_of_positions_only_is_differentiated_as_documented() {
    check_case("four_bar_trajectory_positions");
    let dir = case_dir("four_bar_trajectory_positions");
    let expected = read_json(&dir.join("expected.json"));
    let report = analyse(&dir, "newton", &[]);
    let exact = expected["exact_velocity"]
        .as_array()
        .expect("exact velocity");
    let bound = expected["velocity_error_bound"].as_array().expect("bounds");
    for (k, step) in report["steps"]
        .as_array()
        .expect("steps")
        .iter()
        .enumerate()
    {
        let v = step["joints"]["crank_joint"]["relative_velocity"]
            .as_f64()
            .expect("velocity");
        let err = (v - exact[k].as_f64().unwrap()).abs();
        let b = bound[k].as_f64().unwrap();
        assert!(
            err <= b,
            "step {k}: velocity error {err:e} above the documented bound {b:e}"
        );
    }
}

#[test]
fn prismatic_joint_on_a_turning_link_with_a_stiction_ramp() {
    check_case("quick_return");
}

#[test]
fn prismatic_drive_effort_along_the_axis() {
    check_case("slider_driven");
}

#[test]
fn prismatic_loop_joint_reaction_at_the_childs_joint_point() {
    check_case("slider_crank_loop");
}

#[test]
fn command_line_flags_override_the_scenarios_drive_and_gravity() {
    check_case("four_bar_flags");
}

/// Regression: a spring-damper whose ends lie in different parallel planes has a constant
/// component along the normal that the planar model drops; it was dropped silently, while the
/// README says a load with a component out of the plane gives `load_out_of_plane`.
#[test]
fn spring_joining_parallel_planes_warns_load_out_of_plane() {
    check_case("four_bar_spring_planes");
}

/// A `<mimic>` gear: its torque is a constraint between the two joints' coordinates (a torque
/// pair on the follower, −multiplier times it on the leader), part of neither joint's reported
/// reaction; the gear's bearing friction reaches the drive through it.
#[test]
fn mimic_gear_with_friction_in_its_bearing() {
    check_case("four_bar_geared");
}
