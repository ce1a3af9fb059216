//! Timing an analysis: repeated runs of one scene, the median time per sample; and measurements
//! taken in alternation, for ratios between them.

use crate::analysis::{Analysis, Options};
use crate::error::Result;
use crate::scene::Scene;
use std::time::Instant;

/// What a timed analysis measured.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Timing {
    /// Samples of the trajectory.
    pub samples: usize,
    /// Repetitions of the whole trajectory.
    pub runs: usize,
    /// Median over the runs of (analysis time / samples), seconds.
    pub seconds_per_sample: f64,
    /// Friction iterations of one run (all runs do the same work).
    pub total_iterations: usize,
}

/// Analyses `scene` repeatedly for at least `min_seconds` (and at least 3 runs) and reports the
/// median time per sample: the samples solved one after the other in a fresh workspace, as
/// `tribo analyse` does, timed around the whole loop (the report rows are not built).
pub fn time_analysis(scene: &Scene, opts: &Options, min_seconds: f64) -> Result<Timing> {
    time_with(scene, opts, min_seconds, false)
}

/// As [`time_analysis`], on the general path even for a fully driven tree (dense or sparse LU of
/// the whole system and the friction solve of `opts.method`): what the tree's fast path saves.
pub fn time_general(scene: &Scene, opts: &Options, min_seconds: f64) -> Result<Timing> {
    time_with(scene, opts, min_seconds, true)
}

fn time_with(scene: &Scene, opts: &Options, min_seconds: f64, general: bool) -> Result<Timing> {
    let mut iterations = 0;
    let mut run = || {
        let (seconds, n) = timed_run(scene, opts, general)?;
        iterations = n;
        Ok(seconds)
    };
    let times = alternate(&mut [&mut run], min_seconds)?.remove(0);
    Ok(timing(scene, &times, iterations))
}

/// One analysis of `scene` in a fresh workspace, the samples one after the other as
/// `tribo analyse` solves them, timed around the loop: seconds a sample and friction iterations.
pub fn timed_run(scene: &Scene, opts: &Options, general: bool) -> Result<(f64, usize)> {
    let mut analysis = Analysis::new(scene);
    if general {
        analysis.kin.without_tree();
    }
    let samples = scene.schedule.samples.len().max(1);
    let t = Instant::now();
    let mut iterations = 0;
    let mut r = crate::analysis::SampleResult::empty();
    for k in 0..scene.schedule.samples.len() {
        analysis.sample_into(k, opts, &mut r)?;
        iterations += r.iterations;
    }
    Ok((t.elapsed().as_secs_f64() / samples as f64, iterations))
}

/// The [`Timing`] of `scene` from the seconds a sample of its runs.
fn timing(scene: &Scene, times: &[f64], total_iterations: usize) -> Timing {
    Timing {
        samples: scene.schedule.samples.len().max(1),
        runs: times.len(),
        seconds_per_sample: median(times),
        total_iterations,
    }
}

/// Median of a non-empty list (of an even one, the upper of the two middle values).
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times `scenes` in alternation (see [`alternate`]), each as [`time_analysis`] does: their
/// ratios are then measured under the same conditions of a shared machine.
pub fn time_alternating(
    scenes: &[&Scene],
    opts: &Options,
    min_seconds: f64,
) -> Result<Vec<Timing>> {
    let mut iterations = vec![0; scenes.len()];
    let mut runs: Vec<_> = scenes
        .iter()
        .zip(&mut iterations)
        .map(|(&scene, n)| {
            move || {
                let (seconds, it) = timed_run(scene, opts, false)?;
                *n = it;
                Ok(seconds)
            }
        })
        .collect();
    let mut jobs: Vec<&mut dyn FnMut() -> Result<f64>> = runs
        .iter_mut()
        .map(|r| r as &mut dyn FnMut() -> Result<f64>)
        .collect();
    let times = alternate(&mut jobs, min_seconds)?;
    drop(runs);
    Ok(scenes
        .iter()
        .zip(&times)
        .zip(&iterations)
        .map(|((scene, t), &n)| timing(scene, t, n))
        .collect())
}

