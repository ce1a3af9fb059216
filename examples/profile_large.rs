//! One engine of 1000 cylinders, analysed once (for profilers).
fn main() {
    let scene = tribo::bench::generate::inline_engine(1000, 0.1)
        .scene()
        .unwrap();
    let r = tribo::analysis::Analysis::new(&scene)
        .run(&Default::default())
        .unwrap();
    println!("{}", r.summary.solve_seconds);
}
