//! External loads resolved against the mechanism: point forces (constant or tabulated) and
//! spring-dampers, with a warning for what the model cannot represent (out of the plane).

use super::drive::DriveSample;
use super::Warning;
use crate::constraints::Model;
use crate::error::SourcePos;
use crate::error::{Error, Result};
use crate::model::{JointKind, LinkId, Mechanism};
use crate::scenario::{Drive, ForceTable, ForceValue, Load, Named, Scenario, TableAxis};
use crate::units::Dim;
use nalgebra::{Point3, Vector3};

/// The force of an [`AppliedLoad::Force`].
#[derive(Debug, Clone)]
pub enum ForceKind {
    /// A constant world force.
    Constant(Vector3<f64>),
    /// A tabulated magnitude along a fixed world direction.
    Table {
        /// The table, as the scenario gives it.
        table: ForceTable,
        /// `table.eval` at each sample's abscissa (drive position or time), computed once:
        /// the abscissae are fixed by the schedule, so the per-sample interpolation (a binary
        /// search, ~140 instructions) needs doing only once per scene.
        magnitude: Vec<f64>,
    },
}

impl ForceKind {
    /// The world force at sample `k` of the schedule the load was resolved with.
    pub fn at_sample(&self, k: usize) -> Vector3<f64> {
        match self {
            ForceKind::Constant(f) => *f,
            ForceKind::Table { table, magnitude } => table.direction.into_inner() * magnitude[k],
        }
    }
}

/// `table` at each sample's abscissa.
fn tabulate(table: &ForceTable, samples: &[DriveSample]) -> Vec<f64> {
    samples
        .iter()
        .map(|s| {
            table.eval(match table.axis {
                TableAxis::DriveAngle => s.position[0],
                TableAxis::Time => s.time,
            })
        })
        .collect()
}

/// A point of a link (link frame), or of the world when `link` is None.
#[derive(Debug, Clone, Copy)]
pub struct LinkPoint {
    /// The link, or `None` for the world.
    pub link: Option<LinkId>,
    /// The point, m, in the link's frame (world frame for `link = None`).
    pub point: Vector3<f64>,
}

/// A scenario load with its link names resolved to [`LinkId`]s.
#[derive(Debug, Clone)]
pub enum AppliedLoad {
    /// A force, N, in the world frame, applied at a point of a link.
    Force {
        /// Point of application.
        at: LinkPoint,
        /// Its value.
        kind: ForceKind,
    },
    /// A linear spring-damper between two points; a positive force pulls them together.
    Spring {
        /// One end.
        a: LinkPoint,
        /// The other end.
        b: LinkPoint,
        /// k, N/m.
        stiffness: f64,
        /// l0, m.
        rest_length: f64,
        /// c, N·s/m.
        damping: f64,
    },
}

fn resolve_link(mech: &Mechanism, named: &Named, allow_world: bool) -> Result<Option<LinkId>> {
    if allow_world && named.name == "world" {
        return Ok(None);
    }
    mech.link_id(&named.name).map(Some).ok_or_else(|| {
        let known: Vec<&str> = mech.links.iter().map(|l| l.name.as_str()).collect();
        let world = if allow_world { " or `world`" } else { "" };
        let msg = format!(
            "unknown link `{}` (the mechanism has: {}{world})",
            named.name,
            known.join(", ")
        );
        match &named.pos {
            Some(p) => Error::input_at(p.clone(), msg),
            None => Error::input(msg),
        }
    })
}

