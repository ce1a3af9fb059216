//! At a velocity reversal (sign(0) = 0) the report gives the range of friction the sample admits.
//! Check it against the friction just before and just after the reversal: by continuity of the
//! one-sided solutions, the friction a hair's breadth on either side tends to the two bounds.

use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::report::Report;
use tribo::scene::{ModelChoice, Scene};

fn analyse(start_deg: f64, steps: usize) -> Report {
    let mech = tribo::urdf::read_urdf(Path::new("robots/slider_crank.urdf")).unwrap();
    let mut scenario =
        tribo::scenario::read::read_scenario(Path::new("robots/slider_crank.json")).unwrap();
    let tribo::scenario::Drive::Constant {
        start, steps: n, ..
    } = &mut scenario.drive
    else {
        unreachable!()
    };
    start.value = start_deg.to_radians();
    *n = steps;
    let scene = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
    Analysis::new(&scene).run(&Options::default()).unwrap()
}

#[test]
fn friction_range_at_reversals_matches_the_one_sided_limits() {
    // The slider reverses at 0° and 180°, the piston pin's relative rotation at 90° and 270°.
    for (deg, joint) in [
        (0.0, "slider"),
        (90.0, "piston_pin"),
        (180.0, "slider"),
        (270.0, "piston_pin"),
    ] {
        let at = analyse(deg, 1);
        let step = &at.steps[0];
        assert!(
            step.flags
                .iter()
                .any(|f| f == &format!("zero_relative_velocity:{joint}")),
            "{deg}°: {:?}",
            step.flags
        );
        let j = step.joints.get(joint).unwrap();
        assert_eq!(j.friction, 0.0);
        let [lo, hi] = j.friction_range.expect("a range at the reversal");
        assert!(lo < 0.0 && hi > 0.0, "{deg}°: [{lo}, {hi}]");
        let eps = 1e-6; // degrees
        let before = analyse(deg - eps, 1).steps[0]
            .joints
            .get(joint)
            .unwrap()
            .friction;
        let after = analyse(deg + eps, 1).steps[0]
            .joints
            .get(joint)
            .unwrap()
            .friction;
        let (a, b) = (before.min(after), before.max(after));
        assert!(
            before.signum() != after.signum(),
            "{deg}°: friction {before} before, {after} after"
        );
        let tol = 1e-5 * hi.abs().max(lo.abs());
        assert!(
            (a - lo).abs() < tol && (b - hi).abs() < tol,
            "{deg}°: range [{lo}, {hi}] vs one-sided [{a}, {b}]"
        );
        // No range where the joint moves.
        assert!(analyse(deg + 2.0, 1).steps[0]
            .joints
            .get(joint)
            .unwrap()
            .friction_range
            .is_none());
    }
}
