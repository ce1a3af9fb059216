//! The planar model as a [`Model`]: evaluation of the rows, reactions, friction geometry, forces.

use super::body::{cross, perp, rot, BodyRef, BodyState};
use super::equations::Pin;
use super::{Coordinate, PlanarJoint, PlanarModel, Row, RowBlock};
use crate::constraints::{
    ConstraintEval, DriverRow, EvalParts, FrictionGeometry, Jacobian, LinkMotion, Model, RowRange,
    SparseVec,
};
use crate::friction::LoadLaw;
use crate::model::{JointId, JointKind, LinkId};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

impl PlanarModel {
    /// The linear map from the joint's multipliers to its reaction (parent on child) at the child's
    /// joint point: rows (Fx, Fy, M) in plane coordinates, columns the joint's rows of λ (a planar
    /// joint has at most three; the columns beyond are zero). Fixed-size, as the hot loop builds it.
    pub fn reaction_map(
        &self,
        joint: &PlanarJoint,
        q: &[f64],
        eval: &ConstraintEval,
    ) -> Matrix3<f64> {
        let mut w = Matrix3::zeros();
        let Some((body, sign)) = Self::reacting_body(joint) else {
            return w;
        };
        let p = self.point_at(joint.child, joint.sc, q, eval);
        // The generalized force of the rows on a body is −φ_qᵀλ; reduce it to the joint point.
        let d = p - Vector2::new(q[3 * body], q[3 * body + 1]);
        for k in 0..joint.rows.len {
            let g = body_entries(&eval.jac, joint.rows.start + k, body);
            let (fx, fy, mz) = (-g[0], -g[1], -g[2]);
            w[(0, k)] = sign * fx;
            w[(1, k)] = sign * fy;
            w[(2, k)] = sign * (mz - cross(d, Vector2::new(fx, fy)));
        }
        w
    }

    /// The force rows (Fx, Fy) of [`Self::reaction_map`] alone, one pair per row of the joint:
    /// they do not depend on the joint point, and a journal's load is the force alone, so that the
    /// per-sample friction geometry of a journal skips the point and the moments.
    fn force_map(joint: &PlanarJoint, eval: &ConstraintEval) -> [[f64; 2]; 3] {
        let mut w = [[0.0; 2]; 3];
        if let Some((body, sign)) = Self::reacting_body(joint) {
            for (k, wk) in w.iter_mut().enumerate().take(joint.rows.len) {
                let g = body_entries(&eval.jac, joint.rows.start + k, body);
                *wk = [sign * -g[0], sign * -g[1]];
            }
        }
        w
    }

    /// The body whose generalized forces give a joint's reaction, with the sign that makes it the
    /// parent's action on the child: the child, or the parent when the child is the ground. `None`
    /// for a joint between two grounds. Checks the planar bound of three rows a joint.
    #[inline]
    fn reacting_body(joint: &PlanarJoint) -> Option<(usize, f64)> {
        assert!(joint.rows.len <= 3, "a planar joint has at most three rows");
        match (joint.child, joint.parent) {
            (Some(c), _) => Some((c, 1.0)),
            (None, Some(pb)) => Some((pb, -1.0)),
            (None, None) => None,
        }
    }

    /// World (plane) position of a body-fixed point.
    pub fn point(&self, body: BodyRef, s: Vector2<f64>, q: &[f64]) -> Vector2<f64> {
        match body {
            None => s,
            Some(b) => Vector2::new(q[3 * b], q[3 * b + 1]) + rot(q[3 * b + 2]) * s,
        }
    }

    /// [`Self::point`] with the body's rotation taken from the evaluation at `q` when it has it
    /// (the same angle, bit for bit), to save the sine and cosine in the per-sample friction
    /// geometry.
    #[inline]
    fn point_at(
        &self,
        body: BodyRef,
        s: Vector2<f64>,
        q: &[f64],
        eval: &ConstraintEval,
    ) -> Vector2<f64> {
        match body {
            None => s,
            Some(b) => Vector2::new(q[3 * b], q[3 * b + 1]) + Self::rotation(b, q, eval) * s,
        }
    }

    /// A(φ) of body `b` at `q` (the identity for the ground), from the evaluation's body states
    /// when they are at the same angle.
    fn rotation_at(body: BodyRef, q: &[f64], eval: &ConstraintEval) -> Matrix2<f64> {
        body.map_or(Matrix2::identity(), |b| Self::rotation(b, q, eval))
    }

