//! Kinematics along the trajectory: position (Newton on φ(q, t) = 0), velocity (eq. 3) and
//! acceleration (eq. 4), for a mechanism whose every degree of freedom is driven.
//!
//! With all freedoms driven φ_q is square and regular away from singular positions, so kinematics
//! needs no dynamics (design notes, fact 1). One LU of φ_q per sample serves the velocity and the
//! acceleration solves, and later the frictionless multipliers through its transpose.

use crate::constraints::{ConstraintEval, Model};
use crate::linalg::Lu;
use nalgebra::DVector;

/// Prescribed positions, velocities and accelerations of the drivers at one sample.
#[derive(Debug, Clone, Default)]
pub struct DriveTargets {
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
}

/// Per-sample kinematic scratch and result.
#[derive(Debug, Clone)]
pub struct Kinematics {
    pub q: DVector<f64>,
    /// Velocities (nv).
    pub v: DVector<f64>,
    /// Accelerations (nv).
    pub vdot: DVector<f64>,
    pub eval: ConstraintEval,
    /// LU of φ_q at the converged configuration.
    pub lu: Lu,
    step: DVector<f64>,
    q_old: DVector<f64>,
    zero: DVector<f64>,
    /// Characteristic length of the mechanism, for scale-free position tolerances.
    pub length_scale: f64,
}

/// Why the position problem has no solution near the guess.
#[derive(Debug, Clone, PartialEq)]
pub enum AssemblyFailure {
    /// φ_q lost rank: a singular position (or an under-constrained mechanism).
    Singular { pivot_ratio: f64 },
    /// Newton did not reach the tolerance.
    NoConvergence { residual: f64 },
}

/// Relative pivot size below which φ_q counts as singular.
pub const SINGULAR_PIVOT_RATIO: f64 = 1e-12;
const MAX_NEWTON: usize = 50;
/// Scale-free tolerance on the constraint residual (lengths over the length scale, angles in rad).
const POSITION_TOL: f64 = 1e-13;

impl Kinematics {
    pub fn new(model: &dyn Model) -> Self {
        let (m, nv) = (model.m(), model.nv());
        Self {
            q: DVector::from_vec(model.q0()),
            v: DVector::zeros(nv),
            vdot: DVector::zeros(nv),
            eval: ConstraintEval::new(m, nv),
            lu: Lu::new(nv),
            step: DVector::zeros(m),
            q_old: DVector::zeros(model.nq()),
            zero: DVector::zeros(nv),
            length_scale: model.length_scale(),
        }
    }

    /// φ − target into `self.step`.
    fn residual_into_step(&mut self, model: &dyn Model, targets: &DriveTargets) {
        self.step.copy_from(&self.eval.phi);
        for (d, t) in model.drivers().iter().zip(&targets.position) {
            self.step[d.row] -= t;
        }
    }

    /// Scale-free size of φ − target: length rows over the length scale, angle rows as they are.
    fn scaled_residual(&mut self, model: &dyn Model, targets: &DriveTargets) -> f64 {
        self.residual_into_step(model, targets);
        let l = self.length_scale;
        (0..model.m()).fold(0.0f64, |r, k| {
            let v = self.step[k].abs();
            r.max(if model.row_is_angle(k) { v } else { v / l })
        })
    }

    fn factor(&mut self) -> Result<(), AssemblyFailure> {
        self.eval.jac.to_dense(self.lu.matrix_mut());
        if !self.lu.factor_in_place() || self.lu.pivot_ratio < SINGULAR_PIVOT_RATIO {
            return Err(AssemblyFailure::Singular {
                pivot_ratio: self.lu.pivot_ratio,
            });
        }
        Ok(())
    }

    /// Newton on φ(q) = target from the current `q`, with a step limit and backtracking so that it
    /// stays on the branch nearest to the guess. Leaves φ_q factorised at the solution.
    pub fn solve_position(
        &mut self,
        model: &dyn Model,
        targets: &DriveTargets,
    ) -> Result<usize, AssemblyFailure> {
        assert_eq!(
            model.m(),
            model.nv(),
            "kinematics needs a square φ_q (redundant rows are removed by the scene)"
        );
        let l = self.length_scale;
        model.eval(self.q.as_slice(), self.zero.as_slice(), &mut self.eval);
        let mut res = self.scaled_residual(model, targets);
        for it in 0..MAX_NEWTON {
            self.factor()?;
            if res <= POSITION_TOL {
                return Ok(it);
            }
            self.residual_into_step(model, targets);
            self.lu.solve(&mut self.step);
            // Limit the step: at most 0.5 rad in any angle, half the length scale in any position.
            let biggest = self.step.iter().enumerate().fold(0.0f64, |b, (k, v)| {
                b.max(if model.velocity_is_angular(k) {
                    v.abs() / 0.5
                } else {
                    v.abs() / (0.5 * l)
                })
            });
            let mut alpha = if biggest > 1.0 { 1.0 / biggest } else { 1.0 };
            self.q_old.copy_from(&self.q);
            let step = self.step.clone();
            loop {
                self.q.copy_from(&self.q_old);
                model.integrate(self.q.as_mut_slice(), step.as_slice(), -alpha);
                model.eval(self.q.as_slice(), self.zero.as_slice(), &mut self.eval);
                let new_res = self.scaled_residual(model, targets);
                if new_res < res || alpha < 1e-4 {
                    res = new_res;
                    break;
                }
                alpha *= 0.5;
            }
        }
        if res <= POSITION_TOL * 1e3 {
            self.factor()?;
            return Ok(MAX_NEWTON);
        }
        Err(AssemblyFailure::NoConvergence { residual: res })
    }

    /// Velocities (eq. 3) and accelerations (eq. 4) at the solved position. Re-evaluates the
    /// constraint terms with v for γ; φ_q is already factorised by [`Self::solve_position`].
    pub fn solve_rates(&mut self, model: &dyn Model, targets: &DriveTargets) {
        self.v.fill(0.0);
        for (d, v) in model.drivers().iter().zip(&targets.velocity) {
            self.v[d.row] = *v;
        }
        self.lu.solve(&mut self.v);
        model.eval(self.q.as_slice(), self.v.as_slice(), &mut self.eval);
        self.vdot.copy_from(&self.eval.bias);
        self.vdot.neg_mut();
        for (d, a) in model.drivers().iter().zip(&targets.acceleration) {
            self.vdot[d.row] += *a;
        }
        self.lu.solve(&mut self.vdot);
    }

    /// Taylor prediction of the next configuration, `dt` later.
    pub fn predict(&mut self, model: &dyn Model, dt: f64) {
        let mut dv = self.v.clone();
        dv.axpy(0.5 * dt, &self.vdot, 1.0);
        model.integrate(self.q.as_mut_slice(), dv.as_slice(), dt);
    }
}
