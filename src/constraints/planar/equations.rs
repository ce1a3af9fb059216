//! The planar joint equations, one row each, with their Jacobians and acceleration terms.
//!
//! Every row is written as a function of the two bodies it connects. [`Row::eval`] gives φ, the
//! row of φ_q, and the velocity-quadratic part of φ̈ (φ̈ at q̈ = 0, i.e. φ̇_q q̇), from which the
//! acceleration right-hand side is γ = −φ̇_q q̇ − φ_tt (paper eq. 4).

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

/// The value of a row at a configuration, with its Jacobian entries (column, value).
#[derive(Debug, Clone, Default)]
pub struct RowValue {
    /// φ, m or rad.
    pub phi: f64,
    /// Jacobian entries; the same column may appear twice (a body on both sides), they add.
    pub jac: Vec<(usize, f64)>,
    /// φ̇_q q̇: the part of φ̈ without q̈.
    pub bias: f64,
}

impl RowValue {
    fn add(&mut self, body: BodyRef, dr: Vector2<f64>, dphi: f64) {
        if let Some(b) = body {
            self.jac.push((3 * b, dr.x));
            self.jac.push((3 * b + 1, dr.y));
            self.jac.push((3 * b + 2, dphi));
        }
    }
}

impl Row {
    /// An angle equation (radians) rather than a length one (metres), for scale-free tolerances.
    pub fn is_angle(&self) -> bool {
        match self {
            Row::Angle { .. } => true,
            Row::Coincident { .. } | Row::Projection { .. } | Row::Constant(_) => false,
            Row::Sum(terms) => terms.first().is_some_and(|(_, r)| r.is_angle()),
        }
    }

    /// Evaluates the row; `trig` holds (cos φ, sin φ) of every body (see [`BodyState::cached`]).
    pub fn eval(&self, q: &[f64], qd: &[f64], trig: &[f64], out: &mut RowValue) {
        out.phi = 0.0;
        out.bias = 0.0;
        out.jac.clear();
        self.eval_into(q, qd, trig, 1.0, out);
    }

    fn eval_into(&self, q: &[f64], qd: &[f64], trig: &[f64], c: f64, out: &mut RowValue) {
        match *self {
            Row::Coincident { axis, i, si, j, sj } => {
                let (bi, bj) = (
                    BodyState::cached(i, q, qd, trig),
                    BodyState::cached(j, q, qd, trig),
                );
                let e = if axis == 0 {
                    Vector2::x()
                } else {
                    Vector2::y()
                };
                out.phi += c * e.dot(&(bj.point(sj) - bi.point(si)));
                out.add(j, e * c, c * e.dot(&bj.dpoint_dphi(sj)));
                out.add(i, -e * c, -c * e.dot(&bi.dpoint_dphi(si)));
                out.bias += c * e.dot(&(bj.point_accel_bias(sj) - bi.point_accel_bias(si)));
            }
            Row::Projection {
                i,
                si,
                w,
                j,
                sj,
                offset,
            } => {
                let (bi, bj) = (
                    BodyState::cached(i, q, qd, trig),
                    BodyState::cached(j, q, qd, trig),
                );
                let wv = bi.a * w;
                let wd = perp(wv) * bi.omega; // d/dt (A_i w)
                let d = bj.point(sj) - bi.point(si);
                let dd = bj.point_velocity(sj) - bi.point_velocity(si);
                out.phi += c * (wv.dot(&d) - offset);
                out.add(j, wv * c, c * wv.dot(&bj.dpoint_dphi(sj)));
                out.add(
                    i,
                    -wv * c,
                    c * (perp(wv).dot(&d) - wv.dot(&bi.dpoint_dphi(si))),
                );
                let dd_bias = bj.point_accel_bias(sj) - bi.point_accel_bias(si);
                let wdd_bias = -wv * (bi.omega * bi.omega);
                out.bias += c * (wdd_bias.dot(&d) + 2.0 * wd.dot(&dd) + wv.dot(&dd_bias));
            }
            Row::Angle {
                i,
                j,
                sigma,
                offset,
            } => {
                let (bi, bj) = (
                    BodyState::cached(i, q, qd, trig),
                    BodyState::cached(j, q, qd, trig),
                );
                out.phi += c * (sigma * (bj.phi - bi.phi) + offset);
                out.add(j, Vector2::zeros(), c * sigma);
                out.add(i, Vector2::zeros(), -c * sigma);
            }
            Row::Constant(value) => out.phi += c * value,
            Row::Sum(ref terms) => {
                for (k, row) in terms {
                    row.eval_into(q, qd, trig, c * k, out);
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
                let (bi, bj) = (BodyState::of(i, q, qd), BodyState::of(j, q, qd));
                (
                    offset + sigma * (bj.phi - bi.phi),
                    sigma * (bj.omega - bi.omega),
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
