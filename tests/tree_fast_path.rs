//! The fast path of fully driven trees (issue 3, item 4): one backward pass over the tree, no
//! friction iteration, against the general path on the same scenes, with friction on.
//!
//! The general path is forced with `Kinematics::without_tree` (dense LU of the whole φ_q and the
//! friction solve of `--method`). Both must give the same report: reactions, friction, relative
//! velocities, friction ranges, drive efforts with and without friction, flags, to 1e-9 of the
//! largest value of each kind, and the fast path must not iterate. The robots: `robots/arm6.urdf`
//! with its shipped trajectory (which starts and ends at rest, so friction ranges at sign(0) are
//! covered); the two other tree URDFs of `tests/spatial_pinocchio.rs` driven through the Pinocchio
//! fixture's states; a planar tree with a prismatic joint in both models; the generated serial
//! chain of the scaling bench. Where the URDF has none, friction of every kind is added: journal,
//! thrust and bending at the revolutes, two-end contact at the prismatic joints, preload,
//! `<dynamics>` Coulomb friction and damping.

use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::model::{FrictionLaw, FrictionSpec, JointKind, Mechanism, Sourced, ValueSource};
use tribo::report::{Dynamics, Report};
use tribo::scene::{ModelChoice, Scene};
use tribo::solve::Method;

const RTOL: f64 = 1e-9;

fn analyse(scene: &Scene, general: bool, method: Method) -> Report {
    let mut analysis = Analysis::new(scene);
    if general {
        analysis.kin.without_tree();
    }
    analysis
        .run(&Options {
            method,
            ..Options::default()
        })
        .unwrap()
}

/// Largest absolute value of one kind over both reports.
fn scale(reports: [&Report; 2], f: impl Fn(&Report) -> Vec<f64>) -> f64 {
    reports
        .iter()
        .flat_map(|r| f(r))
        .fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The two reports agree in every reported quantity, to RTOL of the largest of each kind.
fn assert_same(fast: &Report, general: &Report, what: &str) {
    assert_eq!(fast.steps.len(), general.steps.len());
    let both = [fast, general];
    let forces = scale(both, |r| {
        r.steps
            .iter()
            .flat_map(|s| s.joints.0.iter().map(|(_, j)| j).flat_map(|j| j.force))
            .collect()
    });
    let moments = scale(both, |r| {
        r.steps
            .iter()
            .flat_map(|s| s.joints.0.iter().map(|(_, j)| j).flat_map(|j| j.moment))
            .collect()
    });
    let frictions = scale(both, |r| {
        r.steps
            .iter()
            .flat_map(|s| s.joints.0.iter().map(|(_, j)| j).map(|j| j.friction))
            .collect()
    });
    let efforts = scale(both, |r| {
        r.steps
            .iter()
            .flat_map(|s| s.drive_efforts.0.iter().map(|(_, e)| *e))
            .collect()
    });
    let rates = scale(both, |r| {
        r.steps
            .iter()
            .flat_map(|s| {
                s.joints
                    .0
                    .iter()
                    .map(|(_, j)| j)
                    .map(|j| j.relative_velocity)
            })
            .collect()
    });
    assert!(frictions > 0.0, "{what}: the scene has friction");
    let close = |a: f64, b: f64, s: f64, label: &str| {
        assert!(
            (a - b).abs() <= RTOL * s,
            "{what}: {label}: fast {a}, general {b} (scale {s})"
        );
    };
    for (f, g) in fast.steps.iter().zip(&general.steps) {
        let k = f.index;
        assert_eq!(f.flags, g.flags, "{what} step {k}: flags");
        for (name, jf) in &f.joints.0 {
            let jg = g.joints.get(name).unwrap();
            for i in 0..3 {
                close(
                    jf.force[i],
                    jg.force[i],
                    forces,
                    &format!("step {k} {name} force"),
                );
                close(
                    jf.moment[i],
                    jg.moment[i],
                    moments,
                    &format!("step {k} {name} moment"),
                );
            }
            close(
                jf.friction,
                jg.friction,
                frictions,
                &format!("step {k} {name} friction"),
            );
            close(
                jf.relative_velocity,
                jg.relative_velocity,
                rates,
                &format!("step {k} {name} relative velocity"),
            );
            match (jf.friction_range, jg.friction_range) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    close(a[0], b[0], frictions, &format!("step {k} {name} range"));
                    close(a[1], b[1], frictions, &format!("step {k} {name} range"));
                }
                (a, b) => panic!("{what} step {k} {name}: friction range {a:?} against {b:?}"),
            }
        }
        for (name, e) in &f.drive_efforts.0 {
            close(
                *e,
                *g.drive_efforts.get(name).unwrap(),
                efforts,
                &format!("step {k} {name} effort"),
            );
            let (ef, eg) = (
                *f.frictionless_drive_efforts.get(name).unwrap(),
                *g.frictionless_drive_efforts.get(name).unwrap(),
            );
            close(
                ef,
                eg,
                efforts,
                &format!("step {k} {name} frictionless effort"),
            );
        }
        assert_eq!(
            f.iterations, 0,
            "{what} step {k}: the fast path does not iterate"
        );
        assert!(
            f.residual < 1e-12,
            "{what} step {k}: residual {}",
            f.residual
        );
    }
}

