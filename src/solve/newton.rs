//! Newton's method on R(λ) = 0 with the exact Jacobian φ_qᵀ − Σ dₖ ∇hₖᵀ Lₖ.
//!
//! For the paper's homogeneous laws a Newton step is the paper's step (design notes, fact 2); with a
//! preload the tangent keeps the convergence quadratic where the paper's secant does not.
//! Warm-started from an extrapolation of the previous samples, it usually needs one or two steps.
//! A backtracking line search on the residual keeps it from wandering at kinks of the law (zero
//! load, the switch of a two-end contact).

use super::magnitudes::swap_evaluation;
use super::residual::{evaluate_laws, relative_residual, residual_with_evaluated_laws};
use super::{locking_joints, Criterion, Failure, Problem, Solution, Workspace, SINGULAR};
use crate::linalg::Factorization;
use nalgebra::DVector;

const MAX_ITERATIONS: usize = 50;
/// Relative residual below which a line search without decrease is rounding, not a stall (the
/// paper's absolute criterion iterates on past it to see a small step).
const STALL_FLOOR: f64 = 1e-12;

/// Newton from `lambda` to the criterion; on a stall (the line search finds no decrease) it goes
/// on with the shortest step, which gets it past most kinks of the law.
pub fn iterate(
    p: &Problem,
    criterion: Criterion,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<Solution, Failure> {
    iterate_with(p, criterion, jlu, ws, lambda, false)
}

/// [`iterate`] from a guess (the warm start) that gives up at the first stall, with
/// [`Failure::NoConvergence`] and the iterations spent: a guess on the wrong side of a kink of the
/// law (a load near zero, the switch of a two-end contact) can hold the iteration there, where the
/// frictionless start is not.
pub fn iterate_from_guess(
    p: &Problem,
    criterion: Criterion,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<Solution, Failure> {
    iterate_with(p, criterion, jlu, ws, lambda, true)
}

/// The solution after iteration `it` when it meets `criterion`: the residual `res` at `lambda`,
/// or the step from `prev`.
fn converged(
    criterion: Criterion,
    res: f64,
    lambda: &DVector<f64>,
    prev: &DVector<f64>,
    it: usize,
) -> Option<Solution> {
    let done = match criterion {
        Criterion::Relative(tol) => res <= tol,
        Criterion::AbsoluteStep(tol) => (lambda - prev).amax() < tol,
    };
    done.then_some(Solution {
        iterations: it,
        residual: res,
    })
}

fn iterate_with(
    p: &Problem,
    criterion: Criterion,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
    give_up_on_stall: bool,
) -> Result<Solution, Failure> {
    let mut res = relative_residual(p, lambda, ws);
    if let Criterion::Relative(tol) = criterion {
        if res <= tol {
            return Ok(Solution {
                iterations: 0,
                residual: res,
            });
        }
    }
    for it in 1..=MAX_ITERATIONS {
        ws.prev.copy_from(lambda);
        if let Err(pivot_ratio) = ws.factor_augmented(p, lambda, false) {
            let prev = ws.prev.clone();
            let joints = locking_joints(p, &prev, false, ws);
            return Err(Failure::SelfLocking {
                joints,
                pivot_ratio,
            });
        }
        // ws.r holds R(λ) from the last residual evaluation (at this λ).
        let mut step = std::mem::take(&mut ws.step);
        step.copy_from(&ws.r);
        ws.solve_augmented(jlu, &mut step);
        ws.step = step;
        let mut alpha = 1.0;
        loop {
            lambda.copy_from(&ws.prev);
            lambda.axpy(-alpha, &ws.step, 1.0);
            let new_res = relative_residual(p, lambda, ws);
            if new_res < res || alpha < 1e-3 {
                if new_res >= res && res > STALL_FLOOR && give_up_on_stall {
                    return Err(Failure::NoConvergence {
                        iterations: it,
                        residual: new_res,
                    });
                }
                res = new_res;
                break;
            }
            alpha *= 0.5;
        }
        if let Some(s) = converged(criterion, res, lambda, &ws.prev, it) {
            return Ok(s);
        }
    }
    Err(Failure::NoConvergence {
        iterations: MAX_ITERATIONS,
        residual: res,
    })
}

/// Newton on the friction magnitudes (`super::magnitudes`) from `start` (None: the frictionless
/// solution), with the workspace prepared for this problem in the low-rank form: the same
/// iterates, line search, stall rule and criterion as [`iterate_with`] on λ, with every iterate
/// λ = λ₀ + W f. `give_up_on_stall` as in [`iterate_from_guess`].
///
/// The start's residual (a full evaluation, about as costly as the step) is evaluated only where
/// the start may meet the criterion ([`super::magnitudes::Magnitudes::may_meet`], from the laws
/// alone), and then the sample takes no iteration when it does; from the warm start one step
/// nearly always meets the criterion, and the start's residual is otherwise needed only when that
/// first full step does not, for the line search's comparison.
pub(super) fn iterate_magnitudes(
    p: &Problem,
    criterion: Criterion,
    ws: &mut Workspace,
    start: Option<&[f64]>,
    lambda: &mut DVector<f64>,
    give_up_on_stall: bool,
) -> Result<Solution, Failure> {
    ws.magnitudes.start(start);
    ws.magnitudes.multipliers(ws.low_rank.w(), lambda);
    evaluate_laws(p, lambda, ws);
    // The residual at the current iterate, once known.
    let mut res: Option<f64> = None;
    if let Criterion::Relative(tol) = criterion {
        if ws.magnitudes.may_meet(p, &ws.f, tol) {
            let at_start = residual_with_evaluated_laws(p, lambda, ws);
            if at_start <= tol {
                return Ok(Solution {
                    iterations: 0,
                    residual: at_start,
                });
            }
            res = Some(at_start);
        }
    }
    for it in 1..=MAX_ITERATIONS {
        ws.prev.copy_from(lambda);
        // The laws' last evaluation is at this λ: its loads and magnitudes give the step.
        let mut pivot_ratio = 0.0;
        let Workspace {
            magnitudes,
            evaluated,
            f,
            ..
        } = ws;
        let ok = magnitudes.newton_step(p, evaluated, f, &mut pivot_ratio);
        if !ok || pivot_ratio < SINGULAR {
            let prev = ws.prev.clone();
            let joints = locking_joints(p, &prev, false, ws);
            return Err(Failure::SelfLocking {
                joints,
                pivot_ratio,
            });
        }
        let mut alpha = 1.0;
        loop {
            ws.magnitudes.along_step(alpha);
            ws.magnitudes.multipliers(ws.low_rank.w(), lambda);
            let new_res = relative_residual(p, lambda, ws);
            let met = matches!(criterion, Criterion::Relative(tol) if new_res <= tol);
            let before = match res {
                Some(r) => r,
                // A full step that meets the criterion is taken without comparison.
                None if met => f64::INFINITY,
                None => {
                    // The start's residual, for the comparison, into the second buffers: this
                    // point's evaluation, which the next step reads, stays (not evaluated again).
                    let mut at_start = std::mem::take(&mut ws.step);
                    at_start.copy_from(&ws.prev);
                    swap_evaluation(ws);
                    let r = relative_residual(p, &at_start, ws);
                    swap_evaluation(ws);
                    ws.step = at_start;
                    res = Some(r);
                    r
                }
            };
            if new_res < before || alpha < 1e-3 {
                if new_res >= before && before > STALL_FLOOR && give_up_on_stall {
                    return Err(Failure::NoConvergence {
                        iterations: it,
                        residual: new_res,
                    });
                }
                res = Some(new_res);
                break;
            }
            alpha *= 0.5;
        }
        let res = res.expect("set by the line search");
        if let Some(s) = converged(criterion, res, lambda, &ws.prev, it) {
            return Ok(s);
        }
    }
    Err(Failure::NoConvergence {
        iterations: MAX_ITERATIONS,
        residual: res.unwrap_or(f64::INFINITY),
    })
}
