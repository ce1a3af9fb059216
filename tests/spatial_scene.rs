//! The spatial model in the scene: model choice, redundant constraints found and named, `tribo
//! check`'s description, and drives over several turns.

use assert_cmd::Command;
use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::constraints::spatial::{self, Redundancy};
use tribo::constraints::Model;
use tribo::scene::{ModelChoice, Scene};

fn read(urdf: &str, scenario: &str) -> (tribo::model::Mechanism, tribo::scenario::Scenario) {
    (
        tribo::urdf::read_urdf(Path::new(urdf)).unwrap(),
        tribo::scenario::read::read_scenario(Path::new(scenario)).unwrap(),
    )
}

#[test]
fn model_choice() {
    let (mech, scen) = read("robots/rsur.urdf", "robots/rsur.json");
    let auto = Scene::new(mech.clone(), &scen, ModelChoice::Auto).unwrap();
    assert_eq!(auto.model.name(), "spatial");
    let e = Scene::new(mech, &scen, ModelChoice::Planar)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not planar") && e.contains("ball") && e.contains("--model spatial"),
        "{e}"
    );
    let (mech, scen) = read("robots/slider_crank.urdf", "robots/slider_crank.json");
    let planar = Scene::new(mech.clone(), &scen, ModelChoice::Auto).unwrap();
    assert_eq!(planar.model.name(), "planar");
    let forced = Scene::new(mech, &scen, ModelChoice::Spatial).unwrap();
    assert_eq!(forced.model.name(), "spatial");
    assert_eq!((forced.dof.dof, forced.dof.redundant), (1, 3));
}

#[test]
fn the_spatial_slider_crank_is_redundant_three_times_in_its_loop() {
    let (mech, scen) = read("robots/slider_crank.urdf", "robots/slider_crank.json");
    let model = spatial::build(&mech, &[]);
    assert_eq!((model.nv(), model.m()), (18, 20));
    let r = spatial::redundancy(&model, &model.q0());
    assert_eq!((r.equations, r.rank, r.redundant()), (20, 17, 3));
    // In row order the dependent equations are the loop joint's out-of-plane ones.
    let pin = mech.joint_id("piston_pin").unwrap();
    let labels: Vec<(usize, &str)> = r
        .dependent_rows
        .iter()
        .map(|&row| (model.row_joint(row), model.row_label(row)))
        .collect();
    assert_eq!(
        labels,
        vec![
            (pin, "position along the axis"),
            (pin, "rotation about u1"),
            (pin, "rotation about u2"),
        ]
    );
    // Every joint of the loop shares the out-of-plane reactions.
    let joints = Redundancy::joints_of(&model, mech.joints.len(), &r.non_unique_rows);
    assert_eq!(joints.len(), 4);
    // The scene's warning names them.
    let scene = Scene::new(mech, &scen, ModelChoice::Spatial).unwrap();
    let w = scene
        .warnings
        .iter()
        .find(|w| w.code == "redundant_constraints")
        .expect("a redundancy warning");
    for name in ["crank_joint", "crank_pin", "slider", "piston_pin"] {
        assert!(w.message.contains(name), "{}", w.message);
    }
    assert!(w.message.starts_with("3 of the 20"), "{}", w.message);
}

#[test]
fn a_tree_arm_and_the_spatial_loop_have_no_redundancy() {
    for urdf in ["robots/arm6.urdf", "robots/rsur.urdf"] {
        let mech = tribo::urdf::read_urdf(Path::new(urdf)).unwrap();
        let model = spatial::build(&mech, &[]);
        let r = spatial::redundancy(&model, &model.q0());
        assert_eq!(r.redundant(), 0, "{urdf}");
        assert!(r.non_unique_rows.is_empty() && r.dependent_rows.is_empty());
    }
}

#[test]
fn two_crank_turns_repeat_the_first() {
    // The branch hints keep the crank angle counting past π and 2π: the second turn repeats the
    // first (the motion is periodic, and so is everything computed from it).
    let (mech, mut scen) = read("robots/rsur.urdf", "robots/rsur.json");
    if let tribo::scenario::Drive::Constant { steps, .. } = &mut scen.drive {
        *steps = 144;
    }
    let scene = Scene::new(mech, &scen, ModelChoice::Auto).unwrap();
    let report = Analysis::new(&scene).run(&Options::default()).unwrap();
    assert_eq!(report.steps.len(), 144);
    let scale = report
        .steps
        .iter()
        .fold(0.0f64, |m, s| m.max(s.drive_efforts.0[0].1.abs()));
    for k in 0..72 {
        let (a, b) = (&report.steps[k], &report.steps[k + 72]);
        let (ea, eb) = (a.drive_efforts.0[0].1, b.drive_efforts.0[0].1);
        assert!(
            (ea - eb).abs() < 1e-8 * scale,
            "step {k}: {ea} vs {eb} a turn later"
        );
        for ((name, ja), (_, jb)) in a.joints.0.iter().zip(&b.joints.0) {
            for c in 0..3 {
                assert!(
                    (ja.force[c] - jb.force[c]).abs() < 1e-7 * (1.0 + ja.force[c].abs()),
                    "step {k} {name}"
                );
            }
        }
    }
}