/// The fast path is the one taken, and it agrees with the general path under every method.
fn check(scene: &Scene, what: &str) {
    let fast = analyse(scene, false, Method::Newton);
    assert_eq!(fast.summary.dynamics, Dynamics::Tree, "{what}");
    assert_eq!(fast.summary.total_iterations, 0, "{what}");
    for method in [Method::Newton, Method::Paper, Method::FixedPoint] {
        let general = analyse(scene, true, method);
        assert_eq!(general.summary.dynamics, Dynamics::General, "{what}");
        assert!(
            general.summary.total_iterations > 0,
            "{what}: the general path iterates on the friction"
        );
        assert_same(&fast, &general, &format!("{what} ({})", method.name()));
    }
}

#[test]
fn arm6_fast_path_matches_the_general_path() {
    let mech = tribo::urdf::read_urdf(Path::new("robots/arm6.urdf")).unwrap();
    let scenario = tribo::scenario::read::read_scenario(Path::new("robots/arm6.json")).unwrap();
    let scene = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
    assert_eq!(scene.model.name(), "spatial");
    check(&scene, "arm6");
}

/// Friction of every kind on every joint with a coordinate.
fn add_friction(mech: &mut Mechanism) {
    for (i, j) in mech.joints.iter_mut().enumerate() {
        let prismatic = j.kind == JointKind::Prismatic;
        if !(prismatic || j.kind.is_rotational()) {
            continue;
        }
        j.friction = Some(FrictionSpec {
            mu: 0.15 + 0.05 * i as f64,
            pin_radius: (!prismatic).then_some(Sourced {
                value: 0.02,
                source: ValueSource::Tag,
            }),
            law: if i % 2 == 0 {
                FrictionLaw::FrictionCircle
            } else {
                FrictionLaw::Linear
            },
            law_tagged: true,
            thrust_radius: if prismatic { 0.0 } else { 0.015 },
            bending_arm: (!prismatic).then_some(0.04),
            reaction_arm: prismatic.then_some(Sourced {
                value: 0.08,
                source: ValueSource::Tag,
            }),
            preload: 0.05,
            stiction_velocity: 0.0,
            ball_radius: None,
            pos: None,
        });
        j.coulomb = 0.02;
        j.damping = 0.01;
    }
}

