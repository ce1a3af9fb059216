//! Kinematics checked against finite differences of the position solution: velocities (eq. 3)
//! against central differences of q, accelerations (eq. 4) against central differences of q̇.
//! The position solve is Newton on φ = 0 and shares no code path with γ.

use tribo::analysis::{Analysis, Options};
use tribo::scenario::{Drive, Named, Scenario};
use tribo::scene::{ModelChoice, Scene};
use tribo::units::Quantity;

fn scene(urdf: &str, joint: &str, speed: f64, start: f64, step: f64, steps: usize) -> Scene {
    let mech = tribo::urdf::read_urdf(std::path::Path::new(urdf)).expect("shipped URDF reads");
    let scenario = Scenario {
        gravity: nalgebra::Vector3::new(0.0, -9.80665, 0.0),
        drive: Drive::Constant {
            joint: Named {
                name: joint.into(),
                pos: None,
            },
            speed: Quantity::si(speed),
            start: Quantity::si(start),
            step: Quantity::si(step),
            steps,
            pos: None,
            value_pos: Default::default(),
        },
        loads: vec![],
        source: None,
    };
    Scene::new(mech, &scenario, ModelChoice::Auto).expect("scene builds")
}

/// States at θ − h, θ, θ + h, as (q, q̇, q̈).
fn three_states(s: &Scene) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut a = Analysis::new(s);
    (0..3)
        .map(|k| {
            a.sample(k, &Options::default()).expect("sample solves");
            (
                a.kin.q.as_slice().to_vec(),
                a.kin.v.as_slice().to_vec(),
                a.kin.vdot.as_slice().to_vec(),
            )
        })
        .collect()
}

fn check_against_differences(urdf: &str, joint: &str) {
    let speed = 150.0; // rad/s
    let h = 1e-5; // rad
    for theta in [0.3, 1.4, 2.9, 4.0, 5.5] {
        let s = scene(urdf, joint, speed, theta - h, h, 3);
        let st = three_states(&s);
        let dt = h / speed;
        let (q_m, q_0, q_p) = (&st[0].0, &st[1].0, &st[2].0);
        let (qd_m, qd_0, qd_p) = (&st[0].1, &st[1].1, &st[2].1);
        let vscale = qd_0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let ascale = st[1].2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..q_0.len() {
            let fd_v = (q_p[i] - q_m[i]) / (2.0 * dt);
            assert!(
                (fd_v - qd_0[i]).abs() < 1e-6 * vscale,
                "{urdf} θ={theta} q̇[{i}]: {} vs fd {fd_v}",
                qd_0[i]
            );
            let fd_a = (qd_p[i] - qd_m[i]) / (2.0 * dt);
            assert!(
                (fd_a - st[1].2[i]).abs() < 1e-5 * ascale,
                "{urdf} θ={theta} q̈[{i}]: {} vs fd {fd_a}",
                st[1].2[i]
            );
        }
    }
}

#[test]
fn slider_crank_rates_match_finite_differences() {
    check_against_differences("robots/slider_crank.urdf", "crank_joint");
}

#[test]
fn four_bar_rates_match_finite_differences() {
    check_against_differences("robots/four_bar.urdf", "crank_joint");
}

#[test]
fn slider_crank_closes_its_loop_at_every_sample() {
    // The piston pin must stay on the piston axis (y = 0) and at distance l from the crank pin.
    let s = scene(
        "robots/slider_crank.urdf",
        "crank_joint",
        209.44,
        0.0,
        0.1,
        63,
    );
    let mut a = Analysis::new(&s);
    for k in 0..63 {
        a.sample(k, &Options::default()).unwrap();
        let theta = 0.1 * k as f64;
        // Closed form: piston x = r cos θ + sqrt(l² − r² sin² θ).
        let (r, l) = (0.0762, 0.286);
        let x = r * theta.cos() + (l * l - (r * theta.sin()).powi(2)).sqrt();
        let link = s.mechanism.link_id("piston").unwrap();
        let nv = s.model.nv();
        let motions = s
            .model
            .link_motions(a.kin.q.as_slice(), &vec![0.0; nv], &vec![0.0; nv]);
        let piston = motions.iter().find(|(l, _)| *l == link).unwrap().1.com;
        assert!(
            (piston.x - x).abs() < 1e-12,
            "sample {k}: {} vs {x}",
            piston.x
        );
        assert!(piston.y.abs() < 1e-12);
    }
}