fn tribo(args: &[&str]) -> (bool, String, String) {
    let out = Command::cargo_bin("tribo")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_describes_the_spatial_model() {
    let (ok, out, err) = tribo(&["check", "robots/rsur.urdf"]);
    assert!(ok, "{err}");
    for want in [
        "model: spatial (joint `ball` is spherical)",
        "degrees of freedom: 1 (24 coordinates, 23 constraint equations, rank 23, 0 redundant)",
        "pin_radius 0.02 m (geometry: collision cylinder #1 of link crank)",
        "thrust_radius 0.025 m (tag)",
        "bending_arm 0.05 m (tag)",
        "ball_radius 0.012 m (tag)",
        "spatial law: torque = 0.001200·|F| opposing the relative angular velocity",
    ] {
        assert!(out.contains(want), "`{want}` missing:\n{out}");
    }
    // A planar mechanism: what the spatial model would make of it.
    let (ok, out, err) = tribo(&["check", "robots/slider_crank.urdf"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("with --model spatial: 18 coordinates, 20 constraint equations, 3 redundant (piston_pin position along the axis; piston_pin rotation about u1; piston_pin rotation about u2)"),
        "{out}"
    );
}

#[test]
fn analyse_the_spatial_robots_from_the_command_line() {
    for (urdf, scen) in [
        ("robots/rsur.urdf", "robots/rsur.json"),
        ("robots/arm6.urdf", "robots/arm6.json"),
    ] {
        let (ok, out, err) = tribo(&["analyse", urdf, "--scenario", scen, "--format", "json"]);
        assert!(ok, "{urdf}: {err}");
        let report: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(report["model"], "spatial");
    }
}

/// `tribo check --model`: which model it uses and why, as analyse would; with a scenario, which
/// path the dynamics take.
#[test]
fn check_shows_the_model_it_would_use_and_why() {
    // Planar, chosen automatically, and why.
    let (ok, out, err) = tribo(&["check", "robots/slider_crank.urdf"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("model: planar, normal [0.000, 0.000, 1.000] (chosen automatically: every revolute axis along the normal, every prismatic axis in the plane)"),
        "{out}"
    );
    // Forced spatial on a planar mechanism: redundant, and the equations named.
    let (ok, out, err) = tribo(&["check", "robots/slider_crank.urdf", "--model", "spatial"]);
    assert!(ok, "{err}");
    for want in [
        "model: spatial (forced by --model spatial; the mechanism is planar)",
        "degrees of freedom: 1 (18 coordinates, 20 constraint equations, rank 17, 3 redundant)",
        "redundant equations (3)",
    ] {
        assert!(out.contains(want), "`{want}` missing:\n{out}");
    }
    // Forced spatial where auto would choose it anyway: the reason too.
    let (ok, out, err) = tribo(&["check", "robots/rsur.urdf", "--model", "spatial"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("model: spatial (--model spatial; joint `ball` is spherical)"),
        "{out}"
    );
    // Planar asked of a spatial mechanism: bad input at the joint, as for analyse.
    let (ok, out, err) = tribo(&["check", "robots/rsur.urdf", "--model", "planar"]);
    assert!(!ok && out.is_empty(), "{out}");
    assert!(
        err.starts_with("robots/rsur.urdf:")
            && err.contains("--model planar: the mechanism is not planar"),
        "{err}"
    );
    let (ok, _, err2) = tribo(&[
        "analyse",
        "robots/rsur.urdf",
        "--scenario",
        "robots/rsur.json",
        "--model",
        "planar",
    ]);
    assert!(!ok);
    assert_eq!(
        err.lines().next(),
        err2.lines().next(),
        "check and analyse agree"
    );
    // With a scenario: the dynamics' path.
    let (ok, out, err) = tribo(&[
        "check",
        "robots/arm6.urdf",
        "--scenario",
        "robots/arm6.json",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("dynamics: tree (a fully driven tree"), "{out}");
    let (ok, out, err) = tribo(&[
        "check",
        "robots/rsur.urdf",
        "--scenario",
        "robots/rsur.json",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("dynamics: general (loop joints"), "{out}");
}