/// A tree URDF of the Pinocchio fixture, driven through the fixture's states, with friction.
fn fixture_scene(name: &str, dir: &Path) -> Scene {
    let text = std::fs::read_to_string("tests/fixtures/pinocchio/reference.json").unwrap();
    let r: Value = serde_json::from_str(&text).unwrap();
    let robot = r["robots"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["urdf"].as_str().unwrap().ends_with(name))
        .unwrap();
    let names: Vec<&str> = robot["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let mut csv = String::from("time");
    for suffix in ["", ".vel", ".acc"] {
        for n in &names {
            let _ = write!(csv, ",{n}{suffix}");
        }
    }
    csv.push('\n');
    for (k, c) in robot["cases"].as_array().unwrap().iter().enumerate() {
        let _ = write!(csv, "{k}");
        for key in ["q", "v", "a"] {
            for n in &names {
                let _ = write!(csv, ",{:e}", c[key][n].as_f64().unwrap());
            }
        }
        csv.push('\n');
    }
    std::fs::write(dir.join("states.csv"), csv).unwrap();
    let scenario = serde_json::json!({
        "schema": "tribo.scenario/1",
        "gravity": r["gravity"],
        "trajectory": {"csv": "states.csv"},
    });
    let path = dir.join("scenario.json");
    std::fs::write(&path, scenario.to_string()).unwrap();
    let scenario = tribo::scenario::read::read_scenario(&path).unwrap();
    let mut mech = tribo::urdf::read_urdf(Path::new(robot["urdf"].as_str().unwrap())).unwrap();
    add_friction(&mut mech);
    Scene::new(mech, &scenario, ModelChoice::Spatial).unwrap()
}

#[test]
fn prismatic_arm_fast_path_matches_the_general_path() {
    let dir = tempfile::tempdir().unwrap();
    check(
        &fixture_scene("prismatic_arm.urdf", dir.path()),
        "prismatic_arm",
    );
}

#[test]
fn skew_chain_fast_path_matches_the_general_path() {
    let dir = tempfile::tempdir().unwrap();
    check(&fixture_scene("skew_chain.urdf", dir.path()), "skew_chain");
}

#[test]
fn mechanisms_with_loops_take_the_general_path() {
    for (urdf, json) in [
        ("robots/rsur.urdf", "robots/rsur.json"),
        ("robots/slider_crank.urdf", "robots/slider_crank.json"),
    ] {
        let mech = tribo::urdf::read_urdf(Path::new(urdf)).unwrap();
        let scenario = tribo::scenario::read::read_scenario(Path::new(json)).unwrap();
        let scene = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
        let report = Analysis::new(&scene).run(&Options::default()).unwrap();
        assert_eq!(report.summary.dynamics, Dynamics::General, "{urdf}");
    }
}

#[test]
fn generated_serial_chain_takes_the_fast_path() {
    let scene = tribo::bench::generate::serial_chain(25, 0.2)
        .scene()
        .unwrap();
    assert_eq!(scene.model.name(), "spatial");
    assert_eq!(scene.model.nv(), 150);
    check(&scene, "serial_chain(25)");
}

/// A planar tree (revolute, prismatic, revolute about z, in the xy plane), fully driven, taken
/// by the planar model (3 × 3 blocks) and, with `--model spatial`, by the spatial one.
const PLANAR_TREE: &str = r#"<robot name="planar_tree">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="2"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <link name="slide"><inertial><origin xyz="0.05 0.01 0"/><mass value="1"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial></link>
  <link name="tip"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
    <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
  <joint name="swing" type="continuous"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="extend" type="prismatic"><parent link="arm"/><child link="slide"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
  <joint name="wrist" type="continuous"><parent link="slide"/><child link="tip"/>
    <origin xyz="0.1 0.02 0"/><axis xyz="0 0 -1"/></joint>
</robot>"#;

fn planar_tree_scene(dir: &Path, choice: ModelChoice) -> Scene {
    let mut csv = String::from("time,swing,extend,wrist\n");
    for k in 0..40 {
        let t = 0.025 * k as f64;
        let _ = writeln!(
            csv,
            "{t},{},{},{}",
            1.5 * t + 0.4 * (3.0 * t).sin(),
            0.05 * (4.0 * t).sin(),
            -2.0 * t + 0.3 * (5.0 * t).cos()
        );
    }
    std::fs::write(dir.join("planar.csv"), csv).unwrap();
    let path = dir.join("planar.json");
    std::fs::write(
        &path,
        r#"{"schema": "tribo.scenario/1", "gravity": [0, -9.80665, 0], "trajectory": {"csv": "planar.csv"},
            "loads": [{"link": "tip", "force": [3, -20, 0], "point": [0.2, 0, 0]}]}"#,
    )
    .unwrap();
    let scenario = tribo::scenario::read::read_scenario(&path).unwrap();
    let mut mech = tribo::urdf::parse_urdf(PLANAR_TREE, &dir.join("planar_tree.urdf")).unwrap();
    add_friction(&mut mech);
    Scene::new(mech, &scenario, choice).unwrap()
}

