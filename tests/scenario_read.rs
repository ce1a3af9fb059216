//! The scenario reader (contract §2): the shipped scenarios, every kind of error with its exact
//! position and wording, and table interpolation. Also sanity checks of the shipped mechanisms in
//! robots/ that need no URDF importer (loop closure at zero, Table 1, the pressure trace).

use approx::assert_relative_eq;
use nalgebra::{Unit, Vector3};
use std::f64::consts::{PI, TAU};
use std::fs;
use std::path::{Path, PathBuf};
use tribo::scenario::read::{parse_scenario, read_scenario, read_trajectory};
use tribo::scenario::{Drive, ForceTable, ForceValue, Load, Scenario, TableAxis};
use tribo::units::Dim;

fn robots(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(file)
}

fn fixture(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/scenario")
        .join(file)
}

/// The error message for `text` read as `s.json` in the current directory.
fn err(text: &str) -> String {
    let e = parse_scenario(text, Path::new("s.json")).unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    e.to_string()
}

/// A temporary directory holding `files`, and the path `s.json` in it.
fn dir_with(files: &[(&str, &str)]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        fs::write(dir.path().join(name), text).unwrap();
    }
    let json = dir.path().join("s.json");
    (dir, json)
}

/// The error message for scenario `text` next to the CSV `files`; `{dir}` in the result stands
/// for the directory.
fn err_with(files: &[(&str, &str)], text: &str) -> String {
    let (dir, json) = dir_with(files);
    let e = parse_scenario(text, &json).unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    e.to_string()
        .replace(&dir.path().display().to_string(), "{dir}")
}

fn ok(text: &str) -> Scenario {
    parse_scenario(text, Path::new("s.json")).unwrap()
}

const DRIVE: &str = r#""drive": {"joint": "j", "speed": 1, "step": 0.1, "steps": 3}"#;

