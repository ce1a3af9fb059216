//! One generated mechanism analysed once, for profilers: `-- N [engine|chain|serial-general]`
//! (default 1000, engine). Compare the per-function costs of two sizes to find what grows faster
//! than N.
use tribo::analysis::{Analysis, Options, SampleResult};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args
        .get(1)
        .map(|s| s.parse().expect("a size"))
        .unwrap_or(1000);
    let kind = args.get(2).map(String::as_str).unwrap_or("engine");
    let generated = match kind {
        "engine" => tribo::bench::generate::inline_engine(n, 0.1),
        "chain" => tribo::bench::generate::four_bar_chain(n, 0.1),
        "serial-general" => tribo::bench::generate::serial_chain(n, 0.1),
        other => panic!("unknown mechanism {other}"),
    };
    let scene = generated.scene().unwrap();
    let mut analysis = Analysis::new(&scene);
    if kind == "serial-general" {
        analysis.kin.without_tree();
    }
    let mut r = SampleResult::empty();
    let mut iterations = 0;
    for k in 0..scene.schedule.samples.len() {
        analysis
            .sample_into(k, &Options::default(), &mut r)
            .unwrap();
        iterations += r.iterations;
    }
    println!("{iterations} iterations");
}
