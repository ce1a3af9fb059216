//! The planar joint equations, one row each, with their Jacobians and acceleration terms.
//!
//! Every row is written as a function of the two bodies it connects. A row gives φ
//! ([`Row::value_into`]), its row of φ_q ([`Row::jacobian_into`]), and the velocity-quadratic part
//! of φ̈ (φ̈ at q̈ = 0, i.e. φ̇_q q̇, [`Row::bias_into`]), from which the acceleration right-hand
//! side is γ = −φ̇_q q̇ − φ_tt (paper eq. 4).

use super::body::{perp, BodyRef, BodyState};
use nalgebra::Vector2;

/// One scalar constraint equation.
#[derive(Debug, Clone)]
pub enum Row {
    /// One component (`axis` 0 = x, 1 = y) of p_j − p_i = 0: the points coincide.
    Coincident {
        /// Axis of the component: 0 = x, 1 = y (plane coordinates).
        axis: usize,
        /// Body i (`None`: the ground).
        i: BodyRef,
        /// Point on body i, body-fixed, relative to its centre of mass.
        si: Vector2<f64>,
        /// Body j.
        j: BodyRef,
        /// Point on body j, body-fixed.
        sj: Vector2<f64>,
    },
    /// (A_i w)ᵀ (p_j − p_i) − offset: the distance of p_j from p_i along a direction w fixed on body i.
    Projection {
        /// Body i, which carries the direction.
        i: BodyRef,
        /// Point on body i, body-fixed.
        si: Vector2<f64>,
        /// Unit direction, body-fixed in body i.
        w: Vector2<f64>,
        /// Body j.
        j: BodyRef,
        /// Point on body j, body-fixed.
        sj: Vector2<f64>,
        /// Subtracted from the projection, m.
        offset: f64,
    },
    /// σ·(φ_j − φ_i) + offset: a relative rotation.
    Angle {
        /// Body i.
        i: BodyRef,
        /// Body j.
        j: BodyRef,
        /// ±1: the joint axis · n.
        sigma: f64,
        /// Added, rad.
        offset: f64,
    },
    /// Σ cₖ·(row k): a linear combination (mimic: q_f − m·q_l − off).
    Sum(Vec<(f64, Row)>),
    /// A constant term (the offset of a mimic row).
    Constant(f64),
}

/// The unit vector of a coincidence row's axis: x for 0, y otherwise.
fn axis_unit(axis: usize) -> Vector2<f64> {
    if axis == 0 {
        Vector2::x()
    } else {
        Vector2::y()
    }
}

/// The state of body `b` among the per-body states of one evaluation (the ground for `None`).
fn state(states: &[BodyState], b: BodyRef) -> &BodyState {
    match b {
        None => &BodyState::GROUND,
        Some(b) => &states[b],
    }
}

/// The evaluation behind [`crate::constraints::Model::eval_parts`]: each part of a row (φ, its
/// φ_q entries, its bias) on its own, from body states computed once per evaluation, the φ_q
/// entries written in place into a pattern that is the same at every configuration (no vector
/// is built per row). The kinematics evaluate only what they need: φ for a convergence check,
/// φ_q before a factorisation, the bias once the velocities are known.
impl Row {
    /// An angle equation (radians) rather than a length one (metres), for scale-free tolerances.
    pub fn is_angle(&self) -> bool {
        match self {
            Row::Angle { .. } => true,
            Row::Coincident { .. } | Row::Projection { .. } | Row::Constant(_) => false,
            Row::Sum(terms) => terms.first().is_some_and(|(_, r)| r.is_angle()),
        }
    }

    /// The number of columns [`Self::columns_into`] writes: three a body.
    pub fn column_count(&self) -> usize {
        let body = |b: &BodyRef| if b.is_some() { 3 } else { 0 };
        match self {
            Row::Coincident { i, j, .. }
            | Row::Projection { i, j, .. }
            | Row::Angle { i, j, .. } => body(j) + body(i),
            Row::Constant(_) => 0,
            Row::Sum(terms) => terms.iter().map(|(_, row)| row.column_count()).sum(),
        }
    }

