//! The planar/spatial equivalence (issue 3, item 6): the shipped slider-crank analysed with the
//! spatial model matches the planar model to 1e-9 in every in-plane quantity, although its
//! spatial joints over-constrain it three times (design notes, fact 6), and the out-of-plane
//! reactions are the minimum-norm ones: zero, since nothing loads the mechanism out of its plane.

use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::report::{Report, Step};
use tribo::scene::{ModelChoice, Scene};
use tribo::solve::{Criterion, Method};

fn analyse(urdf: &str, scenario: &str, choice: ModelChoice, method: Method) -> (Report, Scene) {
    let mech = tribo::urdf::read_urdf(Path::new(urdf)).unwrap();
    let scenario = tribo::scenario::read::read_scenario(Path::new(scenario)).unwrap();
    let scene = Scene::new(mech, &scenario, choice).unwrap();
    // Converged well below the comparison's 1e-9, so that what is compared is the formulation,
    // not where each iteration stopped (near a kink of a law the two may stop apart). The struct
    // update keeps this compiling when options are added.
    #[allow(clippy::needless_update)]
    let opts = Options {
        method,
        link_states: true,
        criterion: Criterion::Relative(1e-13),
        ..Options::default()
    };
    let report = Analysis::new(&scene).run(&opts).unwrap();
    (report, scene)
}

/// Largest |x| of a quantity over the steps, for relative comparisons.
fn scale(steps: &[Step], f: impl Fn(&Step) -> Vec<f64>) -> f64 {
    steps
        .iter()
        .flat_map(&f)
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .max(1e-300)
}

/// Compares a quantity to 1e-9 of its largest planar value, or of `floor` where that is larger
/// (a quantity that is zero in the plane, such as a revolute joint's moment about its axis, is
/// compared against the joint's force times the mechanism's size).
fn compare(
    label: &str,
    planar: &[Step],
    spatial: &[Step],
    floor: f64,
    f: impl Fn(&Step) -> Vec<f64>,
) {
    let s = scale(planar, &f).max(floor);
    for (p, q) in planar.iter().zip(spatial) {
        for (k, (a, b)) in f(p).iter().zip(f(q)).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9 * s,
                "{label}[{k}] at step {}: planar {a}, spatial {b} (scale {s})",
                p.index
            );
        }
    }
}

fn check_equivalent(urdf: &str, scenario: &str, method: Method) {
    let (planar, _) = analyse(urdf, scenario, ModelChoice::Auto, method);
    let (spatial, scene) = analyse(urdf, scenario, ModelChoice::Spatial, method);
    assert_eq!(planar.model, "planar");
    assert_eq!(spatial.model, "spatial");
    assert_eq!(planar.steps.len(), spatial.steps.len());
    assert!(
        spatial
            .summary
            .warnings
            .iter()
            .any(|w| w.code == "redundant_constraints"),
        "{urdf}: the spatial model warns of redundant constraints: {:?}",
        spatial.summary.warnings
    );
    assert!(scene.dof.redundant > 0);
    let (p, s) = (&planar.steps, &spatial.steps);
    let length = scene.model.length_scale();
    compare("drive effort", p, s, 0.0, |st| {
        st.drive_efforts.0.iter().map(|x| x.1).collect()
    });
    let names: Vec<String> = p[0].joints.0.iter().map(|j| j.0.clone()).collect();
    for name in &names {
        let get = |st: &Step| st.joints.get(name).unwrap().clone();
        let fs = scale(p, |st| get(st).force.to_vec());
        compare(&format!("{name} in-plane force"), p, s, 0.0, |st| {
            get(st).force[..2].to_vec()
        });
        compare(&format!("{name} moment about z"), p, s, fs * length, |st| {
            vec![get(st).moment[2]]
        });
        compare(&format!("{name} friction"), p, s, fs * length, |st| {
            vec![get(st).friction]
        });
        compare(&format!("{name} relative velocity"), p, s, 0.0, |st| {
            vec![get(st).relative_velocity]
        });
        // Out of the plane: the minimum-norm reactions are zero (no out-of-plane load).
        for st in s {
            let j = get(st);
            for (x, unit) in [
                (j.force[2], 1.0),
                (j.moment[0], length),
                (j.moment[1], length),
            ] {
                assert!(
                    x.abs() <= 1e-9 * fs * unit,
                    "{name} out of plane at {}: {x}",
                    st.index
                );
            }
        }
    }
    let link_names: Vec<String> = p[0]
        .links
        .as_ref()
        .unwrap()
        .0
        .iter()
        .map(|l| l.0.clone())
        .collect();
    let state = |st: &Step, l: &str, k: usize| {
        let m = st.links.as_ref().unwrap().get(l).unwrap().clone();
        [
            m.com,
            m.velocity,
            m.acceleration,
            m.angular_velocity,
            m.angular_acceleration,
        ][k]
            .to_vec()
    };
    for (what, k) in [
        ("centre of mass", 0),
        ("velocity", 1),
        ("acceleration", 2),
        ("angular velocity", 3),
        ("angular acceleration", 4),
    ] {
        // The scale of each kind of motion over all links (the crank's angular acceleration is 0).
        let floor = link_names
            .iter()
            .map(|l| scale(p, |st| state(st, l, k)))
            .fold(0.0f64, f64::max);
        for l in &link_names {
            compare(&format!("{l} {what}"), p, s, floor, |st| state(st, l, k));
        }
    }
}

#[test]
fn slider_crank_spatial_matches_planar() {
    for method in [Method::Newton, Method::Paper, Method::FixedPoint] {
        check_equivalent(
            "robots/slider_crank.urdf",
            "robots/slider_crank.json",
            method,
        );
    }
}

#[test]
fn four_bar_spatial_matches_planar() {
    check_equivalent(
        "robots/four_bar.urdf",
        "robots/four_bar.json",
        Method::Newton,
    );
}

#[test]
fn slider_crank_with_a_two_end_guide_spatial_matches_planar() {
    // The spatial guide law (two contact ends, both normal components) reduces to the planar one
    // (μ·max(|N|, 2|M|/a)) under planar loads, through the whole analysis.
    let text = std::fs::read_to_string("robots/slider_crank.urdf").unwrap();
    let slider = text.find("<joint name=\"slider\"").unwrap();
    let tag = text[slider..].find("<tribo:friction mu=\"0.3\"/>").unwrap() + slider;
    let text = format!(
        "{}<tribo:friction mu=\"0.3\" reaction_arm=\"0.08\"/>{}",
        &text[..tag],
        &text[tag + "<tribo:friction mu=\"0.3\"/>".len()..]
    );
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("slider_crank.urdf");
    std::fs::write(&urdf, text).unwrap();
    check_equivalent(
        urdf.to_str().unwrap(),
        "robots/slider_crank.json",
        Method::Newton,
    );
}
