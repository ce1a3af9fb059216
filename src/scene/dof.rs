//! Degrees of freedom from the rank of the constraint Jacobian, checked against the drives.

use crate::constraints::spatial::dimensionless_jacobian;
use crate::constraints::{ConstraintEval, Model};
use crate::error::{Error, Result};
use crate::model::{JointId, Mechanism};
use crate::scenario::{Drive, Scenario};
use nalgebra::DMatrix;

/// The counts `tribo check` prints and the drive check uses.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DofCount {
    /// Coordinates (3 per moving body in the plane).
    pub coordinates: usize,
    /// Constraint equations of the joints and mimic tags (drivers not included).
    pub equations: usize,
    /// Rank of their Jacobian at the URDF configuration.
    pub rank: usize,
    /// coordinates − rank.
    pub dof: usize,
    /// equations − rank.
    pub redundant: usize,
}

/// Singular values below this fraction of the largest count as zero (on the dimensionless Jacobian).
const RANK_TOL: f64 = 1e-9;

/// Counts the freedoms of a model (built without drivers) at its URDF configuration.
pub fn count_dof(model: &dyn Model) -> DofCount {
    let (m, n) = (model.m(), model.nv());
    let jac = dimensionless_jacobian(model, &model.q0());
    let rank = rank(&jac);
    DofCount {
        coordinates: n,
        equations: m,
        rank,
        dof: n - rank,
        redundant: m - rank,
    }
}

/// The counts of a large model with its drivers, without a singular value decomposition: when the
/// joint and driver equations are as many as the coordinates and the sparse LU of φ_q at the URDF
/// configuration succeeds, φ_q is regular, so the joints' equations are independent and leave one
/// freedom per driver. None when that cannot be shown (then [`count_dof`] decides). With the count,
/// the sparse LU's structure of φ_q's pattern (when it is sparse), which the analyses' kinematics
/// start from rather than analysing the same pattern again ([`crate::linalg::SparseLu::adopt`]).
pub fn count_dof_square(model: &dyn Model) -> Option<(DofCount, Option<crate::linalg::Pattern>)> {
    let (m, n, d) = (model.m(), model.nv(), model.drivers().len());
    if m != n {
        return None;
    }
    let mut eval = ConstraintEval::new(m, n);
    model.eval(&model.q0(), &vec![0.0; n], &mut eval);
    let mut lu = crate::linalg::Factorization::for_size(n);
    let count = lu.factor_jacobian(&eval.jac, false).then_some(DofCount {
        coordinates: n,
        equations: m - d,
        rank: m - d,
        dof: d,
        redundant: 0,
    })?;
    Some((count, lu.sparse_pattern()))
}

/// Numerical rank by singular values.
fn rank(a: &DMatrix<f64>) -> usize {
    if a.nrows() == 0 || a.ncols() == 0 {
        return 0;
    }
    let sv = a.clone().singular_values();
    let max = sv.max();
    sv.iter().filter(|&&s| s > RANK_TOL * max).count()
}

impl DofCount {
    /// Every freedom driven, no more: else a clear error.
    pub fn check_drives(
        &self,
        mech: &Mechanism,
        driven: &[JointId],
        scenario: &Scenario,
    ) -> Result<()> {
        let pos = match &scenario.drive {
            Drive::Constant { pos, .. } => pos.clone(),
            Drive::Trajectory(t) => t.columns.first().and_then(|c| c.joint.pos.clone()),
        };
        let err = |msg: String| match &pos {
            Some(p) => Error::input_at(p.clone(), msg),
            None => Error::input(msg),
        };
        let names: Vec<&str> = driven
            .iter()
            .map(|&j| mech.joints[j].name.as_str())
            .collect();
        if driven.len() < self.dof {
            return Err(err(format!(
                "the mechanism has {} degrees of freedom but the scenario drives {} ({}): drive every degree of freedom (a trajectory CSV can drive several joints)",
                self.dof,
                driven.len(),
                names.join(", ")
            )));
        }
        if driven.len() > self.dof {
            return Err(err(format!(
                "the mechanism has {} degree(s) of freedom but the scenario drives {} joints ({}): it is over-driven",
                self.dof,
                driven.len(),
                names.join(", ")
            )));
        }
        Ok(())
    }
}
