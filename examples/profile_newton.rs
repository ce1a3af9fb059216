//! Runs the shipped slider-crank 200 times with Newton (for profilers).
use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::scene::{ModelChoice, Scene};

fn main() {
    let mech = tribo::urdf::read_urdf(Path::new("robots/slider_crank.urdf")).unwrap();
    let scenario =
        tribo::scenario::read::read_scenario(Path::new("robots/slider_crank.json")).unwrap();
    let scene = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
    let mut total = 0;
    for _ in 0..200 {
        total += Analysis::new(&scene)
            .run(&Options::default())
            .unwrap()
            .summary
            .total_iterations;
    }
    println!("{total}");
}
