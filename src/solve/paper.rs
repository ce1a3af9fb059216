//! The paper's method, eq. (15): friction moved into the matrix. Each friction magnitude is
//! written as a row times λ at the last iterate, fₖ(λ) ≈ (fₖ/hₖ)·∇hₖᵀLₖ λ (the secant A(λᵢ₋₁) of
//! eqs. 11–13), and (φ_qᵀ − Σ dₖ (fₖ/hₖ)∇hₖᵀLₖ) λᵢ = b is solved. For laws homogeneous of degree one
//! in λ this is a Newton step (design notes, fact 2); a preload makes it a secant step.

use super::augmented::secant_rhs;
use super::residual::relative_residual;
use super::{locking_joints, Criterion, Failure, Problem, Solution, Workspace};
use crate::linalg::Factorization;
use nalgebra::DVector;

const MAX_ITERATIONS: usize = 1_000;

pub fn iterate(
    p: &Problem,
    criterion: Criterion,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<Solution, Failure> {
    for it in 1..=MAX_ITERATIONS {
        ws.prev.copy_from(lambda);
        if let Err(pivot_ratio) = ws.factor_augmented(p, lambda, true) {
            let prev = ws.prev.clone();
            let joints = locking_joints(p, &prev, true, ws);
            return Err(Failure::SelfLocking {
                joints,
                pivot_ratio,
            });
        }
        secant_rhs(p, &ws.prev, lambda);
        ws.solve_augmented(jlu, lambda);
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
