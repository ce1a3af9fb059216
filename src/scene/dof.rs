//! Degrees of freedom from the rank of the constraint Jacobian, checked against the drives.

use crate::constraints::planar::{self, ConstraintEval, PlaneFrame};
use crate::error::{Error, Result};
use crate::model::{JointId, Mechanism};
use crate::scenario::{Drive, Scenario};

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

/// Rank of a Jacobian with its angle columns and angle rows made dimensionless by `length`.
pub fn scaled_rank(jac: &nalgebra::DMatrix<f64>, angle_rows: &[bool], length: f64) -> usize {
    let mut a = jac.clone();
    for c in 0..a.ncols() {
        if c % 3 == 2 {
            a.column_mut(c).scale_mut(1.0 / length);
        }
    }
    for (r, &is_angle) in angle_rows.iter().enumerate() {
        if is_angle {
            a.row_mut(r).scale_mut(length);
        }
    }
    if a.nrows() == 0 || a.ncols() == 0 {
        return 0;
    }
    let sv = a.singular_values();
    let max = sv.max();
    sv.iter().filter(|&&s| s > RANK_TOL * max).count()
}

/// Counts the freedoms of the mechanism at its URDF configuration.
pub fn count_dof(mech: &Mechanism, frame: PlaneFrame) -> Result<DofCount> {
    let model = planar::build(mech, frame, &[]);
    let (m, n) = (model.m(), model.n());
    let mut eval = ConstraintEval::new(m, n);
    let q0 = model.q0();
    model.eval(&q0, &vec![0.0; n], &mut eval);
    let angle_rows: Vec<bool> = model.rows.iter().map(|r| r.is_angle()).collect();
    let length = length_scale(&model);
    let rank = scaled_rank(&eval.jac, &angle_rows, length);
    Ok(DofCount {
        coordinates: n,
        equations: m,
        rank,
        dof: n - rank,
        redundant: m - rank,
    })
}

pub(crate) fn length_scale(model: &planar::PlanarModel) -> f64 {
    let mut l: f64 = 0.0;
    for b in &model.bodies {
        l = l.max(b.q0[0].hypot(b.q0[1]));
    }
    for j in &model.joints {
        l = l.max(j.sp.norm()).max(j.sc.norm());
    }
    if l > 0.0 {
        l
    } else {
        1.0
    }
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
        if self.redundant > 0 {
            return Err(err(format!(
                "the planar constraints are redundant ({} of {} equations are dependent); redundant mechanisms need the spatial model, not available yet",
                self.redundant, self.equations
            )));
        }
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
