//! Development aid: the median wall time of each sample of the targets' slider-crank (μ = 0.3
//! everywhere, relative 1e-10), over `RUNS` fresh analyses (default 3000), with the whole
//! trajectory's per-sample time. Shows where the time of a run goes that callgrind's instruction
//! counts do not (latency chains, cold first samples) and which samples cost more than the
//! rest (the first, a joint at rest with its friction ranges). Each sample's clock adds some
//! 20-40 ns.
use std::path::Path;
use std::time::Instant;
use tribo::analysis::{Analysis, Options, SampleResult};
use tribo::bench::paper::{with_friction, FrictionCase};
use tribo::scene::{ModelChoice, Scene};

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("RUNS: a number"))
        .unwrap_or(3000);
    let mech = tribo::urdf::read_urdf(Path::new("robots/slider_crank.urdf")).unwrap();
    let scenario =
        tribo::scenario::read::read_scenario(Path::new("robots/slider_crank.json")).unwrap();
    let scene = Scene::new(
        with_friction(&mech, FrictionCase::Both, 0.3),
        &scenario,
        ModelChoice::Auto,
    )
    .unwrap();
    let n = scene.schedule.samples.len();
    let (mut times, mut whole) = (vec![Vec::with_capacity(runs); n], Vec::with_capacity(runs));
    let mut r = SampleResult::empty();
    for _ in 0..runs {
        let mut a = Analysis::new(&scene);
        let start = Instant::now();
        for (k, t) in times.iter_mut().enumerate() {
            let at = Instant::now();
            a.sample_into(k, &Options::default(), &mut r).unwrap();
            t.push(at.elapsed().as_secs_f64() * 1e6);
        }
        whole.push(start.elapsed().as_secs_f64() * 1e6 / n as f64);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let each: Vec<f64> = times.iter_mut().map(median).collect();
    let mut sorted = each.clone();
    let typical = median(&mut sorted);
    println!("median µs per sample, by sample:");
    for (k, row) in each.chunks(12).enumerate() {
        let row: Vec<String> = row.iter().map(|t| format!("{t:5.2}")).collect();
        println!("  {:3}: {}", 12 * k, row.join(" "));
    }
    println!(
        "whole run {:.3} µs a sample; typical sample {typical:.3} µs; sum of the medians {:.1} µs",
        median(&mut whole),
        each.iter().sum::<f64>()
    );
}