/// Runs each measurement (a closure returning what it measured, in seconds) repeatedly, in
/// rounds, for at least `min_seconds` in all and at least 3 rounds, and returns each one's
/// values. In a round each measurement runs for about as long as the longest single one (at least
/// once), so that a slow spell of a shared machine (another job, a lower clock) falls on all of
/// them alike: ratios of their medians are then not skewed by when each was taken, as they are
/// when one is measured after the other.
pub fn alternate(
    jobs: &mut [&mut dyn FnMut() -> Result<f64>],
    min_seconds: f64,
) -> Result<Vec<Vec<f64>>> {
    let mut values = vec![Vec::new(); jobs.len()];
    let started = Instant::now();
    let mut slot = 0.0f64;
    let mut rounds = 0;
    while rounds < 3 || started.elapsed().as_secs_f64() < min_seconds {
        for (job, out) in jobs.iter_mut().zip(&mut values) {
            let began = Instant::now();
            let mut runs = 0;
            loop {
                out.push(job()?);
                runs += 1;
                let spent = began.elapsed().as_secs_f64();
                if rounds == 0 {
                    slot = slot.max(spent);
                }
                if rounds == 0 || spent >= slot || runs >= MAX_RUNS_A_ROUND {
                    break;
                }
            }
        }
        rounds += 1;
        // (The cap counts the values of every round, but ends the alternation only after its
        // three rounds: a cheap measurement beside a slow one fills it within a round or two.)
        if rounds >= 3 && values.iter().any(|v| v.len() >= MAX_VALUES) {
            break;
        }
    }
    Ok(values)
}

/// Runs of one measurement in a round of [`alternate`], at most (a measurement far cheaper than
/// the slowest one would otherwise run millions of times a round).
const MAX_RUNS_A_ROUND: usize = 100_000;
/// Values of one measurement after which [`alternate`] stops once it has run three rounds,
/// whatever time was asked for.
const MAX_VALUES: usize = 100_000;

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;

    /// The measurements take turns: with no time asked for, three rounds, each measurement in
    /// each, in the order given (a later round may run one several times, never out of turn).
    /// Regression: the cap on a measurement's values once ended the alternation after two rounds
    /// when one measurement was far cheaper than the other (here `a`, beside `b`'s 30 ms, reaches
    /// its per-round cap in every round, as it did by chance on a loaded machine).
    #[test]
    fn alternated_measurements_take_turns_in_three_rounds_at_least() {
        let calls = RefCell::new(Vec::new());
        let mut a = || {
            calls.borrow_mut().push('a');
            Ok(1.0)
        };
        let mut b = || {
            calls.borrow_mut().push('b');
            std::thread::sleep(std::time::Duration::from_millis(30));
            Ok(2.0)
        };
        let values = alternate(&mut [&mut a, &mut b], 0.0).unwrap();
        let calls = calls.into_inner();
        let mut turns: Vec<char> = calls.clone();
        turns.dedup();
        assert_eq!(turns, ['a', 'b', 'a', 'b', 'a', 'b'], "{calls:?}");
        assert_eq!(values[0].len(), calls.iter().filter(|&&c| c == 'a').count());
        assert!(values[0].iter().all(|&v| v == 1.0) && values[1].iter().all(|&v| v == 2.0));
        assert!(values[1].len() >= 3);
    }

    #[test]
    fn a_failed_measurement_ends_the_alternation_with_its_error() {
        let mut ok = || Ok(1.0);
        let mut failing = || Err(crate::error::Error::input("no"));
        assert!(alternate(&mut [&mut ok, &mut failing], 0.0).is_err());
    }

    #[test]
    fn median_of_an_odd_and_an_even_list() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 3.0);
    }
}