fn table_of(load: &Load) -> &ForceTable {
    match load {
        Load::Force {
            force: ForceValue::Table(t),
            ..
        } => t,
        other => panic!("not a tabulated force: {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// The shipped scenarios.

#[test]
fn shipped_slider_crank_scenario_is_in_si() {
    let path = robots("slider_crank.json");
    let s = read_scenario(&path).unwrap();
    assert_eq!(s.source.as_deref(), Some(path.as_path()));
    assert_eq!(s.gravity, Vector3::new(0.0, -9.80665, 0.0));
    let Drive::Constant {
        joint,
        speed,
        start,
        step,
        steps,
        pos,
        value_pos,
    } = &s.drive
    else {
        panic!("{:?}", s.drive)
    };
    assert_eq!(joint.name, "crank_joint");
    let jp = joint.pos.as_ref().unwrap();
    assert_eq!(
        (jp.file.as_path(), jp.line, jp.col),
        (path.as_path(), 5, 22)
    );
    assert_eq!(
        (pos.as_ref().unwrap().line, pos.as_ref().unwrap().col),
        (5, 12)
    );
    // Each value's own position, for messages about it.
    let at = |p: &Option<tribo::error::SourcePos>| p.as_ref().map(|p| (p.line, p.col));
    assert_eq!(
        (
            at(&value_pos.speed),
            at(&value_pos.start),
            at(&value_pos.step)
        ),
        (Some((5, 46)), Some((5, 66)), Some((5, 82)))
    );
    assert_relative_eq!(speed.value, 2000.0 * TAU / 60.0, max_relative = 1e-15);
    assert_eq!(speed.dim, Some(Dim::AngularSpeed));
    assert_eq!((start.value, start.dim), (0.0, Some(Dim::Angle)));
    assert_relative_eq!(step.value, 5f64.to_radians(), max_relative = 1e-15);
    assert_eq!(*steps, 72);

    assert_eq!(s.loads.len(), 1);
    let Load::Force {
        link,
        point,
        force: ForceValue::Table(t),
    } = &s.loads[0]
    else {
        panic!("{:?}", s.loads[0])
    };
    assert_eq!(link.name, "piston");
    assert_eq!(*point, Vector3::zeros());
    assert_eq!(t.direction.into_inner(), Vector3::new(-1.0, 0.0, 0.0));
    assert_eq!(t.axis, TableAxis::DriveAngle);
    assert_eq!(t.period, Some(TAU));
    assert_eq!(t.x.len(), 361);
    assert_eq!(t.x[0], 0.0);
    assert_relative_eq!(t.x[1], PI / 180.0, max_relative = 1e-15);
    assert_relative_eq!(t.x[360], TAU, max_relative = 1e-15);
    // 65.8 kgf/cm² on 30 cm², at 13° after top dead centre.
    let peak = 65.8 * 98066.5 * 0.003;
    let max = t.y.iter().cloned().fold(f64::MIN, f64::max);
    assert_relative_eq!(max, peak, max_relative = 1e-12);
    assert_relative_eq!(t.eval(13f64.to_radians()), peak, max_relative = 1e-12);
    assert_relative_eq!(t.eval(13f64.to_radians() + TAU), peak, max_relative = 1e-12);
    assert_relative_eq!(
        t.eval(13f64.to_radians() - 2.0 * TAU),
        peak,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        t.eval(12.5f64.to_radians()),
        0.5 * (t.y[12] + t.y[13]),
        max_relative = 1e-12
    );
    assert!(t.y.iter().all(|&y| y >= 0.0));
}

#[test]
fn shipped_four_bar_scenario_has_a_force_and_a_spring() {
    let s = read_scenario(&robots("four_bar.json")).unwrap();
    assert_eq!(s.gravity, Vector3::new(0.0, -9.80665, 0.0));
    let Drive::Constant {
        joint,
        speed,
        step,
        steps,
        ..
    } = &s.drive
    else {
        panic!()
    };
    assert_eq!(joint.name, "crank_joint");
    assert_relative_eq!(speed.value, 4.0 * PI, max_relative = 1e-15);
    assert_relative_eq!(step.value, 10f64.to_radians(), max_relative = 1e-15);
    assert_eq!(*steps, 36);
    assert_eq!(s.loads.len(), 2);
    match &s.loads[0] {
        Load::Force {
            link,
            point,
            force: ForceValue::Constant(f),
        } => {
            assert_eq!(link.name, "rocker");
            assert_eq!(*point, Vector3::new(0.2, 0.0, 0.0));
            assert_eq!(*f, Vector3::new(0.0, -50.0, 0.0));
        }
        other => panic!("{other:?}"),
    }
    match &s.loads[1] {
        Load::Spring {
            a,
            b,
            stiffness,
            rest_length,
            damping,
        } => {
            assert_eq!(
                (a.link.name.as_str(), a.point),
                ("coupler", Vector3::new(0.14, 0.0, 0.0))
            );
            assert_eq!(
                (b.link.name.as_str(), b.point),
                ("world", Vector3::new(0.14, 0.4, 0.0))
            );
            assert_eq!((*stiffness, *rest_length, *damping), (400.0, 0.3, 5.0));
        }
        other => panic!("{other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Defaults and accepted forms.

#[test]
fn minimal_scenario_takes_the_defaults() {
    let s = ok(&format!("{{{DRIVE}}}"));
    assert_eq!(s.gravity, Vector3::new(0.0, 0.0, -9.80665));
    assert!(s.loads.is_empty());
    let Drive::Constant { start, speed, .. } = s.drive else {
        panic!()
    };
    assert_eq!((start.value, start.dim), (0.0, None));
    assert_eq!((speed.value, speed.dim), (1.0, None));
}

#[test]
fn negative_speed_with_negative_step_and_linear_units() {
    let s = ok(
        r#"{"drive": {"joint": "slide", "speed": "-0.5m/s", "start": "10mm", "step": "-1mm", "steps": 4}}"#,
    );
    let Drive::Constant {
        joint,
        speed,
        start,
        step,
        steps,
        ..
    } = s.drive
    else {
        panic!()
    };
    assert_eq!(joint.name, "slide");
    assert_eq!((speed.value, speed.dim), (-0.5, Some(Dim::LinearSpeed)));
    assert_relative_eq!(start.value, 0.01);
    assert_relative_eq!(step.value, -0.001);
    assert_eq!(steps, 4);
}

#[test]
fn constant_force_points_accept_lengths_and_spring_defaults() {
    let s = ok(&format!(
        r#"{{{DRIVE}, "loads": [
            {{"link": "a", "force": [1, 2, 3], "point": ["7.62cm", 0, "-5mm"]}},
            {{"link": "b", "force": [0, 0, -1]}},
            {{"spring": {{"a": {{"link": "a"}}, "b": {{"link": "world", "point": [1, 0, 0]}},
                         "stiffness": 10, "rest_length": "20cm"}}}}
        ]}}"#
    ));
    match &s.loads[0] {
        Load::Force {
            point,
            force: ForceValue::Constant(f),
            ..
        } => {
            assert_relative_eq!(*point, Vector3::new(0.0762, 0.0, -0.005), epsilon = 1e-15);
            assert_eq!(*f, Vector3::new(1.0, 2.0, 3.0));
        }
        other => panic!("{other:?}"),
    }
    match &s.loads[1] {
        Load::Force { point, .. } => assert_eq!(*point, Vector3::zeros()),
        other => panic!("{other:?}"),
    }
    match &s.loads[2] {
        Load::Spring {
            a,
            stiffness,
            rest_length,
            damping,
            ..
        } => {
            assert_eq!(a.point, Vector3::zeros());
            assert_eq!((*stiffness, *damping), (10.0, 0.0));
            assert_relative_eq!(*rest_length, 0.2);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn inline_points_table_in_degrees_with_scale_and_normalised_direction() {
    let s = ok(&format!(
        r#"{{{DRIVE}, "loads": [{{"link": "p", "direction": [0, 3, 4],
            "magnitude": {{"points": [[0, 1], [90, 3], [180, 5]], "against": "angle", "unit": "deg", "scale": 2}}}}]}}"#
    ));
    let t = table_of(&s.loads[0]);
    assert_relative_eq!(
        t.direction.into_inner(),
        Vector3::new(0.0, 0.6, 0.8),
        epsilon = 1e-15
    );
    assert_relative_eq!(t.x[1], PI / 2.0);
    assert_eq!(t.y, vec![2.0, 6.0, 10.0]);
    assert_eq!(t.period, Some(TAU));
    assert_relative_eq!(t.eval(PI / 4.0), 4.0);
    // From 180° the periodic table runs linearly back to the first point at 360°.
    assert_relative_eq!(t.eval(1.5 * PI), 6.0);
    assert_relative_eq!(t.eval(-PI / 2.0), 6.0);
}

#[test]
fn time_tables_clamp_by_default_and_periodic_time_tables_repeat_over_their_span() {
    let s = ok(&format!(
        r#"{{{DRIVE}, "loads": [
            {{"link": "p", "direction": [1, 0, 0], "magnitude": {{"points": [[0, 0], [100, 10]], "against": "time", "unit": "ms"}}}},
            {{"link": "p", "direction": [1, 0, 0], "magnitude": {{"points": [[0, 0], [2, 10]], "against": "time", "periodic": true}}}},
            {{"link": "p", "direction": [1, 0, 0], "magnitude": {{"points": [[0, 0], [1, 10]], "against": "angle", "periodic": false}}}}
        ]}}"#
    ));
    let t = table_of(&s.loads[0]);
    assert_eq!((t.axis, t.period), (TableAxis::Time, None));
    assert_relative_eq!(t.x[1], 0.1);
    assert_relative_eq!(t.eval(0.05), 5.0);
    assert_eq!((t.eval(-1.0), t.eval(7.0)), (0.0, 10.0));
    let t = table_of(&s.loads[1]);
    assert_eq!(t.period, Some(2.0));
    assert_relative_eq!(t.eval(2.5), 2.5);
    let t = table_of(&s.loads[2]);
    assert_eq!((t.axis, t.period), (TableAxis::DriveAngle, None));
    assert_eq!(t.eval(3.0), 10.0);
}

