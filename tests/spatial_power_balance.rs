//! Power balance for spatial mechanisms with friction in every joint: at every sample,
//!
//!   Σ drive_effort·drive_speed = dKE/dt − P(gravity, loads, springs) − Σ_joints friction·relative_velocity
//!
//! with KE = Σ ½m‖v‖² + ½ωᵀI_wω (I_w = R J′ Rᵀ, the inertia in world axes), so
//! dKE/dt = Σ m v·a + ωᵀI_wα. Ideal reactions do no work, whatever their redundancy; friction on a
//! revolute or prismatic joint dissipates friction × relative velocity, and on a ball joint the
//! torque −h·ω_rel/|ω_rel| dissipates −h|ω_rel| = friction × relative_velocity as reported.
//! Motions and orientations come from the library's workspace after each sample.

use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::constraints::spatial::quat_from_slice;
use tribo::scene::{AppliedLoad, ModelChoice, Scene};
use tribo::solve::Method;

fn scene(urdf: &str, scenario: &str) -> Scene {
    let mech = tribo::urdf::read_urdf(Path::new(urdf)).unwrap();
    let scenario = tribo::scenario::read::read_scenario(Path::new(scenario)).unwrap();
    Scene::new(mech, &scenario, ModelChoice::Auto).unwrap()
}

/// Checks the balance at every sample; returns the largest friction dissipation (to make sure
/// friction was there at all).
fn check_balance(scene: &Scene, method: Method) -> f64 {
    assert_eq!(scene.model.name(), "spatial");
    let opts = Options {
        method,
        link_states: true,
        ..Options::default()
    };
    let mut analysis = Analysis::new(scene);
    let model = scene.model.as_ref();
    let mech = &scene.mechanism;
    let (mut drive, mut rhs) = (Vec::new(), Vec::new());
    let mut max_friction: f64 = 0.0;
    for k in 0..scene.schedule.samples.len() {
        let r = analysis.sample(k, &opts).unwrap();
        let step = analysis.step(k, &r, &opts);
        let q = analysis.kin.q.as_slice().to_vec();
        let v = analysis.kin.v.as_slice().to_vec();
        let vdot = analysis.kin.vdot.as_slice().to_vec();
        let (mut dke, mut pext) = (0.0, 0.0);
        for (b, (link, m)) in model.link_motions(&q, &v, &vdot).iter().enumerate() {
            let l = &mech.links[*link];
            let rot = quat_from_slice(&q[7 * b + 3..7 * b + 7]).to_rotation_matrix();
            let iw = rot.matrix() * l.inertia * rot.matrix().transpose();
            dke += l.mass * m.velocity.dot(&m.acceleration)
                + m.angular_velocity.dot(&(iw * m.angular_acceleration));
            pext += l.mass * scene.gravity.dot(&m.velocity);
        }
        let sample = &scene.schedule.samples[k];
        for load in &scene.loads {
            match load {
                AppliedLoad::Force { at, kind } => {
                    let f = kind.at_sample(k);
                    let (_, pv) = model.point_motion(at.link, &at.point, &q, &v);
                    pext += f.dot(&pv);
                }
                AppliedLoad::Spring {
                    a,
                    b,
                    stiffness,
                    rest_length,
                    damping,
                } => {
                    let (pa, va) = model.point_motion(a.link, &a.point, &q, &v);
                    let (pb, vb) = model.point_motion(b.link, &b.point, &q, &v);
                    let d = pb - pa;
                    let len = d.norm();
                    let e = d / len;
                    let rate = e.dot(&(vb - va));
                    let tension = stiffness * (len - rest_length) + damping * rate;
                    pext -= tension * rate;
                }
            }
        }
        let pf: f64 = step
            .joints
            .0
            .iter()
            .map(|(_, j)| j.friction * j.relative_velocity)
            .sum();
        for (_, j) in &step.joints.0 {
            assert!(
                j.friction * j.relative_velocity <= 1e-12,
                "friction must dissipate"
            );
        }
        max_friction = max_friction.max(-pf);
        let pd: f64 = step
            .drive_efforts
            .0
            .iter()
            .zip(&sample.velocity)
            .map(|((_, e), s)| e * s)
            .sum();
        drive.push(pd);
        rhs.push(dke - pext - pf);
    }
    let scale = drive.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    for (k, (d, r)) in drive.iter().zip(&rhs).enumerate() {
        assert!(
            (d - r).abs() <= 1e-9 * scale,
            "sample {k}: drive power {d}, dKE/dt − P_ext − P_friction {r} (scale {scale})"
        );
    }
    max_friction
}

// Regression: the analysis asked for the friction geometry without the velocities, so a ball
// joint's friction (which opposes the relative angular velocity) was reported but not applied.
#[test]
fn rsur_power_balance_with_friction() {
    let scene = scene("robots/rsur.urdf", "robots/rsur.json");
    assert_eq!(scene.dof.dof, 1);
    for method in [Method::Newton, Method::Paper] {
        let pf = check_balance(&scene, method);
        assert!(pf > 0.0, "friction dissipates power");
    }
}

#[test]
fn arm6_power_balance_with_friction() {
    let scene = scene("robots/arm6.urdf", "robots/arm6.json");
    assert_eq!(scene.dof.dof, 6);
    let pf = check_balance(&scene, Method::Newton);
    assert!(pf > 0.0, "friction dissipates power");
}
