//! Frictionless inverse dynamics of tree robots against Pinocchio (issue 3, item 9).
//!
//! `tests/fixtures/pinocchio/reference.json` holds, from `scripts/pinocchio_reference.py`, for the
//! arm `robots/arm6.urdf` and two fixture robots (one with prismatic joints, one with joint axes
//! off the frame axes and a fixed joint), at several states (q, v, a): Pinocchio's `rnea` efforts
//! and joint forces `data.f`, parent on child at the joint origin in world axes. tribo is driven
//! through exactly those states by a trajectory CSV with `.vel` and `.acc` columns (one sample per
//! state) and analysed through the library with friction removed. Pinocchio's joint force includes
//! the actuator's effort, tribo's reaction does not: the test adds τ·axis (moment of a revolute
//! joint, force of a prismatic one). Agreement to 1e-9 of the largest value of each kind.

use nalgebra::Vector3;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::constraints::spatial::{self, BodyFrame};
use tribo::model::JointKind;
use tribo::scene::{ModelChoice, Scene};

const RTOL: f64 = 1e-9;

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

fn largest<'a>(it: impl Iterator<Item = &'a Value>, f: impl Fn(&Value) -> f64) -> f64 {
    it.map(f).fold(0.0f64, f64::max)
}

fn check_robot(robot: &Value, gravity: &Value) {
    let urdf = robot["urdf"].as_str().unwrap();
    let names: Vec<&str> = robot["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let cases = robot["cases"].as_array().unwrap();
    // The mechanism without friction.
    let mut mech = tribo::urdf::read_urdf(Path::new(urdf)).unwrap();
    for j in &mut mech.joints {
        j.friction = None;
        j.coulomb = 0.0;
        j.damping = 0.0;
    }
    // One trajectory sample per state, a second apart.
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("time");
    for suffix in ["", ".vel", ".acc"] {
        for n in &names {
            let _ = write!(csv, ",{n}{suffix}");
        }
    }
    csv.push('\n');
    for (k, c) in cases.iter().enumerate() {
        let _ = write!(csv, "{k}");
        for key in ["q", "v", "a"] {
            for n in &names {
                let _ = write!(csv, ",{:e}", c[key][n].as_f64().unwrap());
            }
        }
        csv.push('\n');
    }
    std::fs::write(dir.path().join("states.csv"), csv).unwrap();
    let scenario = serde_json::json!({
        "schema": "tribo.scenario/1",
        "gravity": gravity,
        "trajectory": {"csv": "states.csv"},
    });
    let scen_path = dir.path().join("scenario.json");
    std::fs::write(&scen_path, scenario.to_string()).unwrap();
    let scenario = tribo::scenario::read::read_scenario(&scen_path).unwrap();
    let scene = Scene::new(mech.clone(), &scenario, ModelChoice::Spatial).unwrap();
    let geometry = spatial::build(&mech, &[]);
    let opts = Options::default();
    let mut analysis = Analysis::new(&scene);

    let tau_scale = largest(cases.iter(), |c| {
        names
            .iter()
            .map(|n| c["tau"][n].as_f64().unwrap().abs())
            .fold(0.0, f64::max)
    });
    let f_scale = largest(cases.iter(), |c| {
        names
            .iter()
            .map(|n| vec3(&c["force"][n]).amax())
            .fold(0.0, f64::max)
    });
    let m_scale = largest(cases.iter(), |c| {
        names
            .iter()
            .map(|n| vec3(&c["moment"][n]).amax())
            .fold(0.0, f64::max)
    });
    for (k, c) in cases.iter().enumerate() {
        let r = analysis.sample(k, &opts).unwrap();
        let step = analysis.step(k, &r, &opts);
        let q = analysis.kin.q.as_slice();
        for n in &names {
            let id = mech.joint_id(n).unwrap();
            // The state reached is the one asked for.
            let (pos, rate) = scene
                .model
                .joint_coordinate(id, q, analysis.kin.v.as_slice())
                .unwrap();
            assert!(
                (pos - c["q"][n].as_f64().unwrap()).abs() < 1e-12,
                "{urdf} {n} position"
            );
            assert!(
                (rate - c["v"][n].as_f64().unwrap()).abs() < 1e-10,
                "{urdf} {n} rate"
            );
            let tau = c["tau"][n].as_f64().unwrap();
            let effort = *step.drive_efforts.get(n).unwrap();
            assert!(
                (effort - tau).abs() <= RTOL * tau_scale,
                "{urdf} case {k} {n}: tribo effort {effort}, Pinocchio {tau} (scale {tau_scale})"
            );
            let j = step.joints.get(n).unwrap();
            let sj = &geometry.joints[id];
            let axis = BodyFrame::of(sj.parent, q, &[]).rot * sj.axis_on_parent();
            let (mut force, mut moment) = (Vector3::from(j.force), Vector3::from(j.moment));
            if mech.joints[id].kind == JointKind::Prismatic {
                force += axis * effort;
            } else {
                moment += axis * effort;
            }
            let (pf, pm) = (vec3(&c["force"][n]), vec3(&c["moment"][n]));
            assert!(
                (force - pf).amax() <= RTOL * f_scale,
                "{urdf} case {k} {n}: force {force:?} against Pinocchio {pf:?} (scale {f_scale})"
            );
            assert!(
                (moment - pm).amax() <= RTOL * m_scale,
                "{urdf} case {k} {n}: moment {moment:?} against Pinocchio {pm:?} (scale {m_scale})"
            );
        }
    }
}

fn reference() -> Value {
    let text = std::fs::read_to_string("tests/fixtures/pinocchio/reference.json").unwrap();
    serde_json::from_str(&text).unwrap()
}

fn robot(name: &str) -> (Value, Value) {
    let r = reference();
    let robot = r["robots"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["urdf"].as_str().unwrap().ends_with(name))
        .unwrap_or_else(|| panic!("{name} in the fixture"))
        .clone();
    (robot, r["gravity"].clone())
}

#[test]
fn arm6_matches_pinocchio() {
    let (r, g) = robot("arm6.urdf");
    check_robot(&r, &g);
}

#[test]
fn prismatic_arm_matches_pinocchio() {
    let (r, g) = robot("prismatic_arm.urdf");
    check_robot(&r, &g);
}

#[test]
fn skew_chain_matches_pinocchio() {
    let (r, g) = robot("skew_chain.urdf");
    check_robot(&r, &g);
}

#[test]
fn the_fixture_covers_every_robot() {
    let r = reference();
    assert_eq!(r["robots"].as_array().unwrap().len(), 3);
    for robot in r["robots"].as_array().unwrap() {
        assert!(robot["cases"].as_array().unwrap().len() >= 4);
    }
}