#[test]
fn planar_tree_fast_path_matches_the_general_path() {
    let dir = tempfile::tempdir().unwrap();
    let planar = planar_tree_scene(dir.path(), ModelChoice::Auto);
    assert_eq!(planar.model.name(), "planar");
    check(&planar, "planar tree (planar model)");
    let spatial = planar_tree_scene(dir.path(), ModelChoice::Spatial);
    assert_eq!(spatial.model.name(), "spatial");
    check(&spatial, "planar tree (spatial model)");
}

/// A fully driven spatial tree is positioned by forward kinematics (no Newton iteration), at the
/// configuration Newton on the constraints reaches: every sample of arm6, of the two Pinocchio
/// fixture trees (prismatic joints, skew axes) and of the planar tree in the spatial model.
#[test]
fn a_fully_driven_tree_is_positioned_by_forward_kinematics() {
    let mech = tribo::urdf::read_urdf(Path::new("robots/arm6.urdf")).unwrap();
    let scenario = tribo::scenario::read::read_scenario(Path::new("robots/arm6.json")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let scenes = [
        (
            "arm6",
            Scene::new(mech, &scenario, ModelChoice::Auto).unwrap(),
        ),
        (
            "prismatic_arm",
            fixture_scene("prismatic_arm.urdf", dir.path()),
        ),
        ("skew_chain", fixture_scene("skew_chain.urdf", dir.path())),
        (
            "planar tree",
            planar_tree_scene(dir.path(), ModelChoice::Spatial),
        ),
    ];
    for (what, scene) in &scenes {
        positioned_by_forward_kinematics(scene, what);
    }
}

fn positioned_by_forward_kinematics(scene: &Scene, what: &str) {
    use tribo::constraints::spatial::quat_from_slice;
    use tribo::kinematics::{DriveTargets, Kinematics};
    let model = scene.model.as_ref();
    assert_eq!(model.name(), "spatial");
    for (k, s) in scene.schedule.samples.iter().enumerate() {
        let targets = DriveTargets {
            position: s.position.clone(),
            velocity: s.velocity.clone(),
            acceleration: s.acceleration.clone(),
        };
        let mut fast = Kinematics::new(model);
        assert_eq!(
            fast.solve_position(model, &targets),
            Ok(0),
            "{what} sample {k}"
        );
        let mut general = Kinematics::new(model);
        general.without_tree();
        general.solve_position(model, &targets).unwrap();
        for (d, t) in model.drivers().iter().zip(&s.position) {
            let (x, _) = model
                .joint_coordinate(d.joint, fast.q.as_slice(), fast.v.as_slice())
                .unwrap();
            assert!((x - t).abs() < 1e-12, "{what} sample {k}: {x} against {t}");
        }
        let l = model.length_scale();
        for b in 0..model.nv() / 6 {
            let (qf, qg) = (&fast.q.as_slice()[7 * b..], &general.q.as_slice()[7 * b..]);
            for i in 0..3 {
                assert!(
                    (qf[i] - qg[i]).abs() < 1e-11 * l,
                    "{what} sample {k} body {b}"
                );
            }
            let turn = quat_from_slice(&qf[3..7]).angle_to(&quat_from_slice(&qg[3..7]));
            assert!(turn < 1e-11, "{what} sample {k} body {b}: {turn}");
        }
    }
}
