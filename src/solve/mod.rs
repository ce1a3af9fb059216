//! Solving the dynamic equations with friction for the multipliers λ.
//!
//! With the motion prescribed, the dynamics reduce to (design notes, fact 1)
//!
//! ```text
//! R(λ) = φ_qᵀ λ − b − Σₖ dₖ (hₖ(Lₖ λ) + cₖ) = 0,      b = Qᵉ + Q* − M q̈
//! ```
//!
//! with one term per joint with load-dependent friction: dₖ the generalized force of a unit
//! friction magnitude (its sign from the relative velocity), Lₖ the map from λ to the joint's load,
//! hₖ the law, cₖ the load-independent part. Three methods solve it:
//! [`fixed_point`] (the conventional eq. 14), [`paper`] (eq. 15, friction moved into the matrix as
//! a secant A(λ)), [`newton`] (the exact tangent, quadratic also for non-homogeneous laws).

mod augmented;
mod fixed_point;
mod newton;
mod paper;
mod residual;

pub use residual::relative_residual;

use crate::friction::LoadLaw;
use crate::linalg::Lu;
use crate::model::JointId;
use nalgebra::{DMatrix, DVector};

/// A solution method (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Newton on the exact friction law, warm-started from the previous samples.
    Newton,
    /// The paper's eq. (15), started from the frictionless solution.
    Paper,
    /// The conventional eq. (14), started from the frictionless solution.
    FixedPoint,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Newton => "newton",
            Method::Paper => "paper",
            Method::FixedPoint => "fixed-point",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "newton" => Some(Method::Newton),
            "paper" => Some(Method::Paper),
            "fixed-point" | "fixed_point" | "conventional" => Some(Method::FixedPoint),
            _ => None,
        }
    }
}

/// When to stop iterating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Criterion {
    /// Relative residual (scale-free, see [`relative_residual`]) at most this.
    Relative(f64),
    /// The paper's |Xᵢ − Xᵢ₋₁| < tol on the multipliers, in SI units.
    AbsoluteStep(f64),
}

/// One joint's load-dependent friction term.
#[derive(Debug, Clone)]
pub struct FrictionTerm {
    pub joint: JointId,
    /// dₖ: generalized force of a unit friction magnitude, the velocity sign included (n).
    pub dir: DVector<f64>,
    /// Lₖ: the joint's load vector from λ (load_dim × m).
    pub load: DMatrix<f64>,
    pub law: LoadLaw,
    /// cₖ: load-independent magnitude (preload and `<dynamics friction>`).
    pub constant: f64,
}

/// The equations of one sample.
#[derive(Debug, Clone)]
pub struct Problem {
    /// φ_qᵀ (n × m, square here).
    pub jt: DMatrix<f64>,
    /// Qᵉ + Q* − M q̈, constant friction of frictionless joints included.
    pub b: DVector<f64>,
    pub terms: Vec<FrictionTerm>,
    /// Which rows of the equations are moments (N·m) rather than forces (N).
    pub moment_rows: Vec<bool>,
}

/// How a sample ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub iterations: usize,
    pub residual: f64,
}

/// Why a sample has no solution.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// φ_qᵀ itself is singular: a singular position.
    SingularPosition { pivot_ratio: f64 },
    /// The friction-augmented matrix is singular: self-locking, at these joints.
    SelfLocking {
        joints: Vec<JointId>,
        pivot_ratio: f64,
    },
    /// The iteration did not reach the tolerance.
    NoConvergence { iterations: usize, residual: f64 },
    /// The iteration blew up (the conventional method beyond its contraction limit).
    Diverged { iterations: usize },
}

/// Relative pivot below which a matrix counts as singular.
pub const SINGULAR: f64 = 1e-12;

/// Scratch space for a solve, allocated once per scene.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub lu_jt: Lu,
    pub lu_aug: Lu,
    pub aug: DMatrix<f64>,
    pub r: DVector<f64>,
    pub prev: DVector<f64>,
    pub y: Vec<f64>,
    pub g: Vec<f64>,
}

impl Workspace {
    pub fn new(n: usize) -> Self {
        Self {
            lu_jt: Lu::new(n),
            lu_aug: Lu::new(n),
            aug: DMatrix::zeros(n, n),
            r: DVector::zeros(n),
            prev: DVector::zeros(n),
            y: vec![0.0; 6],
            g: vec![0.0; 6],
        }
    }
}

/// Factorises φ_qᵀ and solves the frictionless equations φ_qᵀ λ = b into `lambda`.
pub fn frictionless(
    p: &Problem,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<(), Failure> {
    if !ws.lu_jt.factor(&p.jt) || ws.lu_jt.pivot_ratio < SINGULAR {
        return Err(Failure::SingularPosition {
            pivot_ratio: ws.lu_jt.pivot_ratio,
        });
    }
    lambda.copy_from(&p.b);
    ws.lu_jt.solve(lambda);
    Ok(())
}

/// Solves one sample. `lambda` holds the warm start on entry (used by Newton only) and the
/// solution on exit. Samples without load-dependent friction take one linear solve, 0 iterations.
pub fn solve(
    p: &Problem,
    method: Method,
    criterion: Criterion,
    warm_start: bool,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Result<Solution, Failure> {
    if p.terms.is_empty() {
        frictionless(p, ws, lambda)?;
        let residual = relative_residual(p, lambda, ws);
        return Ok(Solution {
            iterations: 0,
            residual,
        });
    }
    match method {
        Method::FixedPoint => {
            frictionless(p, ws, lambda)?;
            fixed_point::iterate(p, criterion, ws, lambda)
        }
        Method::Paper => {
            frictionless(p, ws, lambda)?;
            paper::iterate(p, criterion, ws, lambda)
        }
        Method::Newton => {
            let mut spent = 0;
            if warm_start {
                match newton::iterate(p, criterion, ws, lambda) {
                    Ok(s) => return Ok(s),
                    // A poor extrapolation (e.g. across a velocity reversal): start afresh, and
                    // count what the failed attempt cost.
                    Err(Failure::NoConvergence { iterations, .. })
                    | Err(Failure::Diverged { iterations }) => spent = iterations,
                    Err(_) => spent = 1,
                }
            }
            frictionless(p, ws, lambda)?;
            let mut s = newton::iterate(p, criterion, ws, lambda)?;
            s.iterations += spent;
            Ok(s)
        }
    }
}

/// Friction magnitudes fₖ = hₖ(Lₖλ) + cₖ.
pub fn magnitudes(p: &Problem, lambda: &DVector<f64>) -> Vec<f64> {
    p.terms
        .iter()
        .map(|t| {
            let y = &t.load * lambda;
            t.law.value(y.as_slice()) + t.constant
        })
        .collect()
}

/// Which terms make `aug` singular: each term whose removal makes it regular.
fn locking_joints(
    p: &Problem,
    ws: &mut Workspace,
    build: impl Fn(&Problem, Option<usize>, &mut DMatrix<f64>),
) -> Vec<JointId> {
    let mut culprits = Vec::new();
    let mut m = ws.aug.clone();
    for k in 0..p.terms.len() {
        build(p, Some(k), &mut m);
        if ws.lu_aug.factor(&m) && ws.lu_aug.pivot_ratio >= SINGULAR {
            culprits.push(p.terms[k].joint);
        }
    }
    if culprits.is_empty() {
        culprits = p.terms.iter().map(|t| t.joint).collect();
    }
    culprits
}