    fn rotation(b: usize, q: &[f64], eval: &ConstraintEval) -> Matrix2<f64> {
        let phi = q[3 * b + 2];
        match eval.bodies.get(b) {
            Some(st) if st.phi.to_bits() == phi.to_bits() => st.a,
            _ => rot(phi),
        }
    }

    /// [`Model::joint_coordinate`] with the rotations the evaluation at `q` cached (bit for bit
    /// the same values): a prismatic joint's coordinate otherwise takes a sine and cosine a body.
    #[inline(always)]
    fn coordinate_at(
        joint: &PlanarJoint,
        q: &[f64],
        v: &[f64],
        eval: &ConstraintEval,
    ) -> Option<(f64, f64)> {
        // `Coordinate::value`'s arithmetic, over states whose A(φ) comes from `eval` (and inline:
        // the call and the copy of the coordinate cost more than an angle's arithmetic).
        match *joint.coordinate.as_ref()? {
            Coordinate::Angle {
                i,
                j,
                sigma,
                offset,
            } => {
                let angle = |b: BodyRef, x: &[f64]| b.map_or(0.0, |b| x[3 * b + 2]);
                Some((
                    offset + sigma * (angle(j, q) - angle(i, q)),
                    sigma * (angle(j, v) - angle(i, v)),
                ))
            }
            Coordinate::Slide {
                i,
                si,
                u,
                j,
                sj,
                offset,
            } => {
                let (bi, bj) = (Self::state_at(i, q, v, eval), Self::state_at(j, q, v, eval));
                let uv = bi.a * u;
                let d = bj.point(sj) - bi.point(si);
                let dd = bj.point_velocity(sj) - bi.point_velocity(si);
                Some((
                    offset + uv.dot(&d),
                    uv.dot(&dd) + perp(uv).dot(&d) * bi.omega,
                ))
            }
        }
    }

    /// [`BodyState::of`] with A(φ) from the evaluation at `q` when it has it (the same state, bit
    /// for bit, without the sine and cosine).
    #[inline(always)]
    fn state_at(body: BodyRef, q: &[f64], v: &[f64], eval: &ConstraintEval) -> BodyState {
        match body {
            None => BodyState::GROUND,
            Some(b) => BodyState {
                r: Vector2::new(q[3 * b], q[3 * b + 1]),
                phi: q[3 * b + 2],
                rd: Vector2::new(v[3 * b], v[3 * b + 1]),
                omega: v[3 * b + 2],
                a: Self::rotation(b, q, eval),
            },
        }
    }

    /// The body and body-fixed vector of a point given in a link's frame (or the world).
    pub fn attach(&self, link: Option<LinkId>, p: &Vector3<f64>) -> (BodyRef, Vector2<f64>) {
        match link {
            None => (None, self.frame.to_plane(p)),
            Some(l) => match self.body_of_link[l] {
                Some(b) => (Some(b), self.bodies[b].local(&self.frame, p)),
                // The root is fixed to the world at the identity.
                None => (None, self.frame.to_plane(p)),
            },
        }
    }

    /// Adds the generalized force of a plane force `f` at the body-fixed point `s`.
    fn add_plane_force(
        &self,
        body: BodyRef,
        s: Vector2<f64>,
        f: Vector2<f64>,
        q: &[f64],
        out: &mut [f64],
    ) {
        self.add_plane_force_with(body, s, f, |b| rot(q[3 * b + 2]), q, out)
    }

    /// [`Self::add_plane_force`] with body b's rotation A(φ) from `rotation(b)` (the
    /// evaluation's, when the caller has it).
    #[inline]
    fn add_plane_force_with(
        &self,
        body: BodyRef,
        s: Vector2<f64>,
        f: Vector2<f64>,
        rotation: impl Fn(usize) -> Matrix2<f64>,
        _q: &[f64],
        out: &mut [f64],
    ) {
        if let Some(b) = body {
            let arm = rotation(b) * s;
            out[3 * b] += f.x;
            out[3 * b + 1] += f.y;
            out[3 * b + 2] += cross(arm, f);
        }
    }
}

/// `v` as `n` entries to be written over, keeping its storage (and its values, which the caller
/// overwrites) when it has that length already: a joint's friction geometry has the same pattern
/// at every sample.
#[inline]
fn entries(v: &mut SparseVec, n: usize) -> &mut [(usize, f64)] {
    if v.len() != n {
        v.clear();
        v.resize(n, (0, 0.0));
    }
    v
}

