//! A body's pose and velocity read off (q, v), and the accumulation of one row's Jacobian.

use crate::constraints::Jacobian;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// The unit quaternion stored at `q[0..4]` as (w, x, y, z), normalised (a finite-difference probe
/// may hand in a slightly unnormalised one).
pub fn quat_from_slice(q: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// The pose and velocity of one body (or of the ground) at a sample, world frame.
#[derive(Debug, Clone, Copy)]
pub struct BodyFrame {
    /// The moving body, `None` for the ground.
    pub body: Option<usize>,
    /// Centre of mass (the ground: the world origin).
    pub r: Vector3<f64>,
    /// Rotation from body axes to world axes.
    pub rot: Matrix3<f64>,
    /// Velocity of the centre of mass.
    pub rd: Vector3<f64>,
    /// Angular velocity, world axes (R ω′).
    pub w: Vector3<f64>,
    /// Angular velocity ω′, body axes.
    pub wb: Vector3<f64>,
    /// Orientation (the rotation `rot`).
    pub quat: UnitQuaternion<f64>,
}

impl BodyFrame {
    /// The ground: fixed at the world origin with world axes.
    pub const GROUND: BodyFrame = BodyFrame {
        body: None,
        r: Vector3::new(0.0, 0.0, 0.0),
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        rd: Vector3::new(0.0, 0.0, 0.0),
        w: Vector3::new(0.0, 0.0, 0.0),
        wb: Vector3::new(0.0, 0.0, 0.0),
        quat: UnitQuaternion::new_unchecked(Quaternion::new(1.0, 0.0, 0.0, 0.0)),
    };

    /// The state of `body` at (q, v); `v` may be empty for the pose alone.
    pub fn of(body: Option<usize>, q: &[f64], v: &[f64]) -> Self {
        let Some(b) = body else { return Self::GROUND };
        let quat = quat_from_slice(&q[7 * b + 3..7 * b + 7]);
        let rot = quat.to_rotation_matrix().into_inner();
        let r = Vector3::new(q[7 * b], q[7 * b + 1], q[7 * b + 2]);
        let (rd, wb) = if v.is_empty() {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (
                Vector3::new(v[6 * b], v[6 * b + 1], v[6 * b + 2]),
                Vector3::new(v[6 * b + 3], v[6 * b + 4], v[6 * b + 5]),
            )
        };
        BodyFrame {
            body,
            r,
            rot,
            rd,
            w: rot * wb,
            wb,
            quat,
        }
    }

    /// World position of the body-fixed point `s` (relative to the centre of mass).
    pub fn point(&self, s: &Vector3<f64>) -> Vector3<f64> {
        self.r + self.rot * s
    }

    /// World velocity of the body-fixed point `s`.
    pub fn point_velocity(&self, s: &Vector3<f64>) -> Vector3<f64> {
        self.rd + self.w.cross(&(self.rot * s))
    }

    /// The part of the point's acceleration without accelerations: ω × (ω × R s).
    pub fn point_accel_bias(&self, s: &Vector3<f64>) -> Vector3<f64> {
        self.w.cross(&self.w.cross(&(self.rot * s)))
    }

    /// A body-fixed vector in world axes, its rate ω × x and its acceleration bias ω × (ω × x).
    pub fn vector(&self, x: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let xw = self.rot * x;
        let xd = self.w.cross(&xw);
        (xw, xd, self.w.cross(&xd))
    }
}

/// The Jacobian entries of one row, per body: 6 numbers (δr, δπ′) for up to four bodies (a mimic
/// row couples two joints).
#[derive(Debug, Clone, Copy, Default)]
pub struct RowAcc {
    entries: [(usize, [f64; 6]); 4],
    n: usize,
}

impl RowAcc {
    fn slot(&mut self, body: usize) -> &mut [f64; 6] {
        let k = match self.entries[..self.n].iter().position(|e| e.0 == body) {
            Some(k) => k,
            None => {
                assert!(self.n < 4, "a spatial row couples at most four bodies");
                self.entries[self.n] = (body, [0.0; 6]);
                self.n += 1;
                self.n - 1
            }
        };
        &mut self.entries[k].1
    }

    /// Adds c·∂f/∂(δr, δπ′) for f depending on the world point P = r + R s through ∂f/∂P = g:
    /// δP = δr + R(δπ′ × s), so the δr part is g and the δπ′ part s × (Rᵀ g).
    pub fn point(&mut self, f: &BodyFrame, s: &Vector3<f64>, g: &Vector3<f64>, c: f64) {
        let Some(b) = f.body else { return };
        let m = s.cross(&(f.rot.transpose() * g));
        let e = self.slot(b);
        for k in 0..3 {
            e[k] += c * g[k];
            e[3 + k] += c * m[k];
        }
    }

    /// Adds c·∂f/∂δπ′ for f depending on the world vector w = R x̂ through ∂f/∂w = g:
    /// δw = R(δπ′ × x̂), so the δπ′ part is x̂ × (Rᵀ g).
    pub fn vector(&mut self, f: &BodyFrame, x: &Vector3<f64>, g: &Vector3<f64>, c: f64) {
        let Some(b) = f.body else { return };
        let m = x.cross(&(f.rot.transpose() * g));
        let e = self.slot(b);
        for k in 0..3 {
            e[3 + k] += c * m[k];
        }
    }

    /// Adds c·(a world moment direction g) to the δπ′ part: ∂f/∂δπ = g in world axes.
    pub fn rotation(&mut self, f: &BodyFrame, g: &Vector3<f64>, c: f64) {
        let Some(b) = f.body else { return };
        let m = f.rot.transpose() * g;
        let e = self.slot(b);
        for k in 0..3 {
            e[3 + k] += c * m[k];
        }
    }

    /// Adds c·g to the δπ′ part: ∂f/∂δπ′ = g in body axes.
    pub fn body_rotation(&mut self, f: &BodyFrame, g: &Vector3<f64>, c: f64) {
        let Some(b) = f.body else { return };
        let e = self.slot(b);
        for k in 0..3 {
            e[3 + k] += c * g[k];
        }
    }

    /// Makes sure `body` has its six entries (so that the row's pattern does not change).
    pub fn touch(&mut self, f: &BodyFrame) {
        if let Some(b) = f.body {
            self.slot(b);
        }
    }

    /// Writes the entries as one row of `jac` (not ending it).
    pub fn push_into(&self, jac: &mut Jacobian) {
        for (b, e) in &self.entries[..self.n] {
            for (k, v) in e.iter().enumerate() {
                jac.push(6 * b + k, *v);
            }
        }
    }

    /// Writes the entries into a sparse vector.
    pub fn push_sparse(&self, out: &mut Vec<(usize, f64)>) {
        for (b, e) in &self.entries[..self.n] {
            for (k, v) in e.iter().enumerate() {
                out.push((6 * b + k, *v));
            }
        }
    }
}
