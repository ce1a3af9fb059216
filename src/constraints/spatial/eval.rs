//! The spatial model as a [`Model`]: evaluation of the rows, reactions, friction geometry, forces.

use super::body::{quat_from_slice, BodyFrame, RowAcc};
use super::rows::wrap_angle;
use super::{SpatialJoint, SpatialModel};
use crate::constraints::{
    ConstraintEval, DriverRow, FrictionGeometry, LinkMotion, Model, RowRange,
};
use crate::friction::LoadLaw;
use crate::model::{JointId, JointKind, LinkId};
use nalgebra::{UnitQuaternion, Vector3};

/// The reaction map of one joint: for each of its rows (at most 6), the reaction (force, moment)
/// of the parent on the child at the child's joint point, world frame, per unit multiplier.
pub type ReactionMap = [[f64; 6]; 6];

impl SpatialModel {
    /// The body and body-fixed vector (from the centre of mass) of a point given in a link's frame;
    /// for the world or the root (fixed at the world's identity), the world point.
    pub fn attach(&self, link: Option<LinkId>, p: &Vector3<f64>) -> (Option<usize>, Vector3<f64>) {
        match link.and_then(|l| self.body_of_link[l]) {
            Some(b) => (Some(b), p - self.bodies[b].com_link),
            None => (None, *p),
        }
    }

    /// The linear map from the joint's multipliers to its reaction (parent on child) at the child's
    /// joint point, world frame: column k (the joint's k-th row) = (Fx, Fy, Fz, Mx, My, Mz). The
    /// generalized force of the rows on the child is −φ_qᵀλ; its moment about the centre of mass
    /// (body axes) is rotated to the world and moved to the joint point. A loop joint closing on
    /// the ground takes the parent's side with the sign reversed.
    pub fn reaction_map(&self, j: &SpatialJoint, q: &[f64], eval: &ConstraintEval) -> ReactionMap {
        let mut w = [[0.0; 6]; 6];
        let (fp, fc) = self.frames(j, q, &[]);
        let p = fc.point(&j.sc);
        let (frame, sign) = match (j.child, j.parent) {
            (Some(_), _) => (fc, 1.0),
            (None, Some(_)) => (fp, -1.0),
            (None, None) => return w,
        };
        let b = frame.body.expect("a moving body");
        let arm = p - frame.r;
        for (k, col) in w.iter_mut().enumerate().take(j.rows.len) {
            let r = j.rows.start + k;
            let g = |i: usize| -eval.jac.get(r, 6 * b + i);
            let f = Vector3::new(g(0), g(1), g(2));
            let m = frame.rot * Vector3::new(g(3), g(4), g(5)) - arm.cross(&f);
            for i in 0..3 {
                col[i] = sign * f[i];
                col[3 + i] = sign * m[i];
            }
        }
        w
    }

    /// Friction geometry with the velocities when known (a spherical joint needs them for its
    /// direction; without them it gets none).
    fn friction_geometry_impl(
        &self,
        joint: JointId,
        law: &LoadLaw,
        q: &[f64],
        v: Option<&[f64]>,
        eval: &ConstraintEval,
        out: &mut FrictionGeometry,
    ) {
        let j = &self.joints[joint];
        out.dir.clear();
        let dim = law.load_dim();
        out.load.resize(dim, Vec::new());
        for l in &mut out.load {
            l.clear();
        }
        let (fp, fc) = self.frames(j, q, v.unwrap_or(&[]));
        let axis = fp.rot * j.axis_on_parent();
        let u1 = fp.rot * (j.rp * j.u1);
        let u2 = fp.rot * (j.rp * j.u2);
        // Unit friction on the child along/about the axis, and its reaction on the parent.
        let mut acc = RowAcc::default();
        match j.kind {
            JointKind::Revolute | JointKind::Continuous => {
                acc.rotation(&fc, &axis, 1.0);
                acc.rotation(&fp, &axis, -1.0);
            }
            JointKind::Prismatic => {
                let p = fc.point(&j.sc);
                acc.point(&fc, &j.sc, &axis, 1.0);
                acc.point(&fp, &(fp.rot.transpose() * (p - fp.r)), &axis, -1.0);
            }
            JointKind::Spherical => {
                let rel = fc.w - fp.w;
                let n = rel.norm();
                if n > 0.0 {
                    let e = rel / n;
                    acc.rotation(&fc, &e, 1.0);
                    acc.rotation(&fp, &e, -1.0);
                }
            }
            JointKind::Fixed => {}
        }
        acc.push_sparse(&mut out.dir);
        // The load vector, as rows of λ.
        let w = self.reaction_map(j, q, eval);
        let f = |col: &[f64; 6], d: &Vector3<f64>| col[0] * d.x + col[1] * d.y + col[2] * d.z;
        let m = |col: &[f64; 6], d: &Vector3<f64>| col[3] * d.x + col[4] * d.y + col[5] * d.z;
        let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
        for (k, col) in w.iter().enumerate().take(j.rows.len) {
            let c = j.rows.start + k;
            let y: [f64; 5] = match law {
                LoadLaw::Journal { .. } => [f(col, &u1), f(col, &u2), 0.0, 0.0, 0.0],
                LoadLaw::Guide { .. } => [f(col, &u1), m(col, &u2), 0.0, 0.0, 0.0],
                LoadLaw::Bearing { .. } => [
                    f(col, &u1),
                    f(col, &u2),
                    f(col, &axis),
                    m(col, &u1),
                    m(col, &u2),
                ],
                LoadLaw::Slider { .. } => [f(col, &u1), f(col, &u2), m(col, &u1), m(col, &u2), 0.0],
                LoadLaw::Ball { .. } => [f(col, &ex), f(col, &ey), f(col, &ez), 0.0, 0.0],
            };
            for (row, yk) in out.load.iter_mut().zip(y) {
                row.push((c, yk));
            }
        }
    }