impl PlanarModel {
    /// Hands every row once, in order, to `pin` (rows r and r + 1 of a point coincidence together,
    /// sharing their bodies, points and products) or to `row` (row r alone), both writing into
    /// `out`: by the plan, or one row at a time where the plan does not cover the rows (`by_plan`
    /// false) or a planned pin is not one at these states. φ, φ_q and the bias walk the rows this
    /// same way. (Two plain functions over an explicit `out`, rather than one closure over an enum
    /// of the two cases: that costs 0.6k instructions a sample on the targets' slider-crank.)
    #[inline(always)]
    fn visit_rows<'s, T: ?Sized>(
        &self,
        by_plan: bool,
        states: &'s [BodyState],
        out: &mut T,
        pin: impl Fn(&mut T, usize, &Pin<'s>),
        row: impl Fn(&mut T, usize),
    ) {
        if !by_plan {
            (0..self.rows.len()).for_each(|r| row(out, r));
            return;
        }
        for block in &self.plan {
            match *block {
                RowBlock::Pin(r) => match Pin::of(&self.rows[r], states) {
                    Some(p) => pin(out, r, &p),
                    None => {
                        row(out, r);
                        row(out, r + 1);
                    }
                },
                RowBlock::Single(r) => row(out, r),
            }
        }
    }

    /// φ of one row.
    #[inline(always)]
    fn row_value(eq: &Row, states: &[BodyState]) -> f64 {
        let mut phi = 0.0;
        eq.value_into(states, 1.0, &mut phi);
        phi
    }

    /// φ̇_q q̇ of one row.
    #[inline(always)]
    fn row_bias(eq: &Row, states: &[BodyState]) -> f64 {
        let mut bias = 0.0;
        eq.bias_into(states, 1.0, &mut bias);
        bias
    }
}

/// The entries of row `r` of φ_q in the three columns of `body`, summed (as [`Jacobian::get`]
/// does, in the row's order, so bit for bit the same sums).
///
/// A planar row writes its entries a body at a time, the three columns (3b, 3b + 1, 3b + 2) of
/// body b together ([`super::Row::columns_into`]), so that only the first column of each triple
/// needs a look: the reaction maps of the friction geometry read these at every sample, and a
/// test of every entry against the body's columns was most of their cost.
#[inline(always)]
fn body_entries(jac: &Jacobian, r: usize, body: usize) -> [f64; 3] {
    let (cols, vals) = jac.row(r);
    debug_assert_eq!(cols.len() % 3, 0, "a planar row's entries come in triples");
    let mut g = [0.0; 3];
    for (c, v) in cols.chunks_exact(3).zip(vals.chunks_exact(3)) {
        if c[0] == 3 * body {
            g[0] += v[0];
            g[1] += v[1];
            g[2] += v[2];
        }
    }
    g
}

impl PlanarModel {
    /// Gives `jac` the rows' pattern (the same at every configuration) unless it has it already,
    /// so that an evaluation only writes the values.
    fn jacobian_pattern(&self, jac: &mut Jacobian) {
        if jac.nrows() == self.rows.len() && jac.ncols == self.nv() {
            return;
        }
        // Over `jac`'s storage, each vector sized once from the rows' counts (written row by row
        // into a new matrix they grew by doubling: nine allocations and reallocations of the
        // first sample on the targets' slider-crank, against two).
        let entries = self.rows.iter().map(Row::column_count).sum();
        jac.ncols = self.nv();
        jac.row_ptr.clear();
        jac.row_ptr.reserve_exact(self.rows.len() + 1);
        jac.row_ptr.push(0);
        jac.col.clear();
        jac.col.reserve_exact(entries);
        for eq in &self.rows {
            eq.columns_into(&mut jac.col);
            jac.end_row();
        }
        jac.val.clear();
        jac.val.resize(jac.col.len(), 0.0);
    }
}