    /// The columns of the row's φ_q entries, in the order [`Self::jacobian_into`] writes them.
    pub fn columns_into(&self, out: &mut Vec<usize>) {
        let mut body = |b: BodyRef| {
            if let Some(b) = b {
                out.extend([3 * b, 3 * b + 1, 3 * b + 2]);
            }
        };
        match self {
            Row::Coincident { i, j, .. }
            | Row::Projection { i, j, .. }
            | Row::Angle { i, j, .. } => {
                body(*j);
                body(*i);
            }
            Row::Constant(_) => {}
            Row::Sum(terms) => {
                for (_, row) in terms {
                    row.columns_into(out);
                }
            }
        }
    }

    /// Adds c·φ of the row to `acc`. Inlined into the evaluation's loop over the rows (a
    /// sum of rows, rare, goes through a call): φ alone is what a chord step asks for.
    #[inline]
    pub fn value_into(&self, states: &[BodyState], c: f64, acc: &mut f64) {
        match self {
            Row::Sum(terms) => Self::sum_value_into(terms, states, c, acc),
            _ => *acc += c * self.term_value(states),
        }
    }

    #[inline(never)]
    fn sum_value_into(terms: &[(f64, Row)], states: &[BodyState], c: f64, acc: &mut f64) {
        for (k, row) in terms {
            row.value_into(states, c * k, acc);
        }
    }

    /// φ of a row that is not a sum (0 for a sum).
    #[inline(always)]
    fn term_value(&self, states: &[BodyState]) -> f64 {
        match *self {
            Row::Coincident { axis, i, si, j, sj } => {
                let (bi, bj) = (state(states, i), state(states, j));
                (bj.point(sj) - bi.point(si))[axis]
            }
            Row::Projection {
                i,
                si,
                w,
                j,
                sj,
                offset,
            } => {
                let (bi, bj) = (state(states, i), state(states, j));
                let d = bj.point(sj) - bi.point(si);
                (bi.a * w).dot(&d) - offset
            }
            Row::Angle {
                i,
                j,
                sigma,
                offset,
            } => {
                let (bi, bj) = (state(states, i), state(states, j));
                sigma * (bj.phi - bi.phi) + offset
            }
            Row::Constant(value) => value,
            Row::Sum(_) => 0.0,
        }
    }

    /// Writes c × the row's φ_q entries at `out[*at..]`, advancing `at`. Inlined into the
    /// evaluation's loop over the rows (a sum of rows, rare, goes through a call): as a call, the
    /// saving and restoring of registers cost as much as a projection's or an angle's entries.
    #[inline(always)]
    pub fn jacobian_into(&self, states: &[BodyState], c: f64, out: &mut [f64], at: &mut usize) {
        match self {
            Row::Sum(terms) => Self::sum_jacobian_into(terms, states, c, out, at),
            _ => self.term_jacobian_into(states, c, out, at),
        }
    }

    #[inline(never)]
    fn sum_jacobian_into(
        terms: &[(f64, Row)],
        states: &[BodyState],
        c: f64,
        out: &mut [f64],
        at: &mut usize,
    ) {
        for (k, row) in terms {
            row.jacobian_into(states, c * k, out, at);
        }
    }

