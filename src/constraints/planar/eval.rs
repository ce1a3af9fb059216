//! Evaluating the planar model at a configuration: φ, φ_q, the acceleration terms, and the maps
//! from multipliers to joint reactions.

use super::body::{cross, BodyRef, BodyState};
use super::equations::RowValue;
use super::{PlanarJoint, PlanarModel};
use nalgebra::{DMatrix, DVector, Matrix3xX, Vector2};

/// Constraint values at one configuration (a per-sample scratch, allocated once).
#[derive(Debug, Clone)]
pub struct ConstraintEval {
    /// φ(q) without the drivers' prescribed values.
    pub phi: DVector<f64>,
    /// φ_q, m × n.
    pub jac: DMatrix<f64>,
    /// φ̇_q q̇ (so γ = −bias − φ_tt).
    pub bias: DVector<f64>,
    row: RowValue,
}

impl ConstraintEval {
    pub fn new(m: usize, n: usize) -> Self {
        Self {
            phi: DVector::zeros(m),
            jac: DMatrix::zeros(m, n),
            bias: DVector::zeros(m),
            row: RowValue::default(),
        }
    }
}

impl PlanarModel {
    /// Evaluates every row at (q, q̇).
    pub fn eval(&self, q: &[f64], qd: &[f64], out: &mut ConstraintEval) {
        out.jac.fill(0.0);
        for (r, row) in self.rows.iter().enumerate() {
            row.eval(q, qd, &mut out.row);
            out.phi[r] = out.row.phi;
            out.bias[r] = out.row.bias;
            for &(c, v) in &out.row.jac {
                out.jac[(r, c)] += v;
            }
        }
    }

    /// The linear map from the joint's multipliers to its reaction (parent on child) at the child's
    /// joint point: rows (Fx, Fy, M) in plane coordinates, columns the joint's rows of λ.
    pub fn reaction_map(
        &self,
        joint: &PlanarJoint,
        q: &[f64],
        jac: &DMatrix<f64>,
    ) -> Matrix3xX<f64> {
        let rows = joint.rows;
        let mut w = Matrix3xX::zeros(rows.len);
        let zero = vec![0.0; q.len()];
        // The generalized force of the rows on a body is −φ_qᵀλ; reduce it to the joint point.
        let at_point = |body: usize, p: Vector2<f64>, sign: f64, w: &mut Matrix3xX<f64>| {
            let state = BodyState::of(Some(body), q, &zero);
            let d = p - state.r;
            for k in 0..rows.len {
                let fx = -jac[(rows.start + k, 3 * body)];
                let fy = -jac[(rows.start + k, 3 * body + 1)];
                let mz = -jac[(rows.start + k, 3 * body + 2)];
                w[(0, k)] = sign * fx;
                w[(1, k)] = sign * fy;
                w[(2, k)] = sign * (mz - cross(d, Vector2::new(fx, fy)));
            }
        };
        let p = self.point(joint.child, joint.sc, q);
        match (joint.child, joint.parent) {
            (Some(c), _) => at_point(c, p, 1.0, &mut w),
            (None, Some(pb)) => at_point(pb, p, -1.0, &mut w),
            (None, None) => {}
        }
        w
    }

    /// World (plane) position of a body-fixed point.
    pub fn point(&self, body: BodyRef, s: Vector2<f64>, q: &[f64]) -> Vector2<f64> {
        match body {
            None => s,
            Some(b) => {
                let (sn, cs) = q[3 * b + 2].sin_cos();
                Vector2::new(q[3 * b], q[3 * b + 1])
                    + Vector2::new(cs * s.x - sn * s.y, sn * s.x + cs * s.y)
            }
        }
    }

    /// Adds to `out` the generalized force of a plane force `f` applied at the body-fixed point `s`.
    pub fn add_point_force(
        &self,
        body: BodyRef,
        s: Vector2<f64>,
        f: Vector2<f64>,
        q: &[f64],
        out: &mut DVector<f64>,
    ) {
        if let Some(b) = body {
            let arm = super::rot(q[3 * b + 2]) * s;
            out[3 * b] += f.x;
            out[3 * b + 1] += f.y;
            out[3 * b + 2] += cross(arm, f);
        }
    }

    /// Adds a torque about n on a body.
    pub fn add_torque(&self, body: BodyRef, t: f64, out: &mut DVector<f64>) {
        if let Some(b) = body {
            out[3 * b + 2] += t;
        }
    }
}
