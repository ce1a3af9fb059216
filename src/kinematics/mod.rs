//! Kinematics along the trajectory: position (Newton on φ(q, t) = 0), velocity (eq. 3) and
//! acceleration (eq. 4), for a mechanism whose every degree of freedom is driven.
//!
//! With all freedoms driven φ_q is square and regular away from singular positions, so kinematics
//! needs no dynamics (design notes, fact 1). One LU of φ_q per sample serves the velocity and the
//! acceleration solves, and later the multipliers through its transpose.

use crate::constraints::planar::{ConstraintEval, PlanarModel};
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
    pub qd: DVector<f64>,
    pub qdd: DVector<f64>,
    pub eval: ConstraintEval,
    /// LU of φ_q at the converged configuration.
    pub lu: Lu,
    rhs: DVector<f64>,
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

impl Kinematics {
    pub fn new(model: &PlanarModel) -> Self {
        let (m, n) = (model.m(), model.n());
        let mut l: f64 = 0.0;
        for b in &model.bodies {
            l = l.max(b.q0[0].hypot(b.q0[1]));
        }
        for j in &model.joints {
            l = l.max(j.sp.norm()).max(j.sc.norm());
        }
        Self {
            q: DVector::from_vec(model.q0()),
            qd: DVector::zeros(n),
            qdd: DVector::zeros(n),
            eval: ConstraintEval::new(m, n),
            lu: Lu::new(n),
            rhs: DVector::zeros(n),
            zero: DVector::zeros(n),
            length_scale: if l > 0.0 { l } else { 1.0 },
        }
    }

    fn phi_with_targets(&self, model: &PlanarModel, targets: &DriveTargets) -> DVector<f64> {
        let mut phi = self.eval.phi.clone();
        for (d, t) in model.drivers.iter().zip(&targets.position) {
            phi[d.row] -= t;
        }
        phi
    }

    /// Newton on φ(q) = target from the current `q`, with a step limit and backtracking so that it
    /// stays on the branch nearest to the guess. Leaves φ_q factorised at the solution.
    pub fn solve_position(
        &mut self,
        model: &PlanarModel,
        targets: &DriveTargets,
    ) -> Result<usize, AssemblyFailure> {
        let n = model.n();
        assert_eq!(
            model.m(),
            n,
            "kinematics needs a square φ_q (redundant rows are removed by the scene)"
        );
        let l = self.length_scale;
        let tol = 1e-13;
        model.eval(self.q.as_slice(), self.zero.as_slice(), &mut self.eval);
        let mut res = self.scaled_residual(model, targets, l);
        for it in 0..MAX_NEWTON {
            if !self.lu.factor(&self.eval.jac) || self.lu.pivot_ratio < SINGULAR_PIVOT_RATIO {
                return Err(AssemblyFailure::Singular {
                    pivot_ratio: self.lu.pivot_ratio,
                });
            }
            if res <= tol {
                return Ok(it);
            }
            let mut step = self.phi_with_targets(model, targets);
            self.lu.solve(&mut step);
            // Limit the step: at most 0.5 rad in any angle, half the length scale in any position.
            let mut biggest: f64 = 0.0;
            for (k, v) in step.iter().enumerate() {
                let s = if k % 3 == 2 {
                    v.abs() / 0.5
                } else {
                    v.abs() / (0.5 * l)
                };
                biggest = biggest.max(s);
            }
            let mut alpha = if biggest > 1.0 { 1.0 / biggest } else { 1.0 };
            let q_old = self.q.clone();
            loop {
                self.q = &q_old - &step * alpha;
                model.eval(self.q.as_slice(), self.zero.as_slice(), &mut self.eval);
                let new_res = self.scaled_residual(model, targets, l);
                if new_res < res || alpha < 1e-4 {
                    res = new_res;
                    break;
                }
                alpha *= 0.5;
            }
        }
        if res <= tol * 1e3 {
            if !self.lu.factor(&self.eval.jac) || self.lu.pivot_ratio < SINGULAR_PIVOT_RATIO {
                return Err(AssemblyFailure::Singular {
                    pivot_ratio: self.lu.pivot_ratio,
                });
            }
            return Ok(MAX_NEWTON);
        }
        Err(AssemblyFailure::NoConvergence { residual: res })
    }

    /// Scale-free size of φ − target: length rows over the length scale, angle rows as they are.
    fn scaled_residual(&self, model: &PlanarModel, targets: &DriveTargets, l: f64) -> f64 {
        let phi = self.phi_with_targets(model, targets);
        model
            .rows
            .iter()
            .zip(phi.iter())
            .fold(0.0f64, |r, (row, v)| {
                r.max(if row.is_angle() { v.abs() } else { v.abs() / l })
            })
    }

    /// Velocities (eq. 3) and accelerations (eq. 4) at the solved position. Re-evaluates the
    /// constraint terms with q̇ for γ; φ_q is already factorised by [`Self::solve_position`].
    pub fn solve_rates(&mut self, model: &PlanarModel, targets: &DriveTargets) {
        self.rhs.fill(0.0);
        for (d, v) in model.drivers.iter().zip(&targets.velocity) {
            self.rhs[d.row] = *v;
        }
        let mut qd = self.rhs.clone();
        self.lu.solve(&mut qd);
        self.qd = qd;
        model.eval(self.q.as_slice(), self.qd.as_slice(), &mut self.eval);
        let mut qdd = -&self.eval.bias;
        for (d, a) in model.drivers.iter().zip(&targets.acceleration) {
            qdd[d.row] += *a;
        }
        self.lu.solve(&mut qdd);
        self.qdd = qdd;
    }
}