/// The position solve starts with chord steps from the last sample's factorisation of φ_q
/// (one factorisation per sample instead of two): it must land on the solution Newton finds from
/// the same prediction, to the position tolerance, and so give the same rates and the same drive
/// effort. Short steps (the chord path), long steps (chord steps rejected for Newton, or the
/// continuation), and a four-bar.
#[test]
fn chord_steps_reach_the_newton_solution() {
    for (urdf, step, steps) in [
        ("robots/slider_crank.urdf", 0.087, 72),
        ("robots/slider_crank.urdf", 0.6, 12),
        ("robots/four_bar.urdf", 0.087, 72),
        ("robots/four_bar.urdf", 0.5, 13),
    ] {
        let s = scene(urdf, "crank_joint", 150.0, 0.2, step, steps);
        let mut chord = Analysis::new(&s);
        let mut newton = Analysis::new(&s);
        newton.kin.without_chord();
        let l = s.model.length_scale();
        for k in 0..steps {
            let a = chord.sample(k, &Options::default()).unwrap();
            let b = newton.sample(k, &Options::default()).unwrap();
            let what = format!("{urdf}, step {step}, sample {k}");
            for i in 0..s.model.nv() {
                let scale = if s.model.velocity_is_angular(i) {
                    1.0
                } else {
                    l
                };
                let dq = (chord.kin.q[i] - newton.kin.q[i]).abs() / scale;
                assert!(dq < 1e-12, "{what}: q[{i}] differs by {dq:e}");
            }
            let close = |x: &[f64], y: &[f64], what: &str| {
                let m = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (u, v) in x.iter().zip(y) {
                    assert!((u - v).abs() <= 1e-11 * m, "{what}: {u} against {v}");
                }
            };
            close(chord.kin.v.as_slice(), newton.kin.v.as_slice(), &what);
            close(chord.kin.vdot.as_slice(), newton.kin.vdot.as_slice(), &what);
            close(a.lambda.as_slice(), b.lambda.as_slice(), &what);
        }
    }
}

/// The planar slider-crank driven at 150 rad/s in 5° steps (40 samples), for the prediction
/// tests: the scene and the time step.
fn slider_crank_at_five_degrees() -> (Scene, f64) {
    let (speed, step) = (150.0, 5f64.to_radians());
    let s = scene(
        "robots/slider_crank.urdf",
        "crank_joint",
        speed,
        0.2,
        step,
        40,
    );
    (s, step / speed)
}

/// Largest difference of two configurations of `model`, lengths relative to its length scale
/// (scale-free).
fn scaled_error(
    model: &dyn tribo::constraints::Model,
    x: &nalgebra::DVector<f64>,
    y: &nalgebra::DVector<f64>,
) -> f64 {
    let l = model.length_scale();
    (0..model.nv()).fold(0.0f64, |m, i| {
        let scale = if model.velocity_is_angular(i) { 1.0 } else { l };
        m.max((x[i] - y[i]).abs() / scale)
    })
}

/// The prediction that starts each sample's position solve ([`Kinematics::predict`]): on the
/// planar slider-crank at 5° steps, from the third sample on (fifth order with two samples of
/// history, eighth from the fourth sample: see the next test) it lands within 2e-8 of the
/// solution (scale-free; 6e-9 observed at fifth order), over a thousand times closer than the
/// second-order prediction without history (3e-5).
#[test]
fn the_prediction_is_fifth_order_on_a_planar_trajectory() {
    let (s, dt) = slider_crank_at_five_degrees();
    let model = s.model.as_ref();
    let mut a = Analysis::new(&s);
    let (mut fifth, mut second) = (0.0f64, 0.0f64);
    for k in 0..40 {
        // The solution of sample k − 1 with the history before it.
        let mut ahead = a.kin.clone();
        a.sample(k, &Options::default()).unwrap();
        if k < 3 {
            continue;
        }
        let mut plain = ahead.clone();
        ahead.predict(model, dt);
        plain.forget_predictor();
        plain.predict(model, dt);
        fifth = fifth.max(scaled_error(model, &ahead.q, &a.kin.q));
        second = second.max(scaled_error(model, &plain.q, &a.kin.q));
    }
    assert!(fifth < 2e-8, "prediction off by {fifth:e}");
    assert!(
        fifth < 1e-3 * second,
        "{fifth:e} against {second:e} at second order"
    );
}

