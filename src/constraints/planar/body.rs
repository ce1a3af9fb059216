//! A moving body in the plane: coordinates (x, y, φ) of its centre of mass, and points on it.

use nalgebra::{Matrix2, Vector2};

/// Index of a moving body in the planar coordinate vector, or `None` for the ground.
pub type BodyRef = Option<usize>;

/// Rotation by φ.
pub fn rot(phi: f64) -> Matrix2<f64> {
    let (s, c) = phi.sin_cos();
    Matrix2::new(c, -s, s, c)
}

/// A quarter turn: `perp(v)` = n × v in the plane.
pub fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// 2-D cross product a × b (the n-component).
pub fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The pose and velocity of one body at a sample, read off q and q̇.
#[derive(Debug, Clone, Copy)]
pub struct BodyState {
    /// Centre of mass in plane coordinates (e1, e2), m.
    pub r: Vector2<f64>,
    /// Rotation from the URDF configuration about n, rad.
    pub phi: f64,
    /// Velocity of the centre of mass, m/s.
    pub rd: Vector2<f64>,
    /// Angular velocity about n, rad/s.
    pub omega: f64,
    /// The rotation matrix A(φ).
    pub a: Matrix2<f64>,
}

impl BodyState {
    /// The ground: at rest at the origin, unrotated.
    pub const GROUND: BodyState = BodyState {
        r: Vector2::new(0.0, 0.0),
        phi: 0.0,
        rd: Vector2::new(0.0, 0.0),
        omega: 0.0,
        a: Matrix2::new(1.0, 0.0, 0.0, 1.0),
    };

    /// Reads body `body` (the ground for `None`) off q and q̇.
    pub fn of(body: BodyRef, q: &[f64], qd: &[f64]) -> Self {
        match body {
            None => Self::GROUND,
            Some(b) => {
                let phi = q[3 * b + 2];
                BodyState {
                    r: Vector2::new(q[3 * b], q[3 * b + 1]),
                    phi,
                    rd: Vector2::new(qd[3 * b], qd[3 * b + 1]),
                    omega: qd[3 * b + 2],
                    a: rot(phi),
                }
            }
        }
    }

    /// Sets the state to body `b`'s at (q, q̇), recomputing A(φ) only when φ changed (bit for
    /// bit): the kinematics evaluate φ, φ_q and the bias at the same position in turn. (Inline:
    /// as a call it cost more than its copies.)
    #[inline(always)]
    pub fn update(&mut self, b: usize, q: &[f64], qd: &[f64]) {
        self.update_pose(b, q);
        self.rd = Vector2::new(qd[3 * b], qd[3 * b + 1]);
        self.omega = qd[3 * b + 2];
    }

    /// [`Self::update`] of the pose alone, leaving the velocities as they were: φ and φ_q do not
    /// read them, and the position solve evaluates those alone, several times a sample.
    #[inline(always)]
    pub fn update_pose(&mut self, b: usize, q: &[f64]) {
        let phi = q[3 * b + 2];
        if phi.to_bits() != self.phi.to_bits() {
            self.phi = phi;
            self.a = rot(phi);
        }
        self.r = Vector2::new(q[3 * b], q[3 * b + 1]);
    }

    /// The pose alone (velocities zero).
    pub fn at(body: BodyRef, q: &[f64]) -> Self {
        match body {
            None => Self::GROUND,
            Some(b) => {
                let phi = q[3 * b + 2];
                BodyState {
                    r: Vector2::new(q[3 * b], q[3 * b + 1]),
                    phi,
                    rd: Vector2::zeros(),
                    omega: 0.0,
                    a: rot(phi),
                }
            }
        }
    }

    /// World (plane) position of the body-fixed point `s` (relative to the centre of mass).
    pub fn point(&self, s: Vector2<f64>) -> Vector2<f64> {
        self.r + self.a * s
    }

    /// ∂p/∂φ = A·perp(s).
    pub fn dpoint_dphi(&self, s: Vector2<f64>) -> Vector2<f64> {
        perp(self.a * s)
    }

    /// Velocity of the body-fixed point `s`: ṙ + φ̇·perp(A s).
    pub fn point_velocity(&self, s: Vector2<f64>) -> Vector2<f64> {
        self.rd + self.dpoint_dphi(s) * self.omega
    }

    /// The part of the point's acceleration that does not depend on q̈: −A s φ̇².
    pub fn point_accel_bias(&self, s: Vector2<f64>) -> Vector2<f64> {
        -(self.a * s) * (self.omega * self.omega)
    }
}