impl Model for PlanarModel {
    fn name(&self) -> &'static str {
        "planar"
    }
    fn nq(&self) -> usize {
        3 * self.bodies.len()
    }
    fn nv(&self) -> usize {
        3 * self.bodies.len()
    }
    fn m(&self) -> usize {
        self.rows.len()
    }
    fn q0(&self) -> Vec<f64> {
        self.bodies.iter().flat_map(|b| b.q0).collect()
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
        self.rows[row].is_angle()
    }
    fn velocity_is_angular(&self, i: usize) -> bool {
        i % 3 == 2
    }

    fn eval(&self, q: &[f64], v: &[f64], out: &mut ConstraintEval) {
        self.eval_parts(q, v, EvalParts::ALL, out);
    }

    fn eval_parts(&self, q: &[f64], v: &[f64], parts: EvalParts, out: &mut ConstraintEval) {
        // The parts apart, the body states among them (rather than taken out of `out` and put
        // back, which cost a tenth of a bias evaluation).
        let ConstraintEval {
            phi,
            jac,
            bias,
            bodies: states,
        } = out;
        if states.len() == self.bodies.len() {
            // The velocities only where the bias is asked for (the others do not read them).
            for (b, st) in states.iter_mut().enumerate() {
                if parts.bias {
                    st.update(b, q, v);
                } else {
                    st.update_pose(b, q);
                }
            }
        } else {
            states.clear();
            states.extend((0..self.bodies.len()).map(|b| BodyState::of(Some(b), q, v)));
        }
        let states: &[BodyState] = states;
        let by_plan = RowBlock::rows(&self.plan) == self.rows.len();
        let rows = &self.rows;
        if parts.phi && parts.jacobian {
            // Together, in one walk of the rows: a pin's two rows share their products.
            self.jacobian_pattern(jac);
            let mut both = (phi.as_mut_slice(), jac.val.as_mut_slice(), 0);
            self.visit_rows(
                by_plan,
                states,
                &mut both,
                |(phi, val, at), r, pin| pin.values_and_jacobian_into(&mut phi[r..], val, at),
                |(phi, val, at), r| {
                    phi[r] = Self::row_value(&rows[r], states);
                    rows[r].jacobian_into(states, 1.0, val, at);
                },
            );
            assert_eq!(both.2, jac.val.len(), "the rows' pattern");
        } else if parts.phi {
            self.visit_rows(
                by_plan,
                states,
                phi.as_mut_slice(),
                |phi, r, pin| phi[r..r + 2].copy_from_slice(&pin.values()),
                |phi, r| phi[r] = Self::row_value(&rows[r], states),
            );
        }
        if parts.jacobian && !parts.phi {
            self.jacobian_pattern(jac);
            let mut val = (jac.val.as_mut_slice(), 0);
            self.visit_rows(
                by_plan,
                states,
                &mut val,
                |(val, at), _, pin| pin.jacobian_into(val, at),
                |(val, at), r| rows[r].jacobian_into(states, 1.0, val, at),
            );
            assert_eq!(val.1, jac.val.len(), "the rows' pattern");
        }
        if parts.bias {
            self.visit_rows(
                by_plan,
                states,
                bias.as_mut_slice(),
                |bias, r, pin| bias[r..r + 2].copy_from_slice(&pin.biases()),
                |bias, r| bias[r] = Self::row_bias(&rows[r], states),
            );
        }
    }

    fn integrate(&self, q: &mut [f64], dv: &[f64], scale: f64) {
        for (qi, d) in q.iter_mut().zip(dv) {
            *qi += scale * d;
        }
    }

    fn positions_are_vectors(&self) -> bool {
        true
    }

    fn joint_coordinate(&self, joint: JointId, q: &[f64], v: &[f64]) -> Option<(f64, f64)> {
        self.joints[joint].coordinate.map(|c| c.value(q, v))
    }

    fn reaction(
        &self,
        joint: JointId,
        q: &[f64],
        eval: &ConstraintEval,
        lambda: &[f64],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let pj = &self.joints[joint];
        let w = self.reaction_map(pj, q, eval);
        let y = pj
            .rows
            .range()
            .enumerate()
            .fold(Vector3::zeros(), |y, (k, r)| y + w.column(k) * lambda[r]);
        (
            self.frame.to_world(&Vector2::new(y[0], y[1])),
            self.frame.n * y[2],
        )
    }

    fn friction_geometry(
        &self,
        joint: JointId,
        law: &LoadLaw,
        q: &[f64],
        eval: &ConstraintEval,
        out: &mut FrictionGeometry,
    ) {
        let pj = &self.joints[joint];
        // The entries are written over `out`'s own (a joint's pattern is the same at every sample,
        // so that the hot loop only overwrites values; pushing them one at a time, or copying them
        // in from an array, was most of this function's cost).
        let bodies = pj.child.is_some() as usize + pj.parent.is_some() as usize;
        // The axis in the plane and the child's joint point, for a prismatic direction and a
        // guide's load: computed once for both (each took a rotation look-up and a product).
        let guide = matches!(law, LoadLaw::Guide { .. });
        let (u, p) = if pj.kind == JointKind::Prismatic || guide {
            (
                Self::rotation_at(pj.parent, q, eval) * pj.u,
                self.point_at(pj.child, pj.sc, q, eval),
            )
        } else {
            (Vector2::zeros(), Vector2::zeros())
        };
        // Unit friction on the child along/about the axis, and its reaction on the parent.
        match pj.kind {
            JointKind::Prismatic => {
                let dir = entries(&mut out.dir, 3 * bodies);
                let mut at = 0;
                for (body, f) in [(pj.child, u), (pj.parent, -u)] {
                    if let Some(b) = body {
                        let arm = p - Vector2::new(q[3 * b], q[3 * b + 1]);
                        dir[at..at + 3].copy_from_slice(&[
                            (3 * b, f.x),
                            (3 * b + 1, f.y),
                            (3 * b + 2, cross(arm, f)),
                        ]);
                        at += 3;
                    }
                }
            }
            _ => {
                let dir = entries(&mut out.dir, bodies);
                let mut at = 0;
                for (body, sigma) in [(pj.child, pj.sigma), (pj.parent, -pj.sigma)] {
                    if let Some(b) = body {
                        dir[at] = (3 * b + 2, sigma);
                        at += 1;
                    }
                }
            }
        }
        // The load vector: (Fx, Fy) for a journal, (N, M) for a guide; one entry per row.
        if out.load.len() != 2 {
            out.load.resize(2, Vec::new());
        }
        let [load0, load1] = &mut out.load[..] else {
            unreachable!("two load rows")
        };
        let rows = pj.rows.len;
        let (load0, load1) = (entries(load0, rows), entries(load1, rows));
        match law {
            LoadLaw::Guide { .. } => {
                // `reaction_map`'s columns, one row at a time (no matrix: this is half the cost
                // of a guide's geometry), projected on the normal.
                // (The arm from the reacting body to the joint point is the same for every row.)
                let reacting = Self::reacting_body(pj).map(|(body, sign)| {
                    (body, sign, p - Vector2::new(q[3 * body], q[3 * body + 1]))
                });
                let normal = perp(u);
                for (k, c) in pj.rows.range().enumerate() {
                    let [w0, w1, w2] = match reacting {
                        Some((body, sign, d)) => {
                            let g = body_entries(&eval.jac, c, body);
                            let (fx, fy, mz) = (-g[0], -g[1], -g[2]);
                            [
                                sign * fx,
                                sign * fy,
                                sign * (mz - cross(d, Vector2::new(fx, fy))),
                            ]
                        }
                        None => [0.0; 3],
                    };
                    load0[k] = (c, normal.x * w0 + normal.y * w1);
                    load1[k] = (c, w2);
                }
            }
            // The journal; the spatial laws are never chosen for a planar scene.
            _ => {
                let w = Self::force_map(pj, eval);
                for (k, (wk, c)) in w.iter().zip(pj.rows.range()).enumerate() {
                    load0[k] = (c, wk[0]);
                    load1[k] = (c, wk[1]);
                }
            }
        }
    }

    /// A journal of a rotational joint whose rows are all point coincidences: its direction is
    /// ±σ on the bodies' rotation coordinates, and its load rows are the entries of φ_q on the
    /// reacting body's translations, which a coincidence row writes as the constant ±e (the unit
    /// vector of its axis) at every configuration.
    fn friction_geometry_is_fixed(&self, joint: JointId, law: &LoadLaw) -> bool {
        let pj = &self.joints[joint];
        pj.kind != JointKind::Prismatic
            && !matches!(law, LoadLaw::Guide { .. })
            && pj
                .rows
                .range()
                .all(|r| matches!(self.rows[r], Row::Coincident { .. }))
    }

    /// [`Model::joint_coordinate`] with the rotations the evaluation at `q` cached (bit for bit
    /// the same values): a prismatic joint's coordinate otherwise takes a sine and cosine a body.
    fn joint_coordinate_at(
        &self,
        joint: JointId,
        q: &[f64],
        v: &[f64],
        eval: &ConstraintEval,
    ) -> Option<(f64, f64)> {
        Self::coordinate_at(&self.joints[joint], q, v, eval)
    }

    fn joint_coordinates_at(
        &self,
        q: &[f64],
        v: &[f64],
        eval: &ConstraintEval,
        out: &mut [Option<(f64, f64)>],
    ) {
        // (Over the joints themselves: no look-up of each by its index.)
        for (joint, c) in self.joints.iter().zip(out.iter_mut()) {
            *c = Self::coordinate_at(joint, q, v, eval);
        }
    }

    fn inertia_and_gravity(
        &self,
        _q: &[f64],
        _v: &[f64],
        vdot: &[f64],
        gravity: &Vector3<f64>,
        out: &mut [f64],
    ) {
        let g = self.frame.to_plane(gravity);
        // By chunks of a body's three coordinates: no index checks in the loop.
        let (out, vdot) = (&mut out[..self.nv()], &vdot[..self.nv()]);
        for ((body, o), a) in self
            .bodies
            .iter()
            .zip(out.chunks_exact_mut(3))
            .zip(vdot.chunks_exact(3))
        {
            o[0] = body.mass * (g.x - a[0]);
            o[1] = body.mass * (g.y - a[1]);
            o[2] = -body.inertia * a[2];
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
        let (body, s) = self.attach(link, point);
        self.add_plane_force(body, s, self.frame.to_plane(f), q, out);
    }

    fn add_point_force_at(
        &self,
        link: Option<LinkId>,
        point: &Vector3<f64>,
        f: &Vector3<f64>,
        q: &[f64],
        eval: &ConstraintEval,
        out: &mut [f64],
    ) {
        let (body, s) = self.attach(link, point);
        let a = |b: usize| Self::rotation(b, q, eval);
        self.add_plane_force_with(body, s, self.frame.to_plane(f), a, q, out);
    }

    fn point_motion(
        &self,
        link: Option<LinkId>,
        point: &Vector3<f64>,
        q: &[f64],
        v: &[f64],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (body, s) = self.attach(link, point);
        let st = BodyState::of(body, q, v);
        let z = match body {
            Some(b) => {
                self.bodies[b].z
                    + self
                        .frame
                        .n
                        .dot(&(self.bodies[b].rot0 * (point - self.bodies[b].com_link)))
            }
            None => self.frame.n.dot(point),
        };
        (
            self.frame.to_world(&st.point(s)) + self.frame.n * z,
            self.frame.to_world(&st.point_velocity(s)),
        )
    }

    fn link_motions(&self, q: &[f64], v: &[f64], vdot: &[f64]) -> Vec<(LinkId, LinkMotion)> {
        let f = &self.frame;
        self.bodies
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let motion = LinkMotion {
                    com: f.to_world(&Vector2::new(q[3 * i], q[3 * i + 1])) + f.n * b.z,
                    velocity: f.to_world(&Vector2::new(v[3 * i], v[3 * i + 1])),
                    acceleration: f.to_world(&Vector2::new(vdot[3 * i], vdot[3 * i + 1])),
                    angular_velocity: f.n * v[3 * i + 2],
                    angular_acceleration: f.n * vdot[3 * i + 2],
                };
                (b.link, motion)
            })
            .collect()
    }

    fn speed_scales(&self, _q: &[f64], v: &[f64]) -> (f64, f64) {
        // Plane coordinates map to the world by a rotation: the speeds are those in the plane.
        v.chunks_exact(3).fold((0.0f64, 0.0f64), |(w, s), b| {
            (w.max(b[2].abs()), s.max(b[0].hypot(b[1])))
        })
    }

    /// The angular speed as it is; |ẋ| + |ẏ| for the speed, at least `hypot` (no square root).
    fn speed_bounds(&self, _q: &[f64], v: &[f64]) -> (f64, f64) {
        v.chunks_exact(3).fold((0.0f64, 0.0f64), |(w, s), b| {
            (w.max(b[2].abs()), s.max(b[0].abs() + b[1].abs()))
        })
    }

    fn out_of_model(&self, v: &Vector3<f64>) -> f64 {
        self.frame.n.dot(v)
    }

    /// The joints as 3 × 3 blocks when the model is a fully driven tree.
    fn tree_blocks(&self) -> Option<Vec<crate::constraints::TreeBlock>> {
        use crate::constraints::tree::{tree_blocks, JointPlace};
        let places: Vec<JointPlace> = self
            .joints
            .iter()
            .map(|j| JointPlace {
                parent: j.parent,
                child: j.child,
                rows: j.rows,
            })
            .collect();
        tree_blocks(
            &places,
            &self.drivers,
            !self.mimic_rows.is_empty(),
            self.bodies.len(),
            3,
        )
    }
}
