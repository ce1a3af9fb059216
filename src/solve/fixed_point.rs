//! The conventional method, eq. (14): friction from the last iterate on the right-hand side,
//! φ_qᵀ λᵢ = b + Σ dₖ fₖ(λᵢ₋₁). The LU of φ_q from the kinematics serves every iteration; the
//! iteration contracts only while friction is weak, which is why its count grows with μ (paper,
//! Table 2).

use super::residual::relative_residual;
use super::{magnitudes, Criterion, Failure, Problem, Solution, Workspace};
use crate::linalg::Factorization;
use nalgebra::DVector;

const MAX_ITERATIONS: usize = 10_000;

pub fn iterate(
    p: &Problem,
    criterion: Criterion,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<Solution, Failure> {
    let start = lambda.amax().max(f64::MIN_POSITIVE);
    for it in 1..=MAX_ITERATIONS {
        ws.prev.copy_from(lambda);
        magnitudes(p, lambda, &mut ws.f);
        lambda.copy_from(&p.b);
        for (t, fk) in p.terms.iter().zip(&ws.f) {
            for &(i, d) in &t.geometry.dir {
                lambda[i] += fk * d;
            }
        }
        jlu.solve_transpose(lambda);
        if !lambda.iter().all(|v| v.is_finite()) || lambda.amax() > 1e12 * start {
            return Err(Failure::Diverged { iterations: it });
        }
        let residual = relative_residual(p, lambda, ws);
        let done = match criterion {
            Criterion::Relative(tol) => residual <= tol,
            Criterion::AbsoluteStep(tol) => (&*lambda - &ws.prev).amax() < tol,
        };
        if done {
            return Ok(Solution {
                iterations: it,
                residual,
            });
        }
    }
    Err(Failure::NoConvergence {
        iterations: MAX_ITERATIONS,
        residual: relative_residual(p, lambda, ws),
    })
}
