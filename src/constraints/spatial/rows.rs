//! The spatial joint equations, one row each, with their Jacobians and acceleration terms.
//!
//! Every row is a function of world vectors and points of the two bodies of a joint, or of their
//! joint frames' relative quaternion. Its Jacobian row comes from the chain rule through
//! [`RowAcc`] (δP = δr + R(δπ′ × s), δx = R(δπ′ × x̂)), and its bias φ̇_q·v, the part of φ̈
//! without accelerations, from the product rule with the rates ẋ = ω × x and the acceleration
//! terms ω × (ω × x) of those vectors (the world angular acceleration is R ω̇′ exactly, so it adds
//! no bias).

use super::body::{BodyFrame, RowAcc};
use super::{SpatialJoint, SpatialModel};
use crate::model::{JointId, JointKind};
use nalgebra::{Quaternion, Vector3};
use std::f64::consts::PI;

/// One scalar constraint equation.
#[derive(Debug, Clone)]
pub enum Equation {
    /// x·(P_c − P_p): the component of the child's joint point relative to the parent's along x,
    /// a unit vector fixed on the parent (in its joint frame).
    Project {
        /// The joint.
        joint: JointId,
        /// The direction, on the parent.
        x: Vector3<f64>,
    },
    /// e·vec(q_rel): a component, along e (in the parent's joint frame), of the vector part of
    /// the relative quaternion q_rel = q_a* ⊗ q_b of the child's joint frame (q_b) with respect
    /// to the parent's (q_a). Zero for all three e only when the frames are parallel; zero along
    /// the two directions ⊥ an axis exactly when the relative rotation is about that axis.
    Orient {
        /// The joint.
        joint: JointId,
        /// The direction, in the parent's joint frame.
        e: Vector3<f64>,
    },
    /// The joint's coordinate (angle or displacement): a driver.
    Coordinate {
        /// The driven joint.
        joint: JointId,
    },
    /// q_f − multiplier·q_l − offset (`<mimic>`).
    Mimic {
        /// The joint with the `<mimic>` tag.
        follower: JointId,
        /// The joint it follows.
        leader: JointId,
        /// `multiplier`.
        multiplier: f64,
        /// `offset`.
        offset: f64,
    },
}

/// A row: its equation, whether it is an angle (rad) rather than a length (m), and what it
/// constrains (for `tribo check`).
#[derive(Debug, Clone)]
pub struct Row {
    /// What the row computes.
    pub equation: Equation,
    /// An angle (rad) rather than a length (m): for scale-free tolerances.
    pub angle: bool,
    /// What it constrains, in words.
    pub label: String,
}

/// x wrapped into (−π, π].
pub fn wrap_angle(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI {
        y - 2.0 * PI
    } else {
        y
    }
}

/// Value, rate and bias of one row.
#[derive(Debug, Clone, Copy, Default)]
pub struct RowEval {
    /// φ.
    pub value: f64,
    /// φ̇ = φ_q v.
    pub rate: f64,
    /// φ̇_q v: the part of φ̈ without accelerations.
    pub bias: f64,
}

impl RowEval {
    fn scaled(self, c: f64) -> Self {
        RowEval {
            value: c * self.value,
            rate: c * self.rate,
            bias: c * self.bias,
        }
    }
    fn add(&mut self, o: RowEval) {
        self.value += o.value;
        self.rate += o.rate;
        self.bias += o.bias;
    }
}

impl SpatialModel {
    /// The frames of a joint's parent and child at (q, v).
    pub(super) fn frames(&self, j: &SpatialJoint, q: &[f64], v: &[f64]) -> (BodyFrame, BodyFrame) {
        (BodyFrame::of(j.parent, q, v), BodyFrame::of(j.child, q, v))
    }

    /// x·(P_c − P_p) for x̂ fixed on the parent, with c times its gradient added to `acc`.
    fn project(
        j: &SpatialJoint,
        fp: &BodyFrame,
        fc: &BodyFrame,
        xh: &Vector3<f64>,
        c: f64,
        acc: &mut RowAcc,
    ) -> RowEval {
        let (x, xd, xb) = fp.vector(xh);
        let d = fc.point(&j.sc) - fp.point(&j.sp);
        let dd = fc.point_velocity(&j.sc) - fp.point_velocity(&j.sp);
        let db = fc.point_accel_bias(&j.sc) - fp.point_accel_bias(&j.sp);
        acc.vector(fp, xh, &d, c);
        acc.point(fc, &j.sc, &x, c);
        acc.point(fp, &j.sp, &x, -c);
        RowEval {
            value: x.dot(&d),
            rate: xd.dot(&d) + x.dot(&dd),
            bias: xb.dot(&d) + 2.0 * xd.dot(&dd) + x.dot(&db),
        }
        .scaled(c)
    }