    /// The φ_q entries of a row that is not a sum (none for a sum).
    #[inline(always)]
    fn term_jacobian_into(&self, states: &[BodyState], c: f64, out: &mut [f64], at: &mut usize) {
        let mut put = |b: BodyRef, dr: Vector2<f64>, dphi: f64| {
            if b.is_some() {
                out[*at..*at + 3].copy_from_slice(&[dr.x, dr.y, dphi]);
                *at += 3;
            }
        };
        match *self {
            Row::Coincident { axis, i, si, j, sj } => {
                let (bi, bj) = (state(states, i), state(states, j));
                let e = axis_unit(axis);
                put(j, e * c, c * e.dot(&bj.dpoint_dphi(sj)));
                put(i, -e * c, -c * e.dot(&bi.dpoint_dphi(si)));
            }
            Row::Projection {
                i, si, w, j, sj, ..
            } => {
                let (bi, bj) = (state(states, i), state(states, j));
                let wv = bi.a * w;
                let d = bj.point(sj) - bi.point(si);
                put(j, wv * c, c * wv.dot(&bj.dpoint_dphi(sj)));
                put(
                    i,
                    -wv * c,
                    c * (perp(wv).dot(&d) - wv.dot(&bi.dpoint_dphi(si))),
                );
            }
            Row::Angle { i, j, sigma, .. } => {
                put(j, Vector2::zeros(), c * sigma);
                put(i, Vector2::zeros(), -c * sigma);
            }
            Row::Constant(_) | Row::Sum(_) => {}
        }
    }

    /// Adds c × the row's φ̇_q q̇ to `acc`, inlined as [`Self::jacobian_into`] is.
    #[inline(always)]
    pub fn bias_into(&self, states: &[BodyState], c: f64, acc: &mut f64) {
        match self {
            Row::Sum(terms) => Self::sum_bias_into(terms, states, c, acc),
            _ => self.term_bias_into(states, c, acc),
        }
    }

    #[inline(never)]
    fn sum_bias_into(terms: &[(f64, Row)], states: &[BodyState], c: f64, acc: &mut f64) {
        for (k, row) in terms {
            row.bias_into(states, c * k, acc);
        }
    }

    /// φ̇_q q̇ of a row that is not a sum, times c, added to `acc` (nothing for a sum).
    #[inline(always)]
    fn term_bias_into(&self, states: &[BodyState], c: f64, acc: &mut f64) {
        match *self {
            Row::Coincident { axis, i, si, j, sj } => {
                let (bi, bj) = (state(states, i), state(states, j));
                let e = axis_unit(axis);
                *acc += c * e.dot(&(bj.point_accel_bias(sj) - bi.point_accel_bias(si)));
            }
            Row::Projection {
                i, si, w, j, sj, ..
            } => {
                let (bi, bj) = (state(states, i), state(states, j));
                let wv = bi.a * w;
                let wd = perp(wv) * bi.omega;
                let d = bj.point(sj) - bi.point(si);
                let dd = bj.point_velocity(sj) - bi.point_velocity(si);
                let dd_bias = bj.point_accel_bias(sj) - bi.point_accel_bias(si);
                let wdd_bias = -wv * (bi.omega * bi.omega);
                *acc += c * (wdd_bias.dot(&d) + 2.0 * wd.dot(&dd) + wv.dot(&dd_bias));
            }
            Row::Angle { .. } | Row::Constant(_) | Row::Sum(_) => {}
        }
    }
}

/// How an evaluation walks the rows: a pin's two rows (the x and y components of one point
/// coincidence, as revolute and fixed joints write them) together, the others one at a time.
///
/// The two rows of a pin share their bodies, their points and every product on the way (the
/// points A s, their derivatives perp(A s), their acceleration terms), and are two thirds of a
/// linkage's rows: evaluated together they cost about half, and each row's arithmetic is the same
/// as on its own, so that the values are the same bit for bit. The plan is fixed by the rows
/// ([`RowBlock::plan`]) and made once with the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowBlock {
    /// Rows r (x) and r + 1 (y): `Row::Coincident` with axes 0 and 1 and the same bodies and points.
    Pin(usize),
    /// Row r on its own.
    Single(usize),
}

