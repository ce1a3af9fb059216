//! Criterion benches of the per-sample solve (kinematics and dynamics with friction): the shipped
//! slider-crank with each method, and the generated N-cylinder engine and four-bar chain. One
//! iteration is a whole trajectory in a fresh workspace, with the throughput set to its sample
//! count, so criterion's "time per element" is the time per sample that `tribo bench` and the
//! report's `summary.solve_seconds` measure.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::path::Path;
use tribo::analysis::{Analysis, Options, SampleResult};
use tribo::scene::{ModelChoice, Scene};
use tribo::solve::{Criterion as Tol, Method};

fn trajectory(scene: &Scene, opts: &Options) -> usize {
    let mut a = Analysis::new(scene);
    let mut r = SampleResult::empty();
    (0..scene.schedule.samples.len())
        .map(|k| {
            a.sample_into(k, opts, &mut r).expect("solves");
            r.iterations
        })
        .sum()
}

fn slider_crank(c: &mut Criterion) {
    let mech = tribo::urdf::read_urdf(Path::new("robots/slider_crank.urdf")).unwrap();
    let scenario =
        tribo::scenario::read::read_scenario(Path::new("robots/slider_crank.json")).unwrap();
    let scene = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
    let mut g = c.benchmark_group("slider_crank_sample");
    g.throughput(Throughput::Elements(scene.schedule.samples.len() as u64));
    for method in [Method::Newton, Method::Paper, Method::FixedPoint] {
        let opts = Options {
            method,
            criterion: Tol::Relative(1e-10),
            link_states: false,
        };
        g.bench_function(method.name(), |b| b.iter(|| trajectory(&scene, &opts)));
    }
    g.finish();
}

fn large(c: &mut Criterion) {
    let mut g = c.benchmark_group("generated_sample");
    g.sample_size(10);
    for n in [10usize, 100, 1000] {
        for gen in [
            tribo::bench::generate::inline_engine(n, 0.1),
            tribo::bench::generate::four_bar_chain(n, 0.1),
        ] {
            let scene = gen.scene().unwrap();
            g.throughput(Throughput::Elements(scene.schedule.samples.len() as u64));
            let kind = gen
                .name
                .split('_')
                .next()
                .unwrap_or("mechanism")
                .to_string();
            g.bench_with_input(BenchmarkId::new(kind, n), &scene, |b, s| {
                b.iter(|| trajectory(s, &Options::default()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, slider_crank, large);
criterion_main!(benches);
