//! The hot loop allocates nothing per sample (issue 4, item 5): a counting global allocator around
//! `Analysis::sample_into` on the shipped slider-crank with friction in every joint. The first
//! samples size the buffers; samples that are flagged or have a joint at rest (their messages and
//! the friction range at a reversal) may allocate, all others must not. The reused buffers also
//! survive a failed sample.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use tribo::analysis::{Analysis, Options, SampleResult};
use tribo::scene::{ModelChoice, Scene};
use tribo::solve::{Criterion, Method};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Only the measuring thread counts: the test harness runs the other tests of this file in
    /// parallel threads, whose allocations would otherwise land in the count (a flaky failure).
    static MEASURING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if MEASURING.with(|m| m.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn slider_crank_samples_allocate_nothing() {
    MEASURING.with(|m| m.set(true));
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
        let mut analysis = Analysis::new(&scene);
        let mut r = SampleResult::empty();
        let (mut checked, mut iterating, mut allocating) = (0, 0, Vec::new());
        for k in 0..scene.schedule.samples.len() {
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            analysis.sample_into(k, &opts, &mut r).unwrap();
            let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
            // (A warm start can already meet the tolerance: 0 iterations.)
            iterating += usize::from(r.iterations > 0);
            let quiet = r.flags.is_empty() && r.friction_range.iter().all(Option::is_none);
            if k >= 2 && quiet {
                checked += 1;
                if count > 0 {
                    allocating.push((k, count));
                }
            }
        }
        assert!(checked > 60, "{}: most samples are checked", method.name());
        assert!(iterating > 60, "{}: friction iterates", method.name());
        assert!(
            allocating.is_empty(),
            "{}: samples that allocate (sample, allocations): {allocating:?}",
            method.name()
        );
    }
}

/// A sample that fails in the friction solve (self-locking, μ = 4) leaves the workspace's buffers
/// as they were: the samples after it are solved (`run_skipping`), without a panic.
#[test]
fn samples_after_a_failed_friction_solve_are_solved() {
    let mut mech = tribo::urdf::read_urdf(Path::new("robots/slider_crank.urdf")).unwrap();
    for j in &mut mech.joints {
        if let Some(f) = &mut j.friction {
            f.mu = 4.0;
        }
    }
    let scenario =
        tribo::scenario::read::read_scenario(Path::new("robots/slider_crank.json")).unwrap();
    let scene = Scene::new(mech, &scenario, ModelChoice::Auto).unwrap();
    let (report, failures) = Analysis::new(&scene)
        .run_skipping(&Options::default())
        .unwrap();
    assert!(!failures.is_empty(), "μ = 4 self-locks somewhere");
    assert_eq!(report.steps.len() + failures.len(), 72);
    let solved_after_failure = report.steps.windows(2).any(|w| w[1].index > w[0].index + 1);
    assert!(solved_after_failure, "samples after a failure are solved");
}

/// The sparse path (faer's LU, above 40 coordinates) allocates nothing per sample either: the
/// generated ten-cylinder engine, friction in every joint (63 coordinates).
#[test]
fn sparse_engine_samples_allocate_nothing() {
    let scene = tribo::bench::generate::inline_engine(10, 0.1)
        .scene()
        .unwrap();
    let opts = Options::default();
    let mut analysis = Analysis::new(&scene);
    let mut r = SampleResult::empty();
    let (mut checked, mut allocating) = (0, Vec::new());
    MEASURING.with(|m| m.set(true));
    for k in 0..scene.schedule.samples.len() {
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        analysis.sample_into(k, &opts, &mut r).unwrap();
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        let quiet = r.flags.is_empty() && r.friction_range.iter().all(Option::is_none);
        if k >= 2 && quiet {
            checked += 1;
            if count > 0 {
                allocating.push((k, count));
            }
        }
    }
    MEASURING.with(|m| m.set(false));
    assert!(checked > 20, "most samples are checked: {checked}");
    assert!(
        allocating.is_empty(),
        "samples that allocate (sample, allocations): {allocating:?}"
    );
}
