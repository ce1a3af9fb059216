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

    /// Writes c × the row's φ_q entries at `out[*at..]`, advancing `at`.
    pub fn jacobian_into(&self, states: &[BodyState], c: f64, out: &mut [f64], at: &mut usize) {
        let mut put = |b: BodyRef, dr: Vector2<f64>, dphi: f64| {
            if b.is_some() {
                out[*at..*at + 3].copy_from_slice(&[dr.x, dr.y, dphi]);
                *at += 3;
            }
        };
        match *self {
            Row::Coincident { axis, i, si, j, sj } => {
                let (bi, bj) = (state(states, i), state(states, j));
                let e = if axis == 0 {
                    Vector2::x()
                } else {
                    Vector2::y()
                };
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
            Row::Constant(_) => {}
            Row::Sum(ref terms) => {
                for (k, row) in terms {
                    row.jacobian_into(states, c * k, out, at);
                }
            }
        }
    }

    /// Adds c × the row's φ̇_q q̇ to `acc`.
    pub fn bias_into(&self, states: &[BodyState], c: f64, acc: &mut f64) {
        match *self {
            Row::Coincident { axis, i, si, j, sj } => {
                let (bi, bj) = (state(states, i), state(states, j));
                let e = if axis == 0 {
                    Vector2::x()
                } else {
                    Vector2::y()
                };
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
            Row::Angle { .. } | Row::Constant(_) => {}
            Row::Sum(ref terms) => {
                for (k, row) in terms {
                    row.bias_into(states, c * k, acc);
                }
            }
        }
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