impl RowBlock {
    /// The plan of `rows`: every row once, in order, pins paired.
    pub fn plan(rows: &[Row]) -> Vec<RowBlock> {
        let mut plan = Vec::with_capacity(rows.len());
        let mut r = 0;
        while r < rows.len() {
            if rows
                .get(r + 1)
                .is_some_and(|next| Self::is_pin(&rows[r], next))
            {
                plan.push(RowBlock::Pin(r));
                r += 2;
            } else {
                plan.push(RowBlock::Single(r));
                r += 1;
            }
        }
        plan
    }

    /// Whether `x` and `y` are the x and y rows of one point coincidence.
    fn is_pin(x: &Row, y: &Row) -> bool {
        match (x, y) {
            (
                Row::Coincident {
                    axis: 0,
                    i,
                    si,
                    j,
                    sj,
                },
                Row::Coincident {
                    axis: 1,
                    i: i2,
                    si: si2,
                    j: j2,
                    sj: sj2,
                },
            ) => i == i2 && j == j2 && si == si2 && sj == sj2,
            _ => false,
        }
    }

    /// The rows of the block.
    pub fn range(&self) -> std::ops::Range<usize> {
        match *self {
            RowBlock::Pin(r) => r..r + 2,
            RowBlock::Single(r) => r..r + 1,
        }
    }

    /// The number of rows of a plan (one past its last row).
    pub fn rows(plan: &[RowBlock]) -> usize {
        plan.last().map_or(0, |b| b.range().end)
    }
}

/// The two rows of a pin ([`RowBlock::Pin`]): body i with its point si, body j with sj.
#[derive(Debug, Clone, Copy)]
pub struct Pin<'a> {
    /// Body i's state (the ground's for `None`).
    bi: &'a BodyState,
    /// Body j's state.
    bj: &'a BodyState,
    si: Vector2<f64>,
    sj: Vector2<f64>,
    i: BodyRef,
    j: BodyRef,
}

impl<'a> Pin<'a> {
    /// The pin of `row` (a `Row::Coincident`; its axis is ignored) over `states`.
    #[inline(always)]
    pub fn of(row: &Row, states: &'a [BodyState]) -> Option<Self> {
        match *row {
            Row::Coincident { i, si, j, sj, .. } => Some(Pin {
                bi: state(states, i),
                bj: state(states, j),
                si,
                sj,
                i,
                j,
            }),
            _ => None,
        }
    }

    /// φ of the x and y rows, as [`Row::value_into`] gives them one at a time.
    #[inline(always)]
    pub fn values(&self) -> [f64; 2] {
        let d = self.bj.point(self.sj) - self.bi.point(self.si);
        let (mut x, mut y) = (0.0, 0.0);
        x += 1.0 * d[0];
        y += 1.0 * d[1];
        [x, y]
    }

    /// Writes the φ_q entries of the x row, then of the y row, at `out[*at..]` as
    /// [`Row::jacobian_into`] writes them one row at a time, advancing `at`.
    #[inline(always)]
    pub fn jacobian_into(&self, out: &mut [f64], at: &mut usize) {
        let (dj, di) = (self.bj.dpoint_dphi(self.sj), self.bi.dpoint_dphi(self.si));
        self.jacobian_from(dj, di, out, at);
    }

    /// The entries of [`Self::jacobian_into`] from ∂(r + A s)/∂φ of body j's and body i's point.
    #[inline(always)]
    fn jacobian_from(&self, dj: Vector2<f64>, di: Vector2<f64>, out: &mut [f64], at: &mut usize) {
        let c = 1.0;
        for e in [Vector2::x(), Vector2::y()] {
            let mut put = |b: BodyRef, dr: Vector2<f64>, dphi: f64| {
                if b.is_some() {
                    out[*at..*at + 3].copy_from_slice(&[dr.x, dr.y, dphi]);
                    *at += 3;
                }
            };
            put(self.j, e * c, c * e.dot(&dj));
            put(self.i, -e * c, -c * e.dot(&di));
        }
    }

