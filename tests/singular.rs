//! A mechanism that passes through a singular position: a parallelogram four-bar driven through
//! its flat (change-point) configuration. That sample has no unique solution and is reported as
//! such; with `run_skipping` the others are still solved, and correctly: in a parallelogram the
//! coupler keeps its orientation and the rocker turns with the crank.

use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::scene::{ModelChoice, Scene};

const PARALLELOGRAM: &str = r#"<robot name="parallelogram" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank"><inertial><origin xyz="0.05 0 0"/><mass value="0.2"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="2e-4"/></inertial></link>
  <link name="coupler"><inertial><origin xyz="0.15 0 0"/><mass value="0.5"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="4e-3" iyz="0" izz="4e-3"/></inertial></link>
  <link name="rocker"><inertial><origin xyz="0.05 0 0"/><mass value="0.2"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="2e-4"/></inertial></link>
  <joint name="crank_joint" type="continuous"><parent link="ground"/><child link="crank"/><origin rpy="0 0 1.5707963267948966"/><axis xyz="0 0 1"/>
    <tribo:friction mu="0.1" pin_radius="0.01"/></joint>
  <joint name="coupler_joint" type="continuous"><parent link="crank"/><child link="coupler"/><origin xyz="0.1 0 0" rpy="0 0 -1.5707963267948966"/><axis xyz="0 0 1"/>
    <tribo:friction mu="0.1" pin_radius="0.01"/></joint>
  <joint name="rocker_joint" type="continuous"><parent link="ground"/><child link="rocker"/><origin xyz="0.3 0 0" rpy="0 0 1.5707963267948966"/><axis xyz="0 0 1"/>
    <tribo:friction mu="0.1" pin_radius="0.01"/></joint>
  <tribo:loop_joint name="rocker_pin" type="revolute"><parent link="coupler"/><child link="rocker"/><origin xyz="0.3 0 0"/><tribo:child_origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
    <tribo:friction mu="0.1" pin_radius="0.01"/></tribo:loop_joint>
</robot>"#;

fn scene() -> Scene {
    let mech = tribo::urdf::parse_urdf(PARALLELOGRAM, Path::new("parallelogram.urdf")).unwrap();
    // Crank from 60° to 120° of joint angle in 5° steps: at 90° all links are on one line.
    let text = r#"{"gravity": [0, -9.80665, 0], "drive": {"joint": "crank_joint", "speed": "60rpm", "start": "60deg", "step": "5deg", "steps": 13},
                   "loads": [{"link": "rocker", "force": [0, -20, 0], "point": [0.1, 0, 0]}]}"#;
    let scenario =
        tribo::scenario::read::parse_scenario(text, Path::new("parallelogram.json")).unwrap();
    Scene::new(mech, &scenario, ModelChoice::Auto).unwrap()
}

#[test]
fn the_flat_position_has_no_solution_and_stops_a_plain_run() {
    let s = scene();
    let err = Analysis::new(&s).run(&Options::default()).unwrap_err();
    assert_eq!(err.exit_code(), 3);
    let msg = err.to_string();
    assert!(
        // Regression: the flat position was once reported as self-locking (the friction-augmented
        // matrix singular), or solved with φ_q's relative pivot at 9e-12 and its coupler turning.
        msg.contains("sample 6")
            && msg.contains("singular position")
            && !msg.contains("self-locking"),
        "{msg}"
    );
}

#[test]
fn the_other_samples_are_solved_and_right() {
    let s = scene();
    let (report, failures) = Analysis::new(&s)
        .run_skipping(&Options {
            link_states: true,
            ..Default::default()
        })
        .unwrap();
    assert_eq!(failures.len(), 1, "{failures:?}");
    assert!(report
        .summary
        .warnings
        .iter()
        .any(|w| w.code == "no_solution" && w.message.contains("sample 6")));
    let indices: Vec<usize> = report.steps.iter().map(|s| s.index).collect();
    assert_eq!(indices, (0..13).filter(|&k| k != 6).collect::<Vec<_>>());
    let omega = 2.0 * std::f64::consts::PI; // 60 rpm
    for step in &report.steps {
        let links = step.links.as_ref().unwrap();
        let w = |name: &str| links.get(name).unwrap().angular_velocity[2];
        assert!(
            w("coupler").abs() < 1e-9 * omega,
            "step {}: coupler turns at {}",
            step.index,
            w("coupler")
        );
        assert!(
            (w("rocker") - omega).abs() < 1e-9 * omega,
            "step {}: rocker at {}",
            step.index,
            w("rocker")
        );
        assert!(step.drive_efforts.0[0].1.is_finite());
    }
    // Samples next to the flat position are flagged as near-singular, or at least solved.
    assert!(report.steps.iter().all(|s| s.residual <= 1e-10));
}

/// Regression: whether the flat position was refused depended on where Newton stopped. Near a
/// singular position the constraint residual is quadratic in the distance from it and φ_q's pivot
/// linear, so that a position within the tolerance may have any pivot up to about 1e-6: from the
/// solved sample before, with its position moved by a little (as a different predictor would
/// start), the flat sample converged with pivots from 5e-12 to 1.2e-6 and was solved (torques up
/// to 1e8, flagged near-singular or not), refused as singular, or called self-locking. Now it is
/// refused as a singular position from every start: a singular position satisfies the
/// constraints within the tolerance there.
#[test]
fn singular_verdict_does_not_depend_on_where_newton_stops() {
    let s = scene();
    let mut pivots = Vec::new();
    for eps in [
        0.0, 1e-12, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2,
    ] {
        for pattern in 0..3 {
            let mut a = Analysis::new(&s);
            for k in 0..6 {
                a.sample(k, &Options::default()).unwrap();
            }
            for i in 0..a.kin.q.len() {
                a.kin.q[i] += eps
                    * match pattern {
                        0 => 1.0,
                        1 => [1.0, -1.0][i % 2],
                        _ => (i * 7 % 5) as f64 - 2.0,
                    };
            }
            let err = a.sample(6, &Options::default()).unwrap_err();
            let msg = err.to_string();
            assert!(
                err.exit_code() == 3
                    && msg.contains("sample 6")
                    && msg.contains("singular position")
                    && !msg.contains("self-locking"),
                "start moved by {eps:e} (pattern {pattern}): {msg}"
            );
            pivots.push(a.kin.lu.pivot_ratio());
            // The sample after is solved as before.
            let next = a.sample(7, &Options::default()).unwrap();
            assert!(next.residual <= 1e-10);
        }
    }
    // The starts reach the wide range of pivots that made the old verdict (pivot < 1e-10) vary.
    let (lo, hi) = pivots
        .iter()
        .fold((f64::MAX, 0.0f64), |(l, h), &p| (l.min(p), h.max(p)));
    assert!(lo < 1e-10 && hi > 1e-7, "pivots from {lo:e} to {hi:e}");
}