/// An angle table's abscissa is the drive's position: its `unit` must fit the driven joint (a
/// length for a prismatic drive, an angle otherwise), and a prismatic drive's table needs its
/// unit written, since the default (rad, periodic over a turn) means nothing for a slider.
fn check_abscissa(
    mech: &Mechanism,
    scenario: &Scenario,
    k: usize,
    t: &ForceTable,
) -> Result<ForceTable> {
    if t.axis != TableAxis::DriveAngle {
        return Ok(t.clone());
    }
    let drive = match &scenario.drive {
        Drive::Constant { joint, .. } => Some(joint),
        Drive::Trajectory(tr) => tr.columns.first().map(|c| &c.joint),
    };
    let Some((name, kind)) = drive.and_then(|j| {
        mech.joint_id(&j.name)
            .map(|id| (j.name.as_str(), mech.joints[id].kind))
    }) else {
        return Ok(t.clone()); // an unknown drive joint is reported by the drive's own check
    };
    let prismatic = kind == JointKind::Prismatic;
    let fail = |pos: &Option<SourcePos>, msg: String| match pos {
        Some(p) => Err(Error::input_at(p.clone(), msg)),
        None => Err(Error::input(msg)),
    };
    match (&t.unit, prismatic) {
        (Some((Dim::Angle, pos)), true) => fail(
            pos,
            format!("`loads[{k}].magnitude.unit` is an angle, but the drive `{name}` is prismatic: an `angle` table's abscissa is the drive's position, in m, cm or mm"),
        ),
        (Some((Dim::Length, pos)), false) => fail(
            pos,
            format!("`loads[{k}].magnitude.unit` is a length, but the drive `{name}` is {}: an `angle` table's abscissa is the drive's angle, in rad, deg or rev", kind.name()),
        ),
        (None, true) => fail(
            &t.against_pos,
            format!("`loads[{k}].magnitude` is an `angle` table against the prismatic drive `{name}`: it needs a length `unit` (m, cm or mm), its abscissa being the drive's position"),
        ),
        _ => Ok(t.clone()),
    }
}

pub fn resolve(
    mech: &Mechanism,
    model: &dyn Model,
    scenario: &Scenario,
    samples: &[DriveSample],
    warnings: &mut Vec<Warning>,
) -> Result<Vec<AppliedLoad>> {
    let mut out = Vec::new();
    for (k, load) in scenario.loads.iter().enumerate() {
        match load {
            Load::Force { link, point, force } => {
                let at = LinkPoint {
                    link: resolve_link(mech, link, false)?,
                    point: *point,
                };
                let (kind, off) = match force {
                    ForceValue::Constant(f) => (
                        ForceKind::Constant(*f),
                        model.out_of_model(f).abs() / f.norm().max(f64::MIN_POSITIVE),
                    ),
                    ForceValue::Table(t) => (
                        {
                            let table = check_abscissa(mech, scenario, k, t)?;
                            let magnitude = tabulate(&table, samples);
                            ForceKind::Table { table, magnitude }
                        },
                        model.out_of_model(&t.direction.into_inner()).abs(),
                    ),
                };
                if off > 1e-12 {
                    warnings.push(Warning {
                        code: "load_out_of_plane".into(),
                        message: format!("load {k} on link `{}` has a component out of the plane of motion; the planar model ignores it", link.name),
                    });
                }
                out.push(AppliedLoad::Force { at, kind });
            }
            Load::Spring {
                a,
                b,
                stiffness,
                rest_length,
                damping,
            } => {
                let a = LinkPoint {
                    link: resolve_link(mech, &a.link, true)?,
                    point: a.point,
                };
                let b = LinkPoint {
                    link: resolve_link(mech, &b.link, true)?,
                    point: b.point,
                };
                // Ends in different parallel planes: the tension has a constant component along
                // the normal (the offset along it does not change in a planar motion), which
                // the planar model drops like any other load's.
                let poses = mech.reference_poses();
                let world = |p: &LinkPoint| match p.link {
                    Some(l) => poses[l] * Point3::from(p.point),
                    None => Point3::from(p.point),
                };
                let d = world(&b) - world(&a);
                let off = model.out_of_model(&d).abs() / d.norm().max(f64::MIN_POSITIVE);
                if off > 1e-12 {
                    warnings.push(Warning {
                        code: "load_out_of_plane".into(),
                        message: format!(
                            "spring-damper {k} joins points {:.3e} m apart along the normal of the plane of motion; the planar model ignores its out-of-plane component",
                            model.out_of_model(&d).abs()
                        ),
                    });
                }
                out.push(AppliedLoad::Spring {
                    a,
                    b,
                    stiffness: *stiffness,
                    rest_length: *rest_length,
                    damping: *damping,
                });
            }
        }
    }
    Ok(out)
}