    /// [`Self::values`] into `phi` and [`Self::jacobian_into`] together, from one product A·s a
    /// body (the same products as the two compute apart, so the same values bit for bit): a
    /// chord step that expects to converge asks for φ and φ_q at once.
    #[inline(always)]
    pub fn values_and_jacobian_into(&self, phi: &mut [f64], out: &mut [f64], at: &mut usize) {
        let (asj, asi) = (self.bj.a * self.sj, self.bi.a * self.si);
        let d = (self.bj.r + asj) - (self.bi.r + asi);
        let (mut x, mut y) = (0.0, 0.0);
        x += 1.0 * d[0];
        y += 1.0 * d[1];
        phi[..2].copy_from_slice(&[x, y]);
        self.jacobian_from(perp(asj), perp(asi), out, at);
    }

    /// φ̇_q q̇ of the x and y rows, as [`Row::bias_into`] gives them one at a time.
    #[inline(always)]
    pub fn biases(&self) -> [f64; 2] {
        let dd = self.bj.point_accel_bias(self.sj) - self.bi.point_accel_bias(self.si);
        let (mut x, mut y) = (0.0, 0.0);
        x += 1.0 * Vector2::x().dot(&dd);
        y += 1.0 * Vector2::y().dot(&dd);
        [x, y]
    }
}

/// The free coordinate of a revolute or prismatic joint, as a row (value = joint position).
pub fn coordinate_row(coord: &Coordinate) -> Row {
    match *coord {
        Coordinate::Angle {
            i,
            j,
            sigma,
            offset,
        } => Row::Angle {
            i,
            j,
            sigma,
            offset,
        },
        Coordinate::Slide {
            i,
            si,
            u,
            j,
            sj,
            offset,
        } => Row::Projection {
            i,
            si,
            w: u,
            j,
            sj,
            offset: -offset,
        },
    }
}

/// A joint's position as a function of q.
#[derive(Debug, Clone, Copy)]
pub enum Coordinate {
    /// θ = offset + σ(φ_j − φ_i).
    Angle {
        /// Parent-side body.
        i: BodyRef,
        /// Child-side body.
        j: BodyRef,
        /// ±1: the joint axis · n.
        sigma: f64,
        /// The joint angle where φ_i = φ_j = 0 (the URDF configuration), rad.
        offset: f64,
    },
    /// d = offset + (A_i u)ᵀ(p_j − p_i).
    Slide {
        /// Parent-side body, which carries the axis.
        i: BodyRef,
        /// Joint origin on the parent side, body-fixed.
        si: Vector2<f64>,
        /// Unit axis, body-fixed in body i.
        u: Vector2<f64>,
        /// Child-side body.
        j: BodyRef,
        /// Joint origin on the child side, body-fixed.
        sj: Vector2<f64>,
        /// Added to the projection, m.
        offset: f64,
    },
}

impl Coordinate {
    /// Position and velocity of the joint at (q, q̇).
    pub fn value(&self, q: &[f64], qd: &[f64]) -> (f64, f64) {
        match *self {
            Coordinate::Angle {
                i,
                j,
                sigma,
                offset,
            } => {
                // The angles and rates alone (no rotation matrices: the hot loop asks this for
                // every joint at every sample).
                let angle = |b: BodyRef, x: &[f64]| b.map_or(0.0, |b| x[3 * b + 2]);
                (
                    offset + sigma * (angle(j, q) - angle(i, q)),
                    sigma * (angle(j, qd) - angle(i, qd)),
                )
            }
            Coordinate::Slide {
                i,
                si,
                u,
                j,
                sj,
                offset,
            } => {
                let (bi, bj) = (BodyState::of(i, q, qd), BodyState::of(j, q, qd));
                let uv = bi.a * u;
                let d = bj.point(sj) - bi.point(si);
                let dd = bj.point_velocity(sj) - bi.point_velocity(si);
                (
                    offset + uv.dot(&d),
                    uv.dot(&dd) + perp(uv).dot(&d) * bi.omega,
                )
            }
        }
    }
}