    /// e·vec(q_a* ⊗ q_b), with c times its gradient added to `acc`.
    ///
    /// With δ_a, δ_b virtual rotations in the parent's and child's joint frames,
    /// δq_rel = −½(0, δ_a) ⊗ q_rel + ½ q_rel ⊗ (0, δ_b), so the gradients are
    /// ∂/∂δ_b = ½(w e + e × v) and ∂/∂δ_a = ½(−w e + e × v) for q_rel = (w, v); in body axes they are
    /// turned by the joint frames' axes (δ_a = R_pᵀ δπ′). The rate and the bias follow from
    /// q̇_rel = −½(0, Ω_a) ⊗ q_rel + ½ q_rel ⊗ (0, Ω_b) with the angular velocities Ω in the joint
    /// frames, constant when ω̇′ = 0.
    fn orient(
        j: &SpatialJoint,
        fp: &BodyFrame,
        fc: &BodyFrame,
        e: &Vector3<f64>,
        c: f64,
        acc: &mut RowAcc,
    ) -> RowEval {
        let qa = (fp.quat * j.qp).into_inner();
        let qb = (fc.quat * j.qc).into_inner();
        let qrel = qa.conjugate() * qb;
        let (w, v) = (qrel.w, qrel.imag());
        let ga = (e.cross(&v) - e * w) * 0.5;
        let gb = (e.cross(&v) + e * w) * 0.5;
        acc.body_rotation(fp, &(j.rp * ga), c);
        acc.body_rotation(fc, &(j.rc * gb), c);
        let pure = |x: Vector3<f64>| Quaternion::from_parts(0.0, x);
        let oa = pure(j.rp.transpose() * fp.wb * 0.5);
        let ob = pure(j.rc.transpose() * fc.wb * 0.5);
        let qd = qrel * ob - oa * qrel;
        let qdd = qd * ob - oa * qd;
        RowEval {
            value: e.dot(&v),
            rate: e.dot(&qd.imag()),
            bias: e.dot(&qdd.imag()),
        }
        .scaled(c)
    }

    /// The raw angle atan2(s, c) of a revolute joint at q, in (−π, π].
    pub(super) fn raw_angle(&self, j: &SpatialJoint, q: &[f64]) -> f64 {
        let (fp, fc) = self.frames(j, q, &[]);
        let y = fc.rot * (j.rc * j.u1);
        let s = (fp.rot * (j.rp * j.u2)).dot(&y);
        let c = (fp.rot * (j.rp * j.u1)).dot(&y);
        s.atan2(c)
    }

    /// The coordinate of a revolute, continuous or prismatic joint (value, rate, bias), with c
    /// times its gradient added to `acc`.
    ///
    /// Revolute: θ = h + wrap(atan2(s, c) − h) with s = u2_p·u1_c, c = u1_p·u1_c (the child's u1
    /// against the parent's u1 and u2 = axis × u1) and h the branch hint; exact also off the
    /// constraint manifold, dθ = (c ds − s dc)/(s² + c²). Prismatic: d = axis_p·(P_c − P_p).
    pub(super) fn coordinate(
        &self,
        id: JointId,
        q: &[f64],
        v: &[f64],
        k: f64,
        acc: &mut RowAcc,
    ) -> RowEval {
        let j = &self.joints[id];
        let (fp, fc) = self.frames(j, q, v);
        match j.kind {
            JointKind::Revolute | JointKind::Continuous => {
                let (u1h, u2h, yh) = (j.rp * j.u1, j.rp * j.u2, j.rc * j.u1);
                let (x1, x1d, x1b) = fp.vector(&u1h);
                let (x2, x2d, x2b) = fp.vector(&u2h);
                let (y, yd, yb) = fc.vector(&yh);
                let (s, c) = (x2.dot(&y), x1.dot(&y));
                let (sd, cd) = (x2d.dot(&y) + x2.dot(&yd), x1d.dot(&y) + x1.dot(&yd));
                let sb = x2b.dot(&y) + 2.0 * x2d.dot(&yd) + x2.dot(&yb);
                let cb = x1b.dot(&y) + 2.0 * x1d.dot(&yd) + x1.dot(&yb);
                let n = s * s + c * c;
                let h = j.hint.map_or(0.0, |i| q[i]);
                let theta = h + wrap_angle(s.atan2(c) - h);
                // ds and dc, weighted by ∂θ/∂s = c/n and ∂θ/∂c = −s/n.
                let (ws, wc) = (k * c / n, -k * s / n);
                acc.vector(&fp, &u2h, &y, ws);
                acc.vector(&fc, &yh, &x2, ws);
                acc.vector(&fp, &u1h, &y, wc);
                acc.vector(&fc, &yh, &x1, wc);
                let rate = (c * sd - s * cd) / n;
                let bias =
                    (c * sb - s * cb) / n - 2.0 * (c * sd - s * cd) * (s * sd + c * cd) / (n * n);
                RowEval {
                    value: theta,
                    rate,
                    bias,
                }
                .scaled(k)
            }
            JointKind::Prismatic => Self::project(j, &fp, &fc, &j.axis_on_parent(), k, acc),
            JointKind::Fixed | JointKind::Spherical => {
                acc.touch(&fp);
                acc.touch(&fc);
                RowEval::default()
            }
        }
    }

    /// Row `r` at (q, v): value, rate, bias, with its gradient in `acc` (cleared first).
    pub fn eval_row(&self, r: usize, q: &[f64], v: &[f64], acc: &mut RowAcc) -> RowEval {
        *acc = RowAcc::default();
        match self.rows[r].equation {
            Equation::Project { joint, x } => {
                let j = &self.joints[joint];
                let (fp, fc) = self.frames(j, q, v);
                Self::project(j, &fp, &fc, &x, 1.0, acc)
            }
            Equation::Orient { joint, e } => {
                let j = &self.joints[joint];
                let (fp, fc) = self.frames(j, q, v);
                Self::orient(j, &fp, &fc, &e, 1.0, acc)
            }
            Equation::Coordinate { joint } => self.coordinate(joint, q, v, 1.0, acc),
            Equation::Mimic {
                follower,
                leader,
                multiplier,
                offset,
            } => {
                let mut e = self.coordinate(follower, q, v, 1.0, acc);
                e.add(self.coordinate(leader, q, v, -multiplier, acc));
                e.value -= offset;
                e
            }
        }
    }
}
