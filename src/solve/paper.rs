//! The paper's method, eq. (15): friction moved into the matrix. Each friction magnitude is
//! written as a row times λ at the last iterate, fₖ(λ) ≈ (fₖ/hₖ)·∇hₖᵀLₖ λ (the secant A(λᵢ₋₁) of
//! eqs. 11–13), and (φ_qᵀ − Σ dₖ (fₖ/hₖ)∇hₖᵀLₖ) λᵢ = b is solved. For laws homogeneous of degree one
//! in λ this is a Newton step (design notes, fact 2); a preload makes it a secant step.

use super::augmented::augmented;
use super::residual::relative_residual;
use super::{locking_joints, Criterion, Failure, Problem, Solution, Workspace, SINGULAR};
use nalgebra::DVector;

const MAX_ITERATIONS: usize = 1_000;

pub fn iterate(
    p: &Problem,
    criterion: Criterion,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<Solution, Failure> {
    let mut rhs = DVector::zeros(p.b.len());
    let mut m = ws.aug.clone();
    let (mut y, mut g) = (ws.y.clone(), ws.g.clone());
    for it in 1..=MAX_ITERATIONS {
        ws.prev.copy_from(lambda);
        augmented(p, lambda, None, true, &mut y, &mut g, &mut m, &mut rhs);
        if !ws.lu_aug.factor(&m) || ws.lu_aug.pivot_ratio < SINGULAR {
            let pivot_ratio = ws.lu_aug.pivot_ratio;
            let prev = ws.prev.clone();
            let joints = locking_joints(p, ws, |p, skip, out| {
                let (mut y, mut g, mut r) = (vec![0.0; 6], vec![0.0; 6], DVector::zeros(p.b.len()));
                augmented(p, &prev, skip, true, &mut y, &mut g, out, &mut r)
            });
            return Err(Failure::SelfLocking {
                joints,
                pivot_ratio,
            });
        }
        lambda.copy_from(&rhs);
        ws.lu_aug.solve(lambda);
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
