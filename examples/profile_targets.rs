//! Development aid: runs the targets' slider-crank (μ = 0.3 everywhere, relative 1e-10) `RUNS`
//! times for a profiler, or prints per-sample iterations with `--samples MU [t|r|b]` (μ in the
//! translational joint only, the revolute joints only, or both: the default).
use std::path::Path;
use tribo::analysis::{Analysis, Options, SampleResult};
use tribo::bench::paper::{with_friction, FrictionCase};
use tribo::scene::{ModelChoice, Scene};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mech = tribo::urdf::read_urdf(Path::new("robots/slider_crank.urdf")).unwrap();
    let scenario =
        tribo::scenario::read::read_scenario(Path::new("robots/slider_crank.json")).unwrap();
    if args.get(1).map(String::as_str) == Some("--samples") {
        let mu: f64 = args[2].parse().unwrap();
        let case = match args.get(3).map(String::as_str) {
            Some("t") => FrictionCase::TranslationalOnly,
            Some("r") => FrictionCase::RevoluteOnly,
            _ => FrictionCase::Both,
        };
        let scene =
            Scene::new(with_friction(&mech, case, mu), &scenario, ModelChoice::Auto).unwrap();
        let mut a = Analysis::new(&scene);
        let mut r = SampleResult::empty();
        let mut total = 0;
        for k in 0..scene.schedule.samples.len() {
            a.sample_into(k, &Options::default(), &mut r).unwrap();
            total += r.iterations;
            print!("{}", r.iterations);
        }
        println!("  total {total}");
        return;
    }
    let runs: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1000);
    let scene = Scene::new(
        with_friction(&mech, FrictionCase::Both, 0.3),
        &scenario,
        ModelChoice::Auto,
    )
    .unwrap();
    let mut r = SampleResult::empty();
    let mut total = 0;
    for _ in 0..runs {
        let mut a = Analysis::new(&scene);
        for k in 0..scene.schedule.samples.len() {
            a.sample_into(k, &Options::default(), &mut r).unwrap();
            total += r.iterations;
        }
    }
    println!("{total}");
}