#[test]
fn csv_table_with_a_named_column_relative_to_the_scenario() {
    let csv = "# a comment\nangle_deg,other,pressure\n0,9,0\n180,9,100\n360,9,0\n";
    let (_dir, json) = dir_with(&[("p.csv", csv)]);
    let text = format!(
        r#"{{{DRIVE}, "loads": [{{"link": "p", "direction": [-1, 0, 0],
            "magnitude": {{"csv": "p.csv", "against": "angle", "unit": "deg", "column": "pressure", "scale": 0.5}}}}]}}"#
    );
    let s = parse_scenario(&text, &json).unwrap();
    let t = table_of(&s.loads[0]);
    assert_eq!(t.y, vec![0.0, 50.0, 0.0]);
    assert_relative_eq!(t.eval(PI / 2.0), 25.0);
    assert_relative_eq!(t.eval(PI / 2.0 + TAU), 25.0);
}

#[test]
fn trajectory_fixture_reads_positions_and_optional_derivatives() {
    let path = fixture("trajectory.json");
    let s = read_scenario(&path).unwrap();
    let Drive::Trajectory(t) = &s.drive else {
        panic!("{:?}", s.drive)
    };
    let csv = fixture("trajectory.csv");
    assert_eq!(t.file, csv);
    assert_eq!(t.time, vec![0.0, 0.01, 0.02, 0.03]);
    assert_eq!(t.columns.len(), 2);
    let a = &t.columns[0];
    assert_eq!(a.joint.name, "crank_joint");
    let p = a.joint.pos.as_ref().unwrap();
    assert_eq!((p.file.as_path(), p.line, p.col), (csv.as_path(), 2, 6));
    assert_eq!(a.position, vec![0.0, 0.1, 0.2, 0.3]);
    assert_eq!(a.velocity.as_deref(), Some(&[10.0, 10.0, 10.0, 10.0][..]));
    assert_eq!(a.acceleration, None);
    let b = &t.columns[1];
    assert_eq!(b.joint.name, "slider");
    assert_eq!(
        (b.velocity.as_ref(), b.acceleration.as_deref()),
        (None, Some(&[0.0; 4][..]))
    );
    let pos = t.pos.as_ref().unwrap();
    assert_eq!((pos.line, pos.col), (3, 17));
    // The same file read on its own, as for a command-line flag.
    let alone = read_trajectory(&csv).unwrap();
    assert_eq!((alone.time, alone.pos), (t.time.clone(), None));
}

#[test]
fn a_byte_order_mark_and_crlf_are_accepted() {
    let s = ok(&format!("\u{feff}{{\r\n{DRIVE}\r\n}}"));
    assert!(matches!(s.drive, Drive::Constant { .. }));
}

// ---------------------------------------------------------------------------------------------
// Table interpolation.

fn table(x: &[f64], y: &[f64], period: Option<f64>) -> ForceTable {
    ForceTable {
        direction: Unit::new_normalize(Vector3::x()),
        axis: TableAxis::DriveAngle,
        x: x.to_vec(),
        y: y.to_vec(),
        period,
        unit: None,
        against_pos: None,
    }
}

#[test]
fn clamped_table_interpolates_inside_and_holds_its_end_values() {
    let t = table(&[1.0, 2.0, 4.0], &[10.0, 20.0, 0.0], None);
    assert_eq!(t.eval(1.0), 10.0);
    assert_eq!(t.eval(1.5), 15.0);
    assert_eq!(t.eval(2.0), 20.0);
    assert_eq!(t.eval(3.0), 10.0);
    assert_eq!(t.eval(4.0), 0.0);
    assert_eq!(t.eval(-100.0), 10.0);
    assert_eq!(t.eval(100.0), 0.0);
    assert_eq!(table(&[1.0], &[7.0], None).eval(-3.0), 7.0);
}