    /// A human description of row `r` (joint name left to the caller): what it constrains.
    pub fn row_label(&self, r: usize) -> &str {
        &self.rows[r].label
    }

    /// The joint a row belongs to (its own equations, its mimic row or its driver).
    pub fn row_joint(&self, r: usize) -> JointId {
        use super::rows::Equation;
        match self.rows[r].equation {
            Equation::Project { joint, .. }
            | Equation::Orient { joint, .. }
            | Equation::Coordinate { joint } => joint,
            Equation::Mimic { follower, .. } => follower,
        }
    }
}

impl Model for SpatialModel {
    fn name(&self) -> &'static str {
        "spatial"
    }
    fn nq(&self) -> usize {
        7 * self.bodies.len() + self.hints
    }
    fn nv(&self) -> usize {
        6 * self.bodies.len()
    }
    fn m(&self) -> usize {
        self.rows.len()
    }
    fn q0(&self) -> Vec<f64> {
        self.bodies
            .iter()
            .flat_map(|b| b.q0)
            .chain(self.hints0.iter().copied())
            .collect()
    }
    fn length_scale(&self) -> f64 {
        self.length_scale
    }
    fn drivers(&self) -> &[DriverRow] {
        &self.drivers
    }
    fn joint_rows(&self, joint: JointId) -> RowRange {
        self.joints[joint].rows
    }
    fn row_is_angle(&self, row: usize) -> bool {
        self.rows[row].angle
    }
    fn velocity_is_angular(&self, i: usize) -> bool {
        i % 6 >= 3
    }

    fn eval(&self, q: &[f64], v: &[f64], out: &mut ConstraintEval) {
        out.jac.clear();
        let mut acc = RowAcc::default();
        for r in 0..self.rows.len() {
            let e = self.eval_row(r, q, v, &mut acc);
            out.phi[r] = e.value;
            out.bias[r] = e.bias;
            acc.push_into(&mut out.jac);
            out.jac.end_row();
        }
    }

    fn integrate(&self, q: &mut [f64], dv: &[f64], scale: f64) {
        for b in 0..self.bodies.len() {
            for k in 0..3 {
                q[7 * b + k] += scale * dv[6 * b + k];
            }
            let rot = Vector3::new(dv[6 * b + 3], dv[6 * b + 4], dv[6 * b + 5]) * scale;
            let qn =
                quat_from_slice(&q[7 * b + 3..7 * b + 7]) * UnitQuaternion::from_scaled_axis(rot);
            let c = qn.quaternion().coords;
            q[7 * b + 3] = c[3];
            q[7 * b + 4] = c[0];
            q[7 * b + 5] = c[1];
            q[7 * b + 6] = c[2];
        }
        // The branch hints follow the angles (each step turns a joint by less than π).
        for j in &self.joints {
            if let Some(h) = j.hint {
                q[h] += wrap_angle(self.raw_angle(j, q) - q[h]);
            }
        }
    }

    fn joint_coordinate(&self, joint: JointId, q: &[f64], v: &[f64]) -> Option<(f64, f64)> {
        let j = &self.joints[joint];
        match j.kind {
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => {
                let e = self.coordinate(joint, q, v, 1.0, &mut RowAcc::default());
                Some((e.value, e.rate))
            }
            // The 'axis' of a ball joint is its relative angular velocity: rate = |ω_rel|.
            JointKind::Spherical => {
                let (fp, fc) = self.frames(j, q, v);
                Some((0.0, (fc.w - fp.w).norm()))
            }
            JointKind::Fixed => None,
        }
    }

    fn reaction(
        &self,
        joint: JointId,
        q: &[f64],
        eval: &ConstraintEval,
        lambda: &[f64],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let j = &self.joints[joint];
        let w = self.reaction_map(j, q, eval);
        let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
        for (k, col) in w.iter().enumerate().take(j.rows.len) {
            let l = lambda[j.rows.start + k];
            f += Vector3::new(col[0], col[1], col[2]) * l;
            m += Vector3::new(col[3], col[4], col[5]) * l;
        }
        (f, m)
    }

    fn friction_geometry(
        &self,
        joint: JointId,
        law: &LoadLaw,
        q: &[f64],
        eval: &ConstraintEval,
        out: &mut FrictionGeometry,
    ) {
        self.friction_geometry_impl(joint, law, q, None, eval, out);
    }

    fn friction_geometry_at(
        &self,
        joint: JointId,
        law: &LoadLaw,
        q: &[f64],
        v: &[f64],
        eval: &ConstraintEval,
        out: &mut FrictionGeometry,
    ) {
        self.friction_geometry_impl(joint, law, q, Some(v), eval, out);
    }

    fn inertia_and_gravity(
        &self,
        _q: &[f64],
        v: &[f64],
        vdot: &[f64],
        gravity: &Vector3<f64>,
        out: &mut [f64],
    ) {
        for (b, body) in self.bodies.iter().enumerate() {
            let o = 6 * b;
            for k in 0..3 {
                out[o + k] = body.mass * (gravity[k] - vdot[o + k]);
            }
            let w = Vector3::new(v[o + 3], v[o + 4], v[o + 5]);
            let wd = Vector3::new(vdot[o + 3], vdot[o + 4], vdot[o + 5]);
            let n = -(body.inertia * wd) - w.cross(&(body.inertia * w));
            for k in 0..3 {
                out[o + 3 + k] = n[k];
            }
        }
    }

    fn add_point_force(
        &self,
        link: Option<LinkId>,
        point: &Vector3<f64>,
        f: &Vector3<f64>,
        q: &[f64],
        out: &mut [f64],
    ) {
        let (Some(b), s) = self.attach(link, point) else {
            return;
        };
        // δW = f·δP = f·δr + δπ′·(s × Rᵀf).
        let frame = BodyFrame::of(Some(b), q, &[]);
        let m = s.cross(&(frame.rot.transpose() * f));
        for k in 0..3 {
            out[6 * b + k] += f[k];
            out[6 * b + 3 + k] += m[k];
        }
    }

    fn point_motion(
        &self,
        link: Option<LinkId>,
        point: &Vector3<f64>,
        q: &[f64],
        v: &[f64],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (body, s) = self.attach(link, point);
        let frame = BodyFrame::of(body, q, v);
        (frame.point(&s), frame.point_velocity(&s))
    }

    fn link_motions(&self, q: &[f64], v: &[f64], vdot: &[f64]) -> Vec<(LinkId, LinkMotion)> {
        self.bodies
            .iter()
            .enumerate()
            .map(|(b, body)| {
                let f = BodyFrame::of(Some(b), q, v);
                let o = 6 * b;
                let motion = LinkMotion {
                    com: f.r,
                    velocity: f.rd,
                    acceleration: Vector3::new(vdot[o], vdot[o + 1], vdot[o + 2]),
                    angular_velocity: f.w,
                    angular_acceleration: f.rot
                        * Vector3::new(vdot[o + 3], vdot[o + 4], vdot[o + 5]),
                };
                (body.link, motion)
            })
            .collect()
    }

    fn out_of_model(&self, _v: &Vector3<f64>) -> f64 {
        0.0
    }

    fn tree_blocks(&self) -> Option<Vec<crate::constraints::TreeBlock>> {
        self.tree()
    }

    fn tree_positions(
        &self,
        blocks: &[crate::constraints::TreeBlock],
        q: &mut [f64],
        drives: &[f64],
    ) -> bool {
        self.forward_positions(blocks, q, drives)
    }
}
