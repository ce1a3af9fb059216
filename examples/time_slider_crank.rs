//! Quick timing of the shipped slider-crank per method (a development aid; `tribo bench` is the tool).
use std::path::Path;
use tribo::analysis::Options;
use tribo::scene::{ModelChoice, Scene};
use tribo::solve::{Criterion, Method};

fn main() {
    let mech = tribo::urdf::read_urdf(Path::new("robots/slider_crank.urdf")).unwrap();
    let scenario =
        tribo::scenario::read::read_scenario(Path::new("robots/slider_crank.json")).unwrap();
    let scene = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
    for method in [Method::Newton, Method::Paper, Method::FixedPoint] {
        let opts = Options {
            method,
            criterion: Criterion::Relative(1e-10),
            link_states: false,
        };
        let t = tribo::bench::time_analysis(&scene, &opts, 1.0).unwrap();
        println!(
            "{:12} {:8.3} µs/sample  {} iterations  ({} runs)",
            method.name(),
            t.seconds_per_sample * 1e6,
            t.total_iterations,
            t.runs
        );
    }
}
