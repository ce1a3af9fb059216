//! External loads resolved onto the planar model: point forces (constant or tabulated) and
//! spring-dampers, with a warning for what lies out of the plane.

use super::Warning;
use crate::constraints::planar::{BodyRef, PlanarModel};
use crate::error::{Error, Result};
use crate::model::Mechanism;
use crate::scenario::{ForceTable, ForceValue, Load, Named, Scenario};
use nalgebra::{Vector2, Vector3};

#[derive(Debug, Clone)]
pub enum ForceKind {
    /// A constant force, plane coordinates.
    Constant(Vector2<f64>),
    /// A tabulated magnitude along a fixed plane direction.
    Table {
        table: ForceTable,
        direction: Vector2<f64>,
    },
}

#[derive(Debug, Clone)]
pub enum AppliedLoad {
    Force {
        body: BodyRef,
        s: Vector2<f64>,
        kind: ForceKind,
    },
    Spring {
        a: (BodyRef, Vector2<f64>),
        b: (BodyRef, Vector2<f64>),
        stiffness: f64,
        rest_length: f64,
        damping: f64,
    },
}

fn resolve_link(mech: &Mechanism, named: &Named, allow_world: bool) -> Result<Option<usize>> {
    if allow_world && named.name == "world" {
        return Ok(None);
    }
    mech.link_id(&named.name).map(Some).ok_or_else(|| {
        let known: Vec<&str> = mech.links.iter().map(|l| l.name.as_str()).collect();
        let msg = format!(
            "unknown link `{}` (the mechanism has: {})",
            named.name,
            known.join(", ")
        );
        match &named.pos {
            Some(p) => Error::input_at(p.clone(), msg),
            None => Error::input(msg),
        }
    })
}

/// The body and body-fixed vector of a point given in a link's frame (or the world).
fn attach(
    mech: &Mechanism,
    model: &PlanarModel,
    link: Option<usize>,
    p: &Vector3<f64>,
) -> (BodyRef, Vector2<f64>) {
    match link {
        None => (None, model.frame.to_plane(p)),
        Some(l) => match model.body_of_link[l] {
            Some(b) => (Some(b), model.bodies[b].local(&model.frame, p)),
            None => {
                let pose = mech.reference_poses()[l];
                (
                    None,
                    model
                        .frame
                        .to_plane(&(pose * nalgebra::Point3::from(*p)).coords),
                )
            }
        },
    }
}

pub fn resolve(
    mech: &Mechanism,
    model: &PlanarModel,
    scenario: &Scenario,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<AppliedLoad>> {
    let n = model.frame.n;
    let mut out = Vec::new();
    for (k, load) in scenario.loads.iter().enumerate() {
        match load {
            Load::Force { link, point, force } => {
                let l = resolve_link(mech, link, false)?;
                let (body, s) = attach(mech, model, l, point);
                let (kind, normal) = match force {
                    ForceValue::Constant(f) => (
                        ForceKind::Constant(model.frame.to_plane(f)),
                        n.dot(f).abs() / f.norm().max(f64::MIN_POSITIVE),
                    ),
                    ForceValue::Table(t) => {
                        let d = t.direction.into_inner();
                        (
                            ForceKind::Table {
                                table: t.clone(),
                                direction: model.frame.to_plane(&d),
                            },
                            n.dot(&d).abs(),
                        )
                    }
                };
                if normal > 1e-12 {
                    warnings.push(Warning {
                        code: "load_out_of_plane".into(),
                        message: format!("load {k} on link `{}` has a component out of the plane of motion; the planar model ignores it", link.name),
                    });
                }
                out.push(AppliedLoad::Force { body, s, kind });
            }
            Load::Spring {
                a,
                b,
                stiffness,
                rest_length,
                damping,
            } => {
                let la = resolve_link(mech, &a.link, true)?;
                let lb = resolve_link(mech, &b.link, true)?;
                out.push(AppliedLoad::Spring {
                    a: attach(mech, model, la, &a.point),
                    b: attach(mech, model, lb, &b.point),
                    stiffness: *stiffness,
                    rest_length: *rest_length,
                    damping: *damping,
                });
            }
        }
    }
    Ok(out)
}
