//! Redundant constraints: the slider-crank with its piston pin duplicated (two coincident revolute
//! loop joints, 2 redundant equations). The physics is that of the plain slider-crank; the twin pins
//! share the pin force, and the minimum-norm multipliers split it evenly between them.

use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::report::Report;
use tribo::scene::{ModelChoice, Scene};

fn analyse(urdf_text: &str) -> Report {
    let mech = tribo::urdf::parse_urdf(urdf_text, Path::new("robots/slider_crank.urdf")).unwrap();
    let scenario =
        tribo::scenario::read::read_scenario(Path::new("robots/slider_crank.json")).unwrap();
    let scene = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
    Analysis::new(&scene).run(&Options::default()).unwrap()
}

fn with_twin_pin(text: &str, twin_mu: &str) -> String {
    let start = text.find("<tribo:loop_joint name=\"piston_pin\"").unwrap();
    let end =
        text[start..].find("</tribo:loop_joint>").unwrap() + start + "</tribo:loop_joint>".len();
    let twin = text[start..end]
        .replace("name=\"piston_pin\"", "name=\"piston_pin_twin\"")
        .replace("mu=\"0.3\"", &format!("mu=\"{twin_mu}\""));
    format!("{}\n{}{}", &text[..end], twin, &text[end..])
}

#[test]
fn duplicated_pin_splits_the_force_and_keeps_the_drive_torque() {
    let text = std::fs::read_to_string("robots/slider_crank.urdf").unwrap();
    let plain = analyse(&text);
    // Friction on both twins at the full μ: each carries half the load, so together they give the
    // same friction torque as the single pin (friction is linear in |F| along a fixed direction).
    let twin = analyse(&with_twin_pin(&text, "0.3"));
    assert!(twin
        .summary
        .warnings
        .iter()
        .any(|w| w.code == "redundant_constraints"));
    let scale = plain
        .steps
        .iter()
        .fold(0.0f64, |m, s| m.max(s.drive_efforts.0[0].1.abs()));
    let pin = |s: &tribo::report::Step| s.joints.get("piston_pin").unwrap().force;
    let fscale = plain.steps.iter().fold(0.0f64, |m, s| {
        m.max(pin(s).iter().fold(0.0f64, |a, v| a.max(v.abs())))
    });
    for (p, t) in plain.steps.iter().zip(&twin.steps) {
        let (ep, et) = (p.drive_efforts.0[0].1, t.drive_efforts.0[0].1);
        assert!(
            (ep - et).abs() < 1e-9 * scale,
            "step {}: {ep} vs {et}",
            p.index
        );
        let single = p.joints.get("piston_pin").unwrap().force;
        let a = t.joints.get("piston_pin").unwrap().force;
        let b = t.joints.get("piston_pin_twin").unwrap().force;
        for c in 0..3 {
            assert!(
                (a[c] - b[c]).abs() < 1e-9 * fscale,
                "step {}: twins differ",
                p.index
            );
            let sum = a[c] + b[c];
            assert!(
                (sum - single[c]).abs() < 1e-9 * fscale,
                "step {}: {sum} vs {}",
                p.index,
                single[c]
            );
        }
    }
}
