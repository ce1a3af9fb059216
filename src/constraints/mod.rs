//! Constraint models: the joint equations φ(q, t) = 0 in absolute coordinates (paper eqs. 1–4).
//!
//! A [`Model`] supplies, at a configuration, the constraint residual, its Jacobian φ_q, the
//! acceleration terms, the applied and inertia forces, and for every joint the maps from the
//! multipliers λ to the joint's reaction and friction loads. The kinematics and the friction
//! solvers see only these, never the coordinates: the planar model ([`planar`]) and a spatial one
//! implement the same trait.

pub mod jacobian;
pub mod planar;
pub mod spatial;

pub use jacobian::{ConstraintEval, Jacobian, SparseVec};

use crate::friction::LoadLaw;
use crate::model::{JointId, LinkId};
use nalgebra::Vector3;

/// Which rows of λ belong to a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowRange {
    pub start: usize,
    pub len: usize,
}

impl RowRange {
    pub fn end(&self) -> usize {
        self.start + self.len
    }
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.end()
    }
}

/// A row that prescribes a joint's position (a driver: φ(q, t) with explicit t).
#[derive(Debug, Clone, Copy)]
pub struct DriverRow {
    pub joint: JointId,
    pub row: usize,
}

/// The geometry of one joint's friction at a configuration: the generalized force of a unit
/// friction on the child along/about the axis (with its reaction on the parent), and the rows that
/// map λ to the joint's load vector y (whose meaning the law defines).
#[derive(Debug, Clone, Default)]
pub struct FrictionGeometry {
    pub dir: SparseVec,
    pub load: Vec<SparseVec>,
}

/// Motion of a link's centre of mass, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkMotion {
    pub com: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub acceleration: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
    pub angular_acceleration: Vector3<f64>,
}

/// A constraint model of a mechanism with its drivers. Positions q live in `nq` numbers; velocities,
/// accelerations and the rows of the dynamic equations in `nv` (they differ where orientations are
/// not vectors); the constraints have `m` rows, drivers included.
pub trait Model: std::fmt::Debug + Send + Sync {
    /// "planar" or "spatial", as in the report.
    fn name(&self) -> &'static str;
    fn nq(&self) -> usize;
    fn nv(&self) -> usize;
    fn m(&self) -> usize;
    /// The URDF configuration (all tree joints at 0).
    fn q0(&self) -> Vec<f64>;
    /// A characteristic length of the mechanism (for scale-free tolerances).
    fn length_scale(&self) -> f64;
    fn drivers(&self) -> &[DriverRow];
    /// The rows of a joint's own equations (not its driver).
    fn joint_rows(&self, joint: JointId) -> RowRange;
    /// Is constraint row `row` an angle (rad) rather than a length (m)?
    fn row_is_angle(&self, row: usize) -> bool;
    /// Is velocity coordinate `i` a rotation (rad/s), and so row `i` of the dynamics a moment?
    fn velocity_is_angular(&self, i: usize) -> bool;
    /// φ, φ_q and φ̇_q·v at (q, v); φ without the drivers' prescribed values.
    fn eval(&self, q: &[f64], v: &[f64], out: &mut ConstraintEval);
    /// q ← q ⊕ (scale·dv): a step along velocity coordinates.
    fn integrate(&self, q: &mut [f64], dv: &[f64], scale: f64);
    /// Position and rate of a revolute, continuous or prismatic joint.
    fn joint_coordinate(&self, joint: JointId, q: &[f64], v: &[f64]) -> Option<(f64, f64)>;
    /// The reaction of the parent on the child at the child's joint point, world frame, from the
    /// joint's multipliers: (force, moment).
    fn reaction(
        &self,
        joint: JointId,
        q: &[f64],
        eval: &ConstraintEval,
        lambda: &[f64],
    ) -> (Vector3<f64>, Vector3<f64>);
    /// The friction geometry of a joint for `law` (whose load vector it defines).
    fn friction_geometry(
        &self,
        joint: JointId,
        law: &LoadLaw,
        q: &[f64],
        eval: &ConstraintEval,
        out: &mut FrictionGeometry,
    );
    /// The friction geometry of a joint at (q, v), for joints whose friction direction depends on
    /// the motion: a spherical joint's friction torque opposes the relative angular velocity, so
    /// the spatial model needs `v` here. The default ignores `v` and calls
    /// [`Model::friction_geometry`]; callers that have the velocities should call this one.
    fn friction_geometry_at(
        &self,
        joint: JointId,
        law: &LoadLaw,
        q: &[f64],
        _v: &[f64],
        eval: &ConstraintEval,
        out: &mut FrictionGeometry,
    ) {
        self.friction_geometry(joint, law, q, eval, out)
    }
    /// Gravity and the inertia terms: out = Qᵉ(gravity) + Q* − M·v̇ (length nv).
    fn inertia_and_gravity(
        &self,
        q: &[f64],
        v: &[f64],
        vdot: &[f64],
        gravity: &Vector3<f64>,
        out: &mut [f64],
    );
    /// Adds the generalized force of a world force `f` at a point of a link (link frame; None = world).
    fn add_point_force(
        &self,
        link: Option<LinkId>,
        point: &Vector3<f64>,
        f: &Vector3<f64>,
        q: &[f64],
        out: &mut [f64],
    );
    /// World position and velocity of a point of a link (link frame; None = world).
    fn point_motion(
        &self,
        link: Option<LinkId>,
        point: &Vector3<f64>,
        q: &[f64],
        v: &[f64],
    ) -> (Vector3<f64>, Vector3<f64>);
    /// Motion of every moving link's centre of mass: (link, motion).
    fn link_motions(&self, q: &[f64], v: &[f64], vdot: &[f64]) -> Vec<(LinkId, LinkMotion)>;
    /// The largest angular speed and the largest centre-of-mass speed of the moving links at
    /// (q, v). The default goes through [`Model::link_motions`]; a model can say it without
    /// allocating, as the hot loop asks it at every sample.
    fn speed_scales(&self, q: &[f64], v: &[f64]) -> (f64, f64) {
        let zero = vec![0.0; v.len()];
        self.link_motions(q, v, &zero)
            .iter()
            .fold((0.0f64, 0.0f64), |(w, s), (_, m)| {
                (w.max(m.angular_velocity.norm()), s.max(m.velocity.norm()))
            })
    }
    /// Components of a world vector the model cannot represent (out of the plane), for warnings.
    fn out_of_model(&self, v: &Vector3<f64>) -> f64;
}