#[test]
fn periodic_table_wraps_and_closes_the_gap_to_the_next_period() {
    // Points at 0, π/2, π over a period of 2π: between π and 2π it runs back to y(0).
    let t = table(&[0.0, PI / 2.0, PI], &[0.0, 4.0, 2.0], Some(TAU));
    assert_relative_eq!(t.eval(PI / 4.0), 2.0);
    assert_relative_eq!(t.eval(PI / 4.0 + 3.0 * TAU), 2.0, epsilon = 1e-12);
    assert_relative_eq!(t.eval(PI / 4.0 - TAU), 2.0, epsilon = 1e-12);
    assert_relative_eq!(t.eval(1.5 * PI), 1.0);
    assert_relative_eq!(t.eval(TAU), 0.0);
    // A table that starts elsewhere wraps around its own first abscissa.
    let t = table(&[1.0, 2.0], &[0.0, 10.0], Some(2.0));
    assert_relative_eq!(t.eval(2.5), 5.0);
    assert_relative_eq!(t.eval(0.5), 5.0);
    assert_relative_eq!(t.eval(1.5), 5.0);
}

// ---------------------------------------------------------------------------------------------
// Errors: position and wording.

#[test]
fn json_syntax_errors_carry_serde_positions() {
    assert_eq!(
        err("{\n  \"gravity\": [0, 0, 1],\n}"),
        "s.json:3:1: invalid JSON: trailing comma"
    );
    assert_eq!(
        err("{\"drive\": {\"joint\" \"j\"}}"),
        "s.json:1:20: invalid JSON: expected `:`"
    );
    assert_eq!(
        err(""),
        "s.json:1:1: invalid JSON: EOF while parsing a value"
    );
    assert_eq!(
        err("{\"gravity\": [0, 0, NaN]}"),
        "s.json:1:20: invalid JSON: expected value"
    );
}

#[test]
fn the_root_must_be_an_object_with_a_drive_or_a_trajectory() {
    assert_eq!(
        err("[1]"),
        "s.json:1:1: the scenario must be an object, not an array"
    );
    assert_eq!(
        err("{\n  \"gravity\": [0, 0, 1]\n}"),
        "s.json:1:1: the scenario needs a `drive` (one joint at constant speed) or a `trajectory` (a CSV file of joint positions)"
    );
    assert_eq!(
        err(&format!(
            "{{{DRIVE},\n \"trajectory\": {{\"csv\": \"t.csv\"}}}}"
        )),
        "s.json:2:2: `drive` and `trajectory` exclude each other: give one of them"
    );
}

#[test]
fn unknown_and_duplicate_keys_are_named() {
    assert_eq!(
        err(&format!("{{{DRIVE}, \"gravty\": [0, 0, 1]}}")),
        "s.json:1:64: unknown key `gravty` in the scenario (did you mean `gravity`?); the accepted keys are: schema, description, gravity, drive, trajectory, loads"
    );
    assert_eq!(
        err("{\"drive\": {\"joint\": \"j\", \"sped\": 1}}"),
        "s.json:1:26: unknown key `sped` in `drive` (did you mean `speed`?); the accepted keys are: joint, speed, start, step, steps"
    );
    assert_eq!(
        err(&format!("{{{DRIVE}, \"loads\": [{{\"link\": \"a\", \"colour\": 1}}]}}")),
        "s.json:1:88: unknown key `colour` in `loads[0]`; the accepted keys are: link, point, force, direction, magnitude, spring"
    );
    assert_eq!(
        err("{\"drive\": {\"joint\": \"a\",\n \"joint\": \"b\"}}"),
        "s.json:2:2: duplicate key `joint` in `drive` (first at line 1, column 12)"
    );
}

#[test]
fn wrong_types_name_what_was_expected() {
    assert_eq!(
        err(&format!("{{{DRIVE}, \"gravity\": \"down\"}}")),
        "s.json:1:75: `gravity` must be an array of 3 numbers [x, y, z], not a string"
    );
    assert_eq!(
        err(&format!("{{{DRIVE}, \"gravity\": [0, -9.8]}}")),
        "s.json:1:75: `gravity` must be an array of 3 numbers [x, y, z], not an array of 2"
    );
    assert_eq!(
        err(&format!("{{{DRIVE}, \"gravity\": [0, \"1\", 0]}}")),
        "s.json:1:79: `gravity[1]` must be a number, not a string"
    );
    assert_eq!(
        err("{\"drive\": {\"joint\": 3}}"),
        "s.json:1:21: `drive.joint` must be a string, not a number"
    );
    assert_eq!(
        err("{\"drive\": {\"joint\": \"j\", \"speed\": true}}"),
        "s.json:1:35: `drive.speed` must be a number (SI) or a string with a unit such as \"2000rpm\", not a boolean"
    );
    assert_eq!(
        err(&format!("{{{DRIVE}, \"loads\": {{}}}}")),
        "s.json:1:73: `loads` must be an array, not an object"
    );
    assert_eq!(
        err("{\"drive\": 5}"),
        "s.json:1:11: `drive` must be an object, not a number"
    );
    assert_eq!(
        err("{\"schema\": 1, \"drive\": {}}"),
        "s.json:1:12: `schema` must be a string, not a number"
    );
}

#[test]
fn schema_must_be_version_1_when_given() {
    assert_eq!(
        err(&format!("{{\"schema\": \"tribo.scenario/2\", {DRIVE}}}")),
        "s.json:1:12: `schema` is \"tribo.scenario/2\", but this version of tribo reads \"tribo.scenario/1\""
    );
    ok(&format!("{{\"schema\": \"tribo.scenario/1\", {DRIVE}}}"));
}

