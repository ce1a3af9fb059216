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
pub mod tree;

pub use jacobian::{ConstraintEval, Jacobian, SparseVec};

use crate::friction::LoadLaw;
use crate::model::{JointId, LinkId};
use nalgebra::Vector3;

/// Which rows of λ belong to a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowRange {
    /// First row.
    pub start: usize,
    /// Number of rows.
    pub len: usize,
}

impl RowRange {
    /// One past the last row.
    pub fn end(&self) -> usize {
        self.start + self.len
    }
    /// The rows as a range, for slicing λ.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.end()
    }
}

/// A row that prescribes a joint's position (a driver: φ(q, t) with explicit t).
#[derive(Debug, Clone, Copy)]
pub struct DriverRow {
    /// The driven joint.
    pub joint: JointId,
    /// Its row in φ and λ; the drive effort is `−λ[row]`.
    pub row: usize,
}

/// One joint of a tree-structured model ([`Model::tree_blocks`]): its rows, square against the
/// velocity coordinates of its child body, and the coordinates of its parent body. Ordered parents
/// before children, the blocks make φ_q block lower triangular (each joint's rows touch only its
/// child and its parent), so that φ_q and φ_qᵀ solve by a forward and a backward pass over the
/// tree ([`crate::linalg::TreeLu`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TreeBlock {
    /// The mechanism joint.
    pub joint: JointId,
    /// Its constraint rows: its own equations, then its driver; as many as `child` has coordinates.
    pub rows: Vec<usize>,
    /// Velocity coordinates of the child body.
    pub child: std::ops::Range<usize>,
    /// Velocity coordinates of the parent body (`None` for the ground).
    pub parent: Option<std::ops::Range<usize>>,
}

/// The geometry of one joint's friction at a configuration: the generalized force of a unit
/// friction on the child along/about the axis (with its reaction on the parent), and the rows that
/// map λ to the joint's load vector y (whose meaning the law defines).
#[derive(Debug, Clone, Default)]
pub struct FrictionGeometry {
    /// The generalized force (length nv) of a unit friction torque/force on the child
    /// about/along the joint axis, with the opposite one on the parent.
    pub dir: SparseVec,
    /// yᵢ = `load[i]`·λ: the joint's load vector as the [`LoadLaw`] defines it (e.g. the
    /// in-plane reaction components of a journal).
    pub load: Vec<SparseVec>,
}

/// Motion of a link's centre of mass, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkMotion {
    /// Centre of mass, m.
    pub com: Vector3<f64>,
    /// Velocity of the centre of mass, m/s.
    pub velocity: Vector3<f64>,
    /// Acceleration of the centre of mass, m/s².
    pub acceleration: Vector3<f64>,
    /// Angular velocity, rad/s, world axes.
    pub angular_velocity: Vector3<f64>,
    /// Angular acceleration, rad/s², world axes.
    pub angular_acceleration: Vector3<f64>,
}

/// Which of the constraint terms an evaluation must bring up to date ([`Model::eval_parts`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EvalParts {
    /// φ.
    pub phi: bool,
    /// φ_q.
    pub jacobian: bool,
    /// φ̇_q·v.
    pub bias: bool,
}

impl EvalParts {
    /// Everything, as [`Model::eval`].
    pub const ALL: Self = Self {
        phi: true,
        jacobian: true,
        bias: true,
    };
    /// φ alone: a convergence check or a line-search trial.
    pub const PHI: Self = Self {
        phi: true,
        jacobian: false,
        bias: false,
    };
    /// φ_q alone: before a factorisation at a configuration whose φ is known.
    pub const JACOBIAN: Self = Self {
        phi: false,
        jacobian: true,
        bias: false,
    };
    /// φ̇_q·v alone: the acceleration terms, once the velocities at a solved position are known.
    pub const BIAS: Self = Self {
        phi: false,
        jacobian: false,
        bias: true,
    };
}