/// With three samples of history at one step (from the fourth sample on) the prediction is of
/// eighth order ([`Kinematics::predict`]): on the planar slider-crank at 5° steps it lands within
/// 5e-10 of the solution (scale-free; 1.1e-10 observed), fifty times closer than the fifth order
/// above (6e-9 observed), so that a single chord step usually closes the loop.
#[test]
fn the_prediction_is_eighth_order_with_three_samples_of_history() {
    let (s, dt) = slider_crank_at_five_degrees();
    let model = s.model.as_ref();
    let mut a = Analysis::new(&s);
    let mut eighth = 0.0f64;
    for k in 0..40 {
        let mut ahead = a.kin.clone();
        a.sample(k, &Options::default()).unwrap();
        if k < 4 {
            continue;
        }
        ahead.predict(model, dt);
        eighth = eighth.max(scaled_error(model, &ahead.q, &a.kin.q));
    }
    assert!(eighth < 5e-10, "prediction off by {eighth:e}");
}

/// The planar evaluation walks a pin's two rows together ([`RowBlock`]); its φ, φ_q and bias
/// are the row-by-row ones bit for bit (the model without a plan evaluates a row at a time), at
/// configurations off the constraints with nonzero velocities, on the slider-crank and the
/// four-bar. The plan pairs exactly the revolute joints' rows.
#[test]
fn paired_pin_rows_evaluate_as_the_rows_one_at_a_time() {
    use tribo::constraints::planar::{build, detect_plane, RowBlock};
    use tribo::constraints::{ConstraintEval, Model};
    for (urdf, pins) in [("robots/slider_crank.urdf", 3), ("robots/four_bar.urdf", 4)] {
        let mech = tribo::urdf::read_urdf(std::path::Path::new(urdf)).unwrap();
        let driven = [mech.joint_id("crank_joint").unwrap()];
        let paired = build(&mech, detect_plane(&mech).unwrap(), &driven);
        let n_pins = paired
            .plan
            .iter()
            .filter(|b| matches!(b, RowBlock::Pin(_)))
            .count();
        assert_eq!(n_pins, pins, "{urdf}: {:?}", paired.plan);
        let mut single = paired.clone();
        single.plan.clear();
        let (m, nv) = (paired.m(), paired.nv());
        for k in 0..5 {
            let q: Vec<f64> = paired
                .q0()
                .iter()
                .enumerate()
                .map(|(i, q)| q + 0.1 * (k as f64 + 1.0) * ((i as f64) * 0.7).sin())
                .collect();
            let v: Vec<f64> = (0..nv).map(|i| (i as f64 * 1.3 + k as f64).cos()).collect();
            let (mut a, mut b) = (ConstraintEval::new(m, nv), ConstraintEval::new(m, nv));
            paired.eval(&q, &v, &mut a);
            single.eval(&q, &v, &mut b);
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a.phi.as_slice()), bits(b.phi.as_slice()), "{urdf}: φ");
            assert_eq!(bits(&a.jac.val), bits(&b.jac.val), "{urdf}: φ_q");
            assert_eq!(a.jac.col, b.jac.col, "{urdf}: φ_q's pattern");
            assert_eq!(
                bits(a.bias.as_slice()),
                bits(b.bias.as_slice()),
                "{urdf}: bias"
            );
            assert!(a.phi.amax() > 1e-3, "{urdf}: off the constraints");
        }
    }
}

/// The position solve's last chord step evaluates φ_q together with φ when it expects to converge,
/// and the factorisation at the solution then uses that φ_q: it must be the one at the solution.
/// After every sample of the shipped slider-crank (two chord steps a sample, the second with φ_q)
/// the evaluation left behind equals a fresh one at the solved q, bit for bit, and φ there is at
/// the drive targets.
#[test]
fn the_jacobian_left_by_a_position_solve_is_the_one_at_the_solution() {
    let mech = tribo::urdf::read_urdf(std::path::Path::new("robots/slider_crank.urdf")).unwrap();
    let scenario =
        tribo::scenario::read::read_scenario(std::path::Path::new("robots/slider_crank.json"))
            .unwrap();
    let s = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
    let mut a = Analysis::new(&s);
    let model = s.model.as_ref();
    let mut fresh = tribo::constraints::ConstraintEval::new(model.m(), model.nv());
    for k in 0..s.schedule.samples.len() {
        a.sample(k, &Options::default()).expect("sample solves");
        let zero = vec![0.0; model.nv()];
        model.eval(a.kin.q.as_slice(), &zero, &mut fresh);
        let (left, new) = (&a.kin.eval.jac, &fresh.jac);
        assert_eq!(left.col, new.col, "sample {k}: the pattern");
        let same = left
            .val
            .iter()
            .zip(&new.val)
            .all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same, "sample {k}: φ_q {:?} against {:?}", left.val, new.val);
        assert_eq!(a.kin.eval.phi, fresh.phi, "sample {k}: φ");
    }
}
