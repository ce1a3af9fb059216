//! Per-sample time of the generated mechanisms against size (development aid).
use tribo::analysis::Options;
fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    for &n in &args {
        for g in [
            tribo::bench::generate::inline_engine(n, 0.1),
            tribo::bench::generate::four_bar_chain(n, 0.1),
        ] {
            let t0 = std::time::Instant::now();
            let scene = g.scene().unwrap();
            let build = t0.elapsed().as_secs_f64();
            let t = tribo::bench::time_analysis(&scene, &Options::default(), 0.5).unwrap();
            println!(
                "{:12} nv {:6}  build {:8.3} s  {:10.2} µs/sample  {} iterations",
                g.name,
                scene.model.nv(),
                build,
                t.seconds_per_sample * 1e6,
                t.total_iterations
            );
        }
    }
}