/// A constraint model of a mechanism with its drivers. Positions q live in `nq` numbers; velocities,
/// accelerations and the rows of the dynamic equations in `nv` (they differ where orientations are
/// not vectors); the constraints have `m` rows, drivers included.
pub trait Model: std::fmt::Debug + Send + Sync {
    /// "planar" or "spatial", as in the report.
    fn name(&self) -> &'static str;
    /// Number of position coordinates: 3 per body (planar); 7 per body, position and unit
    /// quaternion, plus a branch hint per revolute or continuous joint (spatial).
    fn nq(&self) -> usize;
    /// Number of velocity coordinates (3 per body planar; 6 spatial: velocity and body angular
    /// velocity).
    fn nv(&self) -> usize;
    /// Number of constraint rows, drivers included.
    fn m(&self) -> usize;
    /// The URDF configuration (all tree joints at 0).
    fn q0(&self) -> Vec<f64>;
    /// A characteristic length of the mechanism (for scale-free tolerances).
    fn length_scale(&self) -> f64;
    /// The driver rows, one per driven joint, in the schedule's order.
    fn drivers(&self) -> &[DriverRow];
    /// The rows of a joint's own equations (not its driver).
    fn joint_rows(&self, joint: JointId) -> RowRange;
    /// Is constraint row `row` an angle (rad) rather than a length (m)?
    fn row_is_angle(&self, row: usize) -> bool;
    /// Is velocity coordinate `i` a rotation (rad/s), and so row `i` of the dynamics a moment?
    fn velocity_is_angular(&self, i: usize) -> bool;
    /// φ, φ_q and φ̇_q·v at (q, v); φ without the drivers' prescribed values.
    fn eval(&self, q: &[f64], v: &[f64], out: &mut ConstraintEval);
    /// Like [`Model::eval`], but only `parts` must be brought up to date; the others may keep
    /// their earlier values. The kinematics ask for no more than they use (φ alone in a
    /// convergence check, the bias alone at a solved position), which is most of their cost on a
    /// small mechanism. The default evaluates everything.
    fn eval_parts(&self, q: &[f64], v: &[f64], parts: EvalParts, out: &mut ConstraintEval) {
        let _ = parts;
        self.eval(q, v, out)
    }
    /// q ← q ⊕ (scale·dv): a step along velocity coordinates.
    fn integrate(&self, q: &mut [f64], dv: &[f64], scale: f64);
    /// Whether positions are a vector space, the velocities their derivatives and
    /// [`Model::integrate`] plain addition (planar coordinates; not quaternions), so that
    /// differences of positions are velocity-space vectors. False by default.
    fn positions_are_vectors(&self) -> bool {
        false
    }
    /// Position and rate of a revolute, continuous or prismatic joint.
    fn joint_coordinate(&self, joint: JointId, q: &[f64], v: &[f64]) -> Option<(f64, f64)>;
    /// [`Model::joint_coordinate`] at the configuration of the evaluation `eval` (made at this
    /// `q`), the same values bit for bit: a model may take what the evaluation cached (the bodies'
    /// rotations) rather than recompute it, as the hot loop asks every joint at every sample. The
    /// default ignores `eval`.
    fn joint_coordinate_at(
        &self,
        joint: JointId,
        q: &[f64],
        v: &[f64],
        _eval: &ConstraintEval,
    ) -> Option<(f64, f64)> {
        self.joint_coordinate(joint, q, v)
    }
    /// [`Model::joint_coordinate_at`] of every joint, into `out` (one entry per joint): one call a
    /// sample instead of one a joint, which on a small mechanism costs more than an angle's
    /// arithmetic.
    fn joint_coordinates_at(
        &self,
        q: &[f64],
        v: &[f64],
        eval: &ConstraintEval,
        out: &mut [Option<(f64, f64)>],
    ) {
        for (joint, c) in out.iter_mut().enumerate() {
            *c = self.joint_coordinate_at(joint, q, v, eval);
        }
    }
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
    /// Whether the friction geometry of `joint` under `law` is the same at every configuration,
    /// bit for bit (a planar revolute joint's journal: its direction is the bodies' rotation
    /// coordinates, its load rows the constant unit entries of its coincidence rows), so that the
    /// hot loop may compute it once and keep it. False by default.
    fn friction_geometry_is_fixed(&self, _joint: JointId, _law: &LoadLaw) -> bool {
        false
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
    /// [`Model::add_point_force`] at the configuration of the evaluation `eval` (made at this
    /// `q`), the same sums bit for bit, from what the evaluation cached where the model can (the
    /// bodies' rotations). The default ignores `eval`.
    fn add_point_force_at(
        &self,
        link: Option<LinkId>,
        point: &Vector3<f64>,
        f: &Vector3<f64>,
        q: &[f64],
        _eval: &ConstraintEval,
        out: &mut [f64],
    ) {
        self.add_point_force(link, point, f, q, out)
    }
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
    /// Upper bounds of [`Model::speed_scales`] (each at least the scale itself), cheaper to get:
    /// a relative velocity above its bound's threshold is not at rest whatever the exact scale,
    /// which the hot loop then does not need. The default is the scales themselves.
    fn speed_bounds(&self, q: &[f64], v: &[f64]) -> (f64, f64) {
        self.speed_scales(q, v)
    }
    /// Components of a world vector the model cannot represent (out of the plane), for warnings.
    fn out_of_model(&self, v: &Vector3<f64>) -> f64;
    /// The model as a tree of square blocks, parents before children, when it is one: every
    /// moving body the child of exactly one joint, no loop joint, no `<mimic>` row, and every
    /// joint's rows with its driver as many as its child has velocity coordinates (so every
    /// freedom is driven). `None` otherwise, and by default.
    fn tree_blocks(&self) -> Option<Vec<TreeBlock>> {
        None
    }
    /// For a fully driven tree (`blocks` from [`Model::tree_blocks`]): sets `q` to the
    /// configuration whose drivers take the values `drives` (in the order of [`Model::drivers`])
    /// by forward kinematics from the root, keeping `q`'s orientation signs and branch hints
    /// continuous. False where the model has no such pass; the caller then solves the constraints
    /// by Newton.
    fn tree_positions(&self, _blocks: &[TreeBlock], _q: &mut [f64], _drives: &[f64]) -> bool {
        false
    }
}
