//! `tribo check`: the model summary of contract §3.

use super::args::CheckArgs;
use crate::constraints::planar::detect_plane;
use crate::error::Result;
use crate::model::{JointKind, Mechanism, ValueSource};
use crate::scene::{count_dof, ModelChoice, Scene};
use std::fmt::Write;

pub fn run(a: &CheckArgs) -> Result<()> {
    let mech = crate::urdf::read_urdf(&a.urdf)?;
    let mut out = summary(&mech)?;
    if let Some(path) = &a.scenario {
        let scenario = crate::scenario::read::read_scenario(path)?;
        let scene = Scene::new(mech, &scenario, ModelChoice::Auto)?;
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
        for w in &scene.warnings {
            let _ = writeln!(out, "warning [{}]: {}", w.code, w.message);
        }
    }
    print!("{out}");
    Ok(())
}

fn source(s: &ValueSource) -> String {
    match s {
        ValueSource::Tag => "tag".into(),
        ValueSource::Geometry(what) => format!("geometry: {what}"),
        ValueSource::Default => "default".into(),
    }
}

/// The printed summary.
pub fn summary(mech: &Mechanism) -> Result<String> {
    let mut o = String::new();
    let _ = writeln!(o, "robot `{}` ({})", mech.name, mech.source.display());
    let (model, dof) = match detect_plane(mech) {
        Ok(frame) => {
            let d = count_dof(&crate::constraints::planar::build(mech, frame, &[]));
            (
                format!(
                    "planar, normal [{:.3}, {:.3}, {:.3}]",
                    frame.n.x, frame.n.y, frame.n.z
                ),
                Some(d),
            )
        }
        Err(why) => (format!("spatial ({}): not available yet", why.reason), None),
    };
    let _ = writeln!(o, "model: {model}");
    if let Some(d) = &dof {
        let _ = writeln!(
            o,
            "degrees of freedom: {} ({} coordinates, {} constraint equations, rank {}, {} redundant)",
            d.dof, d.coordinates, d.equations, d.rank, d.redundant
        );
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
        let list: Vec<_> = mech.joints.iter().filter(|j| j.is_loop == loops).collect();
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(o, "\n{title} ({}):", list.len());
        for j in list {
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
                    let _ = write!(o, ", model {law}, arm r_f {:.6} m", f.circle_arm());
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
                if f.preload > 0.0 {
                    let _ = write!(o, ", preload {}", f.preload);
                }
                if f.stiction_velocity > 0.0 {
                    let _ = write!(o, ", stiction_velocity {}", f.stiction_velocity);
                }
                let _ = writeln!(o);
            }
            if j.coulomb > 0.0 || j.damping > 0.0 {
                let _ = writeln!(
                    o,
                    "    dynamics: friction {} , damping {} (URDF <dynamics>)",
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
