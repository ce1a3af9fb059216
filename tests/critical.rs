//! Critical friction of the shipped slider-crank's slider, against the closed form of the design
//! notes (fact 5): without other friction and without loads across the slider, the rod can no longer
//! push the piston when μ·tan β reaches 1 for the largest rod angle β, sin β = r/l.

use std::path::Path;
use tribo::analysis::Options;
use tribo::critical::critical_friction;
use tribo::scene::ModelChoice;

#[test]
fn slider_locks_at_one_over_tan_of_the_largest_rod_angle() {
    let mut mech = tribo::urdf::read_urdf(Path::new("robots/slider_crank.urdf")).unwrap();
    for j in &mut mech.joints {
        if j.name != "slider" {
            j.friction = None;
        }
    }
    // A constant force along the slider and no gravity: the rod force is what loads the slider
    // sideways, so locking happens where the rod angle is largest (crank at ±90°).
    let text = r#"{"gravity": [0, 0, 0], "drive": {"joint": "crank_joint", "speed": "10rpm", "start": "0deg", "step": "1deg", "steps": 360},
                   "loads": [{"link": "piston", "force": [-1000, 0, 0]}]}"#;
    let scenario =
        tribo::scenario::read::parse_scenario(text, Path::new("quasi_static.json")).unwrap();
    let result =
        critical_friction(&mech, &scenario, ModelChoice::Auto, &Options::default()).unwrap();
    let slider = result.iter().find(|c| c.joint == "slider").unwrap();
    let (r, l): (f64, f64) = (0.0762, 0.286);
    let beta = (r / l).asin();
    let expected = 1.0 / beta.tan();
    let got = slider.critical.expect("the slider locks");
    // The samples are 1° apart, so the largest sampled rod angle is within 1° of crank angle of
    // the maximum; inertia at 10 rpm shifts it by far less than that.
    assert!(
        (got - expected).abs() < 2e-3 * expected,
        "critical μ {got} vs 1/tan β = {expected}"
    );
    assert!(
        slider
            .reason
            .as_deref()
            .unwrap_or("")
            .contains("self-locking"),
        "{:?}",
        slider.reason
    );
}
