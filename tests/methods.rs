//! The three solution methods agree to their tolerance; without friction nothing iterates.

use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::report::Report;
use tribo::scene::{ModelChoice, Scene};
use tribo::solve::{Criterion, Method};

fn shipped(name: &str, mu: Option<f64>) -> Scene {
    let mut mech = tribo::urdf::read_urdf(Path::new(&format!("robots/{name}.urdf"))).unwrap();
    if let Some(mu) = mu {
        for j in &mut mech.joints {
            if let Some(f) = &mut j.friction {
                f.mu = mu;
            }
        }
    }
    let scenario =
        tribo::scenario::read::read_scenario(Path::new(&format!("robots/{name}.json"))).unwrap();
    Scene::new(mech, &scenario, ModelChoice::Auto).unwrap()
}

fn run(scene: &Scene, method: Method, tol: f64) -> Report {
    Analysis::new(scene)
        .run(&Options {
            method,
            criterion: Criterion::Relative(tol),
            link_states: false,
        })
        .unwrap()
}

/// Largest difference of drive efforts and reaction components over the trajectory, relative to the
/// largest magnitude of that quantity.
fn worst_difference(a: &Report, b: &Report) -> f64 {
    let mut scale = 0.0f64;
    let mut diff = 0.0f64;
    for (sa, sb) in a.steps.iter().zip(&b.steps) {
        for ((_, ea), (_, eb)) in sa.drive_efforts.0.iter().zip(&sb.drive_efforts.0) {
            scale = scale.max(ea.abs());
            diff = diff.max((ea - eb).abs());
        }
    }
    let mut worst = diff / scale;
    for (ja, _) in &a.steps[0].joints.0 {
        let (mut scale, mut diff) = (0.0f64, 0.0f64);
        for (sa, sb) in a.steps.iter().zip(&b.steps) {
            let (fa, fb) = (sa.joints.get(ja).unwrap(), sb.joints.get(ja).unwrap());
            for c in 0..3 {
                scale = scale.max(fa.force[c].abs());
                diff = diff.max((fa.force[c] - fb.force[c]).abs());
            }
        }
        worst = worst.max(diff / scale.max(f64::MIN_POSITIVE));
    }
    worst
}

#[test]
fn three_methods_agree_on_the_slider_crank() {
    for mu in [0.05, 0.3, 0.5] {
        let scene = shipped("slider_crank", Some(mu));
        let newton = run(&scene, Method::Newton, 1e-12);
        for method in [Method::Paper, Method::FixedPoint] {
            let other = run(&scene, method, 1e-12);
            let d = worst_difference(&newton, &other);
            assert!(
                d < 1e-9,
                "μ = {mu}, {:?}: relative difference {d:e}",
                method
            );
        }
    }
}

#[test]
fn three_methods_agree_on_the_four_bar() {
    let scene = shipped("four_bar", None);
    let newton = run(&scene, Method::Newton, 1e-12);
    for method in [Method::Paper, Method::FixedPoint] {
        let d = worst_difference(&newton, &run(&scene, method, 1e-12));
        assert!(d < 1e-9, "{method:?}: relative difference {d:e}");
    }
}

#[test]
fn without_friction_no_sample_iterates() {
    for name in ["slider_crank", "four_bar"] {
        let scene = shipped(name, Some(0.0));
        assert!(!scene.needs_iteration());
        for method in [Method::Newton, Method::Paper, Method::FixedPoint] {
            let r = run(&scene, method, 1e-10);
            assert_eq!(r.summary.total_iterations, 0, "{name} {method:?}");
            assert!(r
                .steps
                .iter()
                .all(|s| s.joints.0.iter().all(|(_, j)| j.friction == 0.0)));
        }
    }
}

#[test]
fn iteration_counts_order_as_in_the_paper() {
    // Table 2: the conventional method needs several times the iterations of the paper's method.
    let scene = shipped("slider_crank", Some(0.3));
    let fp = run(&scene, Method::FixedPoint, 1e-10)
        .summary
        .total_iterations;
    let paper = run(&scene, Method::Paper, 1e-10).summary.total_iterations;
    let newton = run(&scene, Method::Newton, 1e-10).summary.total_iterations;
    assert!(fp > 2 * paper, "fixed-point {fp} vs paper {paper}");
    assert!(newton <= paper, "newton {newton} vs paper {paper}");
}