#[test]
fn drive_errors() {
    let drive = |body: &str| err(&format!("{{\"drive\": {{\"joint\": \"j\", {body}}}}}"));
    // Column 26 is where `body` starts.
    assert_eq!(
        drive(r#""speed": "2000rpn", "step": 1, "steps": 1"#),
        "s.json:1:35: `drive.speed`: unknown unit `rpn` in `2000rpn`; use one of rad, deg, rev, m, cm, mm, rad/s, deg/s, rpm, rev/s, m/s, cm/s, mm/s, s, ms"
    );
    assert_eq!(
        drive(r#""speed": "1e999rpm", "step": 1, "steps": 1"#),
        "s.json:1:35: `drive.speed`: `1e999rpm` is not finite"
    );
    assert_eq!(
        drive(r#""speed": "1e308rev/s", "step": 1, "steps": 1"#),
        "s.json:1:35: `drive.speed` is not finite: \"1e308rev/s\""
    );
    assert_eq!(
        drive(r#""speed": 1e999, "step": 1, "steps": 1"#),
        "s.json:1:39: invalid JSON: number out of range"
    );
    assert_eq!(
        drive(r#""speed": "5deg", "step": 1, "steps": 1"#),
        "s.json:1:35: `drive.speed` must be an angular or linear speed, but \"5deg\" is an angle"
    );
    assert_eq!(
        drive(r#""speed": 0, "step": 1, "steps": 1"#),
        "s.json:1:35: `drive.speed` must not be zero"
    );
    assert_eq!(
        drive(r#""speed": 1, "step": "0deg", "steps": 1"#),
        "s.json:1:46: `drive.step` must not be zero"
    );
    assert_eq!(
        drive(r#""speed": "2000rpm", "step": "-5deg", "steps": 1"#),
        "s.json:1:54: `drive.step` (\"-5deg\") must have the same sign as `drive.speed` (\"2000rpm\"): the samples follow the motion"
    );
    assert_eq!(
        drive(r#""speed": "2000rpm", "start": "1mm", "step": "5deg", "steps": 1"#),
        "s.json:1:55: `drive.start` is a length but `drive.speed` is an angular speed"
    );
    assert_eq!(
        drive(r#""speed": "1m/s", "step": "5deg", "steps": 1"#),
        "s.json:1:51: `drive.step` is an angle but `drive.speed` is a linear speed"
    );
    assert_eq!(
        drive(r#""speed": 1, "step": 1, "steps": -3"#),
        "s.json:1:58: `drive.steps` must be a positive integer, not -3"
    );
    assert_eq!(
        drive(r#""speed": 1, "step": 1, "steps": 0"#),
        "s.json:1:58: `drive.steps` must be a positive integer, not 0"
    );
    assert_eq!(
        drive(r#""speed": 1, "step": 1, "steps": 2.5"#),
        "s.json:1:58: `drive.steps` must be a positive integer, not 2.5"
    );
    assert_eq!(
        drive(r#""speed": 1, "steps": 3"#),
        "s.json:1:11: `drive` needs `step` (the position increment between samples, e.g. \"5deg\")"
    );
    assert_eq!(
        err(r#"{"drive": {"joint": "", "speed": 1, "step": 1, "steps": 1}}"#),
        "s.json:1:21: `drive.joint` must not be empty"
    );
}

#[test]
fn load_errors() {
    let load = |body: &str| err(&format!("{{{DRIVE},\n\"loads\": [{body}]}}"));
    // Line 2, column 11 is where `body` starts.
    assert_eq!(
        load(r#"{"force": [1, 0, 0]}"#),
        "s.json:2:11: `loads[0]` needs `link` (the name of the link the force acts on)"
    );
    assert_eq!(
        load(r#"{"link": "a"}"#),
        "s.json:2:11: `loads[0]` needs `force` (a constant force), `magnitude` with `direction` (a tabulated force) or `spring`"
    );
    assert_eq!(
        load(r#"{"link": "a", "force": [1, 0, 0], "direction": [1, 0, 0]}"#),
        "s.json:2:45: `direction` goes with a tabulated `magnitude`; a constant `force` is a vector with its own direction"
    );
    assert_eq!(
        load(r#"{"link": "a", "force": [1, 0, 0], "magnitude": {}}"#),
        "s.json:2:45: `force` and `magnitude` exclude each other: a load is either constant (`force`) or tabulated (`magnitude` with `direction`)"
    );
    assert_eq!(
        load(r#"{"link": "a", "force": [1, 0, 0], "point": [0, "1deg", 0]}"#),
        "s.json:2:58: `loads[0].point[1]` must be a length, but \"1deg\" is an angle"
    );
    assert_eq!(
        load(
            r#"{"link": "a", "direction": [0, 0, 0], "magnitude": {"points": [[0, 1]], "against": "time"}}"#
        ),
        "s.json:2:38: `loads[0].direction` must be a non-zero vector"
    );
    assert_eq!(
        load(r#"{"link": "a", "magnitude": {"points": [[0, 1]], "against": "time"}}"#),
        "s.json:2:11: `loads[0]` needs `direction` (the world-frame direction of the tabulated force)"
    );
}

#[test]
fn table_errors() {
    let magnitude = |body: &str| {
        err(&format!(
            "{{{DRIVE},\n\"loads\": [{{\"link\": \"a\", \"direction\": [1, 0, 0],\n\"magnitude\": {body}}}]}}"
        ))
    };
    // Line 3, column 14 is where `body` starts.
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "against": "crank"}"#),
        "s.json:3:46: `loads[0].magnitude.against` must be \"angle\" or \"time\", not \"crank\""
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "against": "angle", "unit": "s"}"#),
        "s.json:3:63: `loads[0].magnitude.unit` must be one of rad, deg or rev (m, cm or mm for a prismatic drive), not \"s\""
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "against": "time", "unit": "sec"}"#),
        "s.json:3:62: `loads[0].magnitude.unit` must be one of s or ms, not \"sec\""
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "against": "time", "unit": "e3s"}"#),
        "s.json:3:62: `loads[0].magnitude.unit` must be one of s or ms, not \"e3s\""
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1], [0, 2]], "against": "time"}"#),
        "s.json:3:34: `loads[0].magnitude.points[1]` has x = 0, not greater than the previous point's: x must increase strictly"
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1, 2]], "against": "time"}"#),
        "s.json:3:26: `loads[0].magnitude.points[0]` must be a pair [x, y] of numbers"
    );
    assert_eq!(
        magnitude(r#"{"points": [], "against": "time"}"#),
        "s.json:3:25: `loads[0].magnitude.points` must not be empty"
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "against": "time", "column": "p"}"#),
        "s.json:3:54: `column` names a column of a `csv` table; inline `points` have none"
    );
    assert_eq!(
        magnitude(r#"{"against": "time"}"#),
        "s.json:3:14: `loads[0].magnitude` needs `csv` (a file) or `points` (inline [[x, y], …])"
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1], [400, 2]], "against": "angle", "unit": "deg"}"#),
        "s.json:3:25: `loads[0].magnitude.points` spans 6.981317 rad, more than one revolution, but a periodic angle table repeats every revolution; set `periodic` to false to clamp at its ends instead"
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "against": "time", "periodic": true}"#),
        "s.json:3:25: `loads[0].magnitude.points` needs at least two points to be periodic (its period is the span of its abscissae)"
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "against": "time", "scale": "2"}"#),
        "s.json:3:63: `loads[0].magnitude.scale` must be a number, not a string"
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "against": "time", "periodic": 1}"#),
        "s.json:3:66: `loads[0].magnitude.periodic` must be true or false, not a number"
    );
    assert_eq!(
        magnitude(r#"{"points": [[0, 1]], "csv": "p.csv", "against": "time"}"#),
        "s.json:3:35: `csv` and `points` exclude each other: give the table in a file or inline"
    );
}

#[test]
fn csv_table_errors_point_into_the_csv_file() {
    let scenario = |magnitude: &str| {
        format!("{{{DRIVE},\n\"loads\": [{{\"link\": \"a\", \"direction\": [1, 0, 0],\n\"magnitude\": {magnitude}}}]}}")
    };
    let plain = scenario(r#"{"csv": "p.csv", "against": "angle", "unit": "deg"}"#);
    assert_eq!(
        err_with(&[], &plain),
        "{dir}/s.json:3:22: `loads[0].magnitude.csv` names the load table file {dir}/p.csv, which cannot be read: No such file or directory (os error 2)"
    );
    assert_eq!(
        err_with(&[("p.csv", "deg,p\n0,1\n10,x\n")], &plain),
        "{dir}/p.csv:3:4: `x` in column `p` is not a number"
    );
    assert_eq!(
        err_with(&[("p.csv", "deg,p\n0,1\n10,2\n10,3\n")], &plain),
        "{dir}/p.csv:4:1: 10 is not greater than the previous abscissa 10 (line 3): the first column must increase strictly"
    );
    assert_eq!(
        err_with(&[("p.csv", "deg,p\n0,1\n10,2,3\n")], &plain),
        "{dir}/p.csv:3:6: this row has 3 cells, more than the 2 columns of the header"
    );
    assert_eq!(
        err_with(&[("p.csv", "deg;p\n0;1\n")], &plain),
        "{dir}/p.csv:1:1: a load table needs two columns, the abscissa and the magnitude (the separator is a comma)"
    );
    assert_eq!(
        err_with(&[("p.csv", "deg,p\n")], &plain),
        "{dir}/p.csv:1:1: the table has no rows, only a header"
    );
    let named = scenario(r#"{"csv": "p.csv", "against": "angle", "column": "bar"}"#);
    assert_eq!(
        err_with(&[("p.csv", "deg,p,q\n0,1,2\n")], &named),
        "{dir}/s.json:3:61: `loads[0].magnitude.column` names `bar`, but {dir}/p.csv has the columns deg, p, q"
    );
    let first = scenario(r#"{"csv": "p.csv", "against": "angle", "column": "deg"}"#);
    assert_eq!(
        err_with(&[("p.csv", "deg,p,q\n0,1,2\n")], &first),
        "{dir}/s.json:3:61: `loads[0].magnitude.column` names `deg`, the abscissa (the first column of {dir}/p.csv); name the magnitude column"
    );
}

#[test]
fn trajectory_errors_point_into_the_csv_file() {
    let json = r#"{"trajectory": {"csv": "t.csv"}}"#;
    let run = |csv: &str| err_with(&[("t.csv", csv)], json);
    assert_eq!(
        err_with(&[], json),
        "{dir}/s.json:1:24: `trajectory.csv` names the trajectory file {dir}/t.csv, which cannot be read: No such file or directory (os error 2)"
    );
    assert_eq!(
        run("t,j\n0,0\n"),
        "{dir}/t.csv:1:1: the first column of a trajectory must be `time` (s), not `t`"
    );
    assert_eq!(
        run("time\n0\n"),
        "{dir}/t.csv:1:1: a trajectory needs a column of positions for at least one joint after `time`"
    );
    assert_eq!(
        run("time, j, k.vel\n0,0,0\n"),
        "{dir}/t.csv:1:10: column `k.vel` has no position column `k`"
    );
    assert_eq!(
        run("time,j\n"),
        "{dir}/t.csv:1:1: the trajectory has no samples, only a header"
    );
    assert_eq!(
        run("time,j\n0,0\n0.1,1\n0.1,2\n"),
        "{dir}/t.csv:4:1: time 0.1 is not after the previous sample's time 0.1 (line 3): times must increase strictly"
    );
    assert_eq!(
        run("time,j\n0,0\n0.1,NaN\n"),
        "{dir}/t.csv:3:5: `NaN` in column `j` is not a finite number"
    );
    assert_eq!(
        run("time,j\n0,0\n0.1,\n"),
        "{dir}/t.csv:3:5: empty cell in column `j`"
    );
    assert_eq!(
        run("time,j,j\n0,0,0\n"),
        "{dir}/t.csv:1:8: column `j` appears twice in the header (also at column 6)"
    );
    assert_eq!(
        run("time,j,j.vel\n0,0,1\n"),
        "{dir}/t.csv:1:6: joint `j` has no `j.acc` column, so it is differentiated from the positions, which needs at least two samples; this file has one"
    );
    // With both derivatives given, one sample is enough.
    let (_dir, path) = dir_with(&[("t.csv", "time,j,j.vel,j.acc\n0,0,1,2\n")]);
    assert!(parse_scenario(json, &path).is_ok());
}

#[test]
fn spring_errors() {
    let spring = |body: &str| {
        err(&format!(
            "{{{DRIVE},\n\"loads\": [{{\"spring\": {body}}}]}}"
        ))
    };
    // Line 2, column 22 is where `body` starts.
    let ends = r#""a": {"link": "a"}, "b": {"link": "world"}"#;
    assert_eq!(
        spring(&format!(
            "{{{ends}, \"stiffness\": -1, \"rest_length\": 0}}"
        )),
        "s.json:2:80: `loads[0].spring.stiffness` must be ≥ 0 (N/m), not -1"
    );
    assert_eq!(
        spring(&format!(
            "{{{ends}, \"stiffness\": 1, \"rest_length\": \"-1cm\"}}"
        )),
        "s.json:2:98: `loads[0].spring.rest_length` must be ≥ 0, not \"-1cm\""
    );
    assert_eq!(
        spring(&format!(
            "{{{ends}, \"stiffness\": 1, \"rest_length\": 0, \"damping\": -2}}"
        )),
        "s.json:2:112: `loads[0].spring.damping` must be ≥ 0 (N·s/m), not -2"
    );
    assert_eq!(
        spring(&format!("{{{ends}, \"rest_length\": 0}}")),
        "s.json:2:22: `loads[0].spring` needs `stiffness` (N/m)"
    );
    assert_eq!(
        spring(r#"{"a": {"link": "a", "piont": [0, 0, 0]}}"#),
        "s.json:2:42: unknown key `piont` in `loads[0].spring.a` (did you mean `point`?); the accepted keys are: link, point"
    );
    assert_eq!(
        err(&format!("{{{DRIVE},\n\"loads\": [{{\"spring\": {{}}, \"link\": \"a\"}}]}}")),
        "s.json:2:26: a spring load has only the key `spring`; `link` does not belong beside it (the ends are `spring.a` and `spring.b`)"
    );
}

#[test]
fn a_missing_scenario_file_is_named() {
    let e = read_scenario(Path::new("no/such/scenario.json")).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(
        e.to_string()
            .starts_with("cannot read the scenario file no/such/scenario.json: "),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------------
// The shipped mechanisms: checks that need no URDF importer.

/// World pose (x, y, heading) of every link at zero joint positions, for a planar URDF whose
/// origins are `xyz="x y 0" rpy="0 0 yaw"`; and the loop joints' two ends in the world.
struct Planar {
    poses: std::collections::HashMap<String, (f64, f64, f64)>,
    loops: Vec<((f64, f64), (f64, f64))>,
    masses: std::collections::HashMap<String, (f64, [f64; 3])>,
}

fn triple(node: roxmltree::Node, attr: &str) -> [f64; 3] {
    let v: Vec<f64> = node
        .attribute(attr)
        .unwrap_or("0 0 0")
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    [v[0], v[1], v[2]]
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> roxmltree::Node<'a, 'i> {
    n.children().find(|c| c.tag_name().name() == name).unwrap()
}

/// `(x, y, yaw)` of an origin element, checked to lie in the plane.
fn origin(n: roxmltree::Node, tag: &str) -> (f64, f64, f64) {
    let o = child(n, tag);
    let (xyz, rpy) = (triple(o, "xyz"), triple(o, "rpy"));
    assert_eq!((xyz[2], rpy[0], rpy[1]), (0.0, 0.0, 0.0), "not planar");
    (xyz[0], xyz[1], rpy[2])
}

fn planar(file: &str) -> Planar {
    let text = fs::read_to_string(robots(file)).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(
        root.lookup_namespace_uri(Some("tribo")),
        Some("urn:tribo:urdf:1")
    );
    let compose = |(x, y, h): (f64, f64, f64), (dx, dy, dh): (f64, f64, f64)| {
        (
            x + h.cos() * dx - h.sin() * dy,
            y + h.sin() * dx + h.cos() * dy,
            h + dh,
        )
    };
    let mut poses = std::collections::HashMap::new();
    poses.insert("ground".to_string(), (0.0, 0.0, 0.0));
    let joints: Vec<_> = root
        .children()
        .filter(|c| c.has_tag_name("joint"))
        .collect();
    // URDF order is parent before child in these files.
    for j in &joints {
        if j.attribute("type") != Some("prismatic") {
            assert_eq!(triple(child(*j, "axis"), "xyz"), [0.0, 0.0, 1.0], "{j:?}");
        }
        let parent = child(*j, "parent").attribute("link").unwrap();
        let name = child(*j, "child").attribute("link").unwrap();
        let pose = compose(poses[parent], origin(*j, "origin"));
        poses.insert(name.to_string(), pose);
    }
    let mut loops = Vec::new();
    for l in root
        .children()
        .filter(|c| c.tag_name().name() == "loop_joint")
    {
        assert_eq!(l.tag_name().namespace(), Some("urn:tribo:urdf:1"));
        let parent = child(l, "parent").attribute("link").unwrap();
        let kid = child(l, "child").attribute("link").unwrap();
        let a = compose(poses[parent], origin(l, "origin"));
        let b = compose(poses[kid], origin(l, "child_origin"));
        loops.push(((a.0, a.1), (b.0, b.1)));
    }
    let mut masses = std::collections::HashMap::new();
    for link in root.children().filter(|c| c.has_tag_name("link")) {
        if let Some(i) = link.children().find(|c| c.has_tag_name("inertial")) {
            let m: f64 = child(i, "mass")
                .attribute("value")
                .unwrap()
                .parse()
                .unwrap();
            let inertia = child(i, "inertia");
            let get = |k: &str| inertia.attribute(k).unwrap().parse::<f64>().unwrap();
            let name = link.attribute("name").unwrap().to_string();
            masses.insert(name, (m, [get("ixx"), get("iyy"), get("izz")]));
        }
    }
    Planar {
        poses,
        loops,
        masses,
    }
}

fn assert_physical(masses: &std::collections::HashMap<String, (f64, [f64; 3])>) {
    for (name, (m, [a, b, c])) in masses {
        assert!(*m > 0.0 && *a > 0.0 && *b > 0.0 && *c > 0.0, "{name}");
        assert!(
            a + b >= *c && b + c >= *a && a + c >= *b,
            "{name}: triangle inequality"
        );
    }
}

#[test]
fn shipped_slider_crank_closes_at_top_dead_centre_with_table_1_values() {
    let p = planar("slider_crank.urdf");
    assert_eq!(p.loops.len(), 1);
    let ((ax, ay), (bx, by)) = p.loops[0];
    assert_relative_eq!(ax, 0.3622, epsilon = 1e-15);
    assert!((ax - bx).abs() < 1e-15 && (ay - by).abs() < 1e-15);
    // Crank angle 0: the crank points at the piston.
    assert_eq!(p.poses["crank"], (0.0, 0.0, 0.0));
    assert_eq!(p.poses["rod"], (0.0762, 0.0, 0.0));
    let table1 = [
        ("crank", 2.26, 54.4e-4),
        ("rod", 3.36, 480e-4),
        ("piston", 2.72, 50e-4),
    ];
    for (name, m, izz) in table1 {
        let (mass, i) = p.masses[name];
        assert_eq!(mass, m, "{name}");
        assert_relative_eq!(i[2], izz, max_relative = 1e-12);
    }
    assert_eq!(p.masses.len(), 3, "the ground is massless");
    assert_physical(&p.masses);
}

#[test]
fn shipped_four_bar_is_a_grashof_crank_rocker_near_assembly() {
    let p = planar("four_bar.urdf");
    let ((ax, ay), (bx, by)) = p.loops[0];
    assert!(
        ((ax - bx).powi(2) + (ay - by).powi(2)).sqrt() < 1e-8,
        "{:?}",
        p.loops[0]
    );
    let (ground, crank, coupler, rocker) = (0.30f64, 0.08f64, 0.28f64, 0.20f64);
    let mut l = [ground, crank, coupler, rocker];
    l.sort_by(f64::total_cmp);
    assert!(l[0] + l[3] < l[1] + l[2], "Grashof");
    assert_eq!(l[0], crank, "the crank is the shortest link");
    assert_relative_eq!(p.poses["rocker"].0, ground);
    assert_physical(&p.masses);
}

#[test]
fn shipped_pressure_trace_peaks_at_65_8_kgf_per_cm2_after_top_dead_centre() {
    let text = fs::read_to_string(robots("slider_crank_pressure.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("crank_angle_deg,pressure_Pa"));
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let (a, p) = l.split_once(',').unwrap();
            (a.parse().unwrap(), p.parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 361);
    assert!(rows
        .iter()
        .enumerate()
        .all(|(k, r)| r.0 == k as f64 && r.1 >= 0.0));
    let (at, peak) = rows
        .iter()
        .cloned()
        .fold((0.0, f64::MIN), |a, r| if r.1 > a.1 { r } else { a });
    assert_eq!(peak, 6452775.7);
    assert_relative_eq!(peak, 65.8 * 98066.5, max_relative = 1e-15);
    assert!((10.0..=15.0).contains(&at), "peak at {at}°");
    assert_eq!(rows[0].1, rows[360].1, "one revolution, periodic");
}
