//! `tribo check`: the model summary of contract §3.

use super::args::CheckArgs;
use crate::constraints::planar::detect_plane;
use crate::constraints::spatial::{redundancy, Redundancy, SpatialModel};
use crate::constraints::Model;
use crate::error::Result;
use crate::geometry::GeometryOptions;
use crate::model::{JointKind, Mechanism, ValueSource};
use crate::scene::{count_dof, ModelChoice, Scene};
use std::fmt::Write;

pub fn run(a: &CheckArgs) -> Result<()> {
    let mech = crate::urdf::read_urdf(&a.urdf)?;
    let choice = super::args::model_choice(a.model);
    let geometry = GeometryOptions {
        package_paths: a.package_path.clone(),
        ..Default::default()
    };
    let mut out = summary_with(&mech, choice, &geometry)?;
    if let Some(path) = &a.scenario {
        let scenario = crate::scenario::read::read_scenario(path)?;
        let critical = if a.critical_friction {
            Some(crate::critical::critical_friction(
                &mech,
                &scenario,
                choice,
                &Default::default(),
            )?)
        } else {
            None
        };
        let scene = Scene::with_geometry(mech, &scenario, choice, &geometry)?;
        let _ = writeln!(
            out,
            "\nscenario {}: {} samples, drives {}",
            path.display(),
            scene.schedule.samples.len(),
            scene
                .schedule
                .joints
                .iter()
                .map(|&j| scene.mechanism.joints[j].name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(out, "dynamics: {}", dynamics_path(&scene));
        for w in &scene.warnings {
            let _ = writeln!(out, "warning [{}]: {}", w.code, w.message);
        }
        if let Some(list) = critical {
            let _ = writeln!(
                out,
                "\ncritical friction coefficients (each joint alone, the others as written):"
            );
            for c in list {
                let _ = match (c.critical, c.sample) {
                    (Some(mu), Some(k)) => writeln!(
                        out,
                        "  {:<16} mu {:<8} locks at mu = {mu:.4} (first at sample {k})",
                        c.joint, c.mu
                    ),
                    _ => writeln!(
                        out,
                        "  {:<16} mu {:<8} {}",
                        c.joint,
                        c.mu,
                        c.reason.unwrap_or_else(|| format!(
                            "does not lock up to mu = {}",
                            crate::critical::MU_MAX
                        ))
                    ),
                };
            }
        }
    }
    print!("{out}");
    Ok(())
}

/// Which path the dynamics of the scene take, and why (the report's `summary.dynamics`).
fn dynamics_path(scene: &Scene) -> String {
    if scene.model.tree_blocks().is_some() {
        "tree (a fully driven tree: one backward pass over the joints per sample, no friction iteration)".into()
    } else {
        let mech = &scene.mechanism;
        let why = if mech.joints.iter().any(|j| j.is_loop) {
            "loop joints"
        } else if mech.joints.iter().any(|j| j.mimic.is_some()) {
            "<mimic> joints"
        } else {
            "not a fully driven tree"
        };
        format!("general ({why}: the friction solve of --method on the whole system)")
    }
}

/// The flat-guide law of a prismatic joint with a contact normal from geometry.
fn guide_law(f: &crate::model::FrictionSpec) -> String {
    match &f.reaction_arm {
        Some(a) => format!(
            "force = {}·max(|N|, 2|M|/{}) (flat guide: N along the contact normal, M about axis × normal)",
            f.mu, a.value
        ),
        None => format!("force = {}·|N| (flat guide: N along the contact normal)", f.mu),
    }
}

/// The friction law of the spatial model for a joint, with its numbers.
fn spatial_law(kind: JointKind, f: &crate::model::FrictionSpec) -> String {
    match kind {
        JointKind::Revolute | JointKind::Continuous => {
            let bend = f.bending_arm.map_or(String::new(), |b| format!(" + 2·|M_bend|/{b}"));
            let thrust = if f.thrust_radius > 0.0 {
                format!(" + {:.6}·|F_axial|", f.mu * f.thrust_radius)
            } else {
                String::new()
            };
            let what = if f.bending_arm.is_some() {
                "radial force and bending moment ⊥ the axis"
            } else {
                "radial force ⊥ the axis"
            };
            format!(
                "torque = {:.6}·(|F_radial|{bend}){thrust} ({what})",
                f.circle_arm()
            )
        }
        JointKind::Prismatic => match &f.reaction_arm {
            Some(a) => format!(
                "force = {}·(|N/2 + K| + |N/2 − K|), K = M × axis / {} (two contact ends; N, M ⊥ the axis; = mu·max(|N|, 2|M|/a) for planar loads)",
                f.mu, a.value
            ),
            None => format!("force = {}·|N| (N: both normal components)", f.mu),
        },
        JointKind::Spherical => match f.ball_radius {
            Some(r) => format!(
                "torque = {:.6}·|F| opposing the relative angular velocity",
                f.mu * r
            ),
            None => "none (no ball_radius)".into(),
        },
        JointKind::Fixed => "none (a fixed joint does not slide)".into(),
    }
}

fn source(s: &ValueSource) -> String {
    match s {
        ValueSource::Tag => "tag".into(),
        ValueSource::Geometry(what) => format!("geometry: {what}"),
        ValueSource::Default => "default".into(),
    }
}

/// One line per redundant equation: its joint and what it constrains.
fn redundant_rows(mech: &Mechanism, model: &dyn Model, spatial: Option<&SpatialModel>) -> String {
    let r = redundancy(model, &model.q0());
    let mut o = String::new();
    let _ = writeln!(
        o,
        "redundant equations ({}), each dependent on the ones before it:",
        r.redundant()
    );
    for &row in r.dependent_rows.iter().take(r.redundant()) {
        let owner = Redundancy::joints_of(model, mech.joints.len(), &[row]);
        let joint = owner
            .first()
            .map_or("(mimic)", |&j| mech.joints[j].name.as_str());
        let what = match spatial {
            Some(s) => s.row_label(row).to_string(),
            None => {
                let range = owner.first().map(|&j| model.joint_rows(j));
                let k = range.map_or(0, |rr| row.saturating_sub(rr.start));
                let kind = if model.row_is_angle(row) {
                    "angle"
                } else {
                    "position"
                };
                format!("equation {} ({kind})", k + 1)
            }
        };
        let _ = writeln!(o, "  {joint:<16} {what}");
    }
    let joints = Redundancy::joints_of(model, mech.joints.len(), &r.non_unique_rows);
    let names: Vec<&str> = joints
        .iter()
        .map(|&j| mech.joints[j].name.as_str())
        .collect();
    let _ = writeln!(
        o,
        "reactions not unique (analyse reports the minimum-norm ones, and the friction they feed is not unique either): {}",
        names.join(", ")
    );
    o
}

/// The printed summary with the model `choice` (`--model`): the model and why, degrees of
/// freedom, redundant equations, bodies, joints with every friction parameter and its source,
/// with the values derived from meshes and parry (reaction arms, guide contact normals, found
/// through `--package-path`) shown with their sources. `--model planar` on a mechanism that is not
/// planar is bad input naming the joint, as for analyse.
pub fn summary_with(
    mech: &Mechanism,
    choice: ModelChoice,
    geometry: &GeometryOptions,
) -> Result<String> {
    let mut mech = mech.clone();
    let derived = crate::geometry::derive(&mut mech, geometry)?;
    let mech = &mech;
    let mut o = String::new();
    let _ = writeln!(o, "robot `{}` ({})", mech.name, mech.source.display());
    let plane = detect_plane(mech);
    let spatial_model = crate::scene::spatial_model(mech, &[], &derived);
    let (model, free, is_spatial): (String, Box<dyn Model>, bool) = match (&plane, choice) {
        (Ok(frame), ModelChoice::Auto | ModelChoice::Planar) => (
            format!(
                "planar, normal [{:.3}, {:.3}, {:.3}] ({}: every revolute axis along the normal, every prismatic axis in the plane)",
                frame.n.x,
                frame.n.y,
                frame.n.z,
                if choice == ModelChoice::Planar { "--model planar" } else { "chosen automatically" }
            ),
            Box::new(crate::constraints::planar::build(mech, *frame, &[])),
            false,
        ),
        (Ok(_), ModelChoice::Spatial) => (
            "spatial (forced by --model spatial; the mechanism is planar)".to_string(),
            Box::new(spatial_model.clone()),
            true,
        ),
        (Err(why), ModelChoice::Planar) => {
            let message = format!(
                "--model planar: the mechanism is not planar ({}); use --model spatial or auto",
                why.reason
            );
            let pos = why.joint.and_then(|j| mech.joints[j].pos.clone());
            return Err(match pos {
                Some(p) => crate::error::Error::input_at(p, message),
                None => crate::error::Error::input(message),
            });
        }
        (Err(why), _) => (
            match choice {
                ModelChoice::Spatial => format!("spatial (--model spatial; {})", why.reason),
                _ => format!("spatial ({})", why.reason),
            },
            Box::new(spatial_model.clone()),
            true,
        ),
    };
    let _ = writeln!(o, "model: {model}");
    if is_spatial {
        let _ = writeln!(
            o,
            "coordinates: per body its centre of mass and orientation quaternion (7), velocities (ṙ, ω′ in body axes) (6)"
        );
    }
    let d = count_dof(free.as_ref());
    let _ = writeln!(
        o,
        "degrees of freedom: {} ({} coordinates, {} constraint equations, rank {}, {} redundant)",
        d.dof, d.coordinates, d.equations, d.rank, d.redundant
    );
    if d.redundant > 0 {
        o.push_str(&redundant_rows(
            mech,
            free.as_ref(),
            is_spatial.then_some(&spatial_model),
        ));
    } else if !is_spatial {
        // What the spatial model would make of it (`--model spatial`).
        let s = count_dof(&spatial_model);
        let _ = write!(
            o,
            "with --model spatial: {} coordinates, {} constraint equations, {} redundant",
            s.coordinates, s.equations, s.redundant
        );
        if s.redundant > 0 {
            let r = redundancy(&spatial_model, &spatial_model.q0());
            let rows: Vec<String> = r
                .dependent_rows
                .iter()
                .take(r.redundant())
                .map(|&row| {
                    format!(
                        "{} {}",
                        mech.joints[spatial_model.row_joint(row)].name,
                        spatial_model.row_label(row)
                    )
                })
                .collect();
            let _ = write!(o, " ({})", rows.join("; "));
        }
        let _ = writeln!(o);
    }
    let _ = writeln!(
        o,
        "\nbodies ({}; root `{}` fixed to the world):",
        mech.links.len() - 1,
        mech.links[mech.root].name
    );
    for (i, l) in mech.links.iter().enumerate() {
        if i == mech.root {
            continue;
        }
        let _ = writeln!(
            o,
            "  {:<16} mass {:>9.4} kg  com [{:.4}, {:.4}, {:.4}] m  inertia diag [{:.3e}, {:.3e}, {:.3e}] kg·m²",
            l.name, l.mass, l.com.x, l.com.y, l.com.z, l.inertia[(0, 0)], l.inertia[(1, 1)], l.inertia[(2, 2)]
        );
    }
    for (title, loops) in [("joints", false), ("loop joints", true)] {
        let list: Vec<_> = mech
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.is_loop == loops)
            .collect();
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(o, "\n{title} ({}):", list.len());
        for (id, j) in list {
            let a = j.axis;
            let _ = writeln!(
                o,
                "  {:<16} {:<10} {} -> {}  axis [{:.3}, {:.3}, {:.3}]",
                j.name,
                j.kind.name(),
                mech.links[j.parent].name,
                mech.links[j.child].name,
                a.x,
                a.y,
                a.z
            );
            if let Some(f) = &j.friction {
                let _ = write!(o, "    friction: mu {} (tag)", f.mu);
                if j.kind.is_rotational() {
                    if let Some(r) = &f.pin_radius {
                        let _ = write!(o, ", pin_radius {} m ({})", r.value, source(&r.source));
                    }
                    let law = match f.law {
                        crate::model::FrictionLaw::FrictionCircle => "friction_circle",
                        crate::model::FrictionLaw::Linear => "linear",
                    };
                    let from = if f.law_tagged { "tag" } else { "default" };
                    let _ = write!(o, ", model {law} ({from}), arm r_f {:.6} m", f.circle_arm());
                    let ignored = if is_spatial {
                        ""
                    } else {
                        ", ignored by the planar model"
                    };
                    if f.thrust_radius > 0.0 {
                        let _ = write!(o, ", thrust_radius {} m (tag{ignored})", f.thrust_radius);
                    }
                    if let Some(b) = f.bending_arm {
                        let _ = write!(o, ", bending_arm {b} m (tag{ignored})");
                    }
                }
                if j.kind == JointKind::Spherical {
                    match f.ball_radius {
                        Some(r) => {
                            let _ = write!(o, ", ball_radius {r} m (tag)");
                        }
                        None => {
                            let _ = write!(o, ", no ball_radius (no load-dependent friction)");
                        }
                    }
                }
                if j.kind == JointKind::Prismatic {
                    match &f.reaction_arm {
                        Some(a) => {
                            let _ =
                                write!(o, ", reaction_arm {} m ({})", a.value, source(&a.source));
                        }
                        None => {
                            let _ = write!(o, ", no reaction_arm (friction = mu·|N|)");
                        }
                    }
                }
                // Units of the joint's effort and speed: N·m and rad/s, or N and m/s.
                let (effort, speed) = if j.kind == JointKind::Prismatic {
                    ("N", "m/s")
                } else {
                    ("N·m", "rad/s")
                };
                if f.preload > 0.0 {
                    let _ = write!(o, ", preload {} {effort} (tag)", f.preload);
                } else {
                    let _ = write!(o, ", preload 0 (default)");
                }
                if f.stiction_velocity > 0.0 {
                    let _ = write!(
                        o,
                        ", stiction_velocity {} {speed} (tag)",
                        f.stiction_velocity
                    );
                } else {
                    let _ = write!(o, ", stiction_velocity 0: exact sign (default)");
                }
                let _ = writeln!(o);
                let normal = derived.guide_normals[id].as_ref();
                if let Some(n) = normal {
                    let _ = writeln!(
                        o,
                        "    contact normal [{:.3}, {:.3}, {:.3}] in the joint frame (geometry: {}){}",
                        n.normal.x,
                        n.normal.y,
                        n.normal.z,
                        n.source,
                        if is_spatial { "" } else { ", not used by the planar model" }
                    );
                }
                if is_spatial && f.mu > 0.0 {
                    let law = match normal {
                        Some(_) => guide_law(f),
                        None => spatial_law(j.kind, f),
                    };
                    let _ = writeln!(o, "    spatial law: {law}");
                }
            }
            if j.coulomb > 0.0 || j.damping > 0.0 {
                let (effort, rate) = if j.kind == JointKind::Prismatic {
                    ("N", "N·s/m")
                } else {
                    ("N·m", "N·m·s/rad")
                };
                let _ = writeln!(
                    o,
                    "    dynamics: friction {} {effort}, damping {} {rate} (URDF <dynamics>)",
                    j.coulomb, j.damping
                );
            }
            if let Some(m) = &j.mimic {
                let _ = writeln!(
                    o,
                    "    mimic: {} × {} + {}",
                    m.multiplier, m.leader, m.offset
                );
            }
        }
    }
    Ok(o)
}
