//! Links and joints of the model, from urdf-rs's reading of the standard elements and from the
//! loop joints' parts, with the physical checks that need the values (mass, inertia, axis,
//! dynamics).

use super::source::{isometry, rpy_rotation, Src};
use super::tags;
use crate::error::Result;
use crate::model::{Collision, CollisionShape, Joint, JointKind, Link, LinkId, Mimic};
use nalgebra::{Isometry3, Matrix3, SymmetricEigen, Unit, Vector3};
use roxmltree::Node;
use std::collections::HashMap;

/// Relative tolerance of the inertia checks, against the trace: loose enough for moments
/// written with 3–4 significant digits (a thin plate's Izz = Ixx + Iyy rounded), tight enough to
/// catch a wrong value.
const INERTIA_TOL: f64 = 1e-3;

/// An axis shorter than this is taken for zero.
const ZERO_AXIS: f64 = 1e-12;

/// What a tree joint or a loop joint says, before its link names are resolved.
pub(super) struct JointParts {
    pub name: String,
    pub kind: JointKind,
    pub parent: String,
    pub child: String,
    pub origin: Isometry3<f64>,
    pub child_origin: Isometry3<f64>,
    pub axis: [f64; 3],
    pub coulomb: f64,
    pub damping: f64,
    /// (leader, multiplier, offset).
    pub mimic: Option<(String, f64, f64)>,
    /// `<limit lower upper>` of a revolute or prismatic joint.
    pub limits: Option<(f64, f64)>,
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    isometry(p.xyz.0, rpy_rotation(p.rpy.0))
}

/// A link from urdf-rs's reading and its `<link>` element.
pub(super) fn link(src: &Src, node: Node, urdf: &urdf_rs::Link) -> Result<Link> {
    let (mass, com, inertia) = match src.std_child(node, "inertial") {
        Some(inertial) => mass_properties(src, inertial, &urdf.inertial)?,
        None => (0.0, Vector3::zeros(), Matrix3::zeros()),
    };
    let collisions = src
        .std_children(node, "collision")
        .zip(&urdf.collision)
        .map(|(c, uc)| Collision {
            origin: pose(&uc.origin),
            shape: shape(&uc.geometry),
            pos: Some(src.pos(c.range().start)),
        })
        .collect();
    Ok(Link {
        name: urdf.name.clone(),
        mass,
        com,
        inertia,
        collisions,
        pos: Some(src.pos(node.range().start)),
    })
}

/// Mass, centre of mass and inertia in link axes (I_link = R·I·Rᵀ, R from `<origin rpy>`).
fn mass_properties(
    src: &Src,
    node: Node,
    urdf: &urdf_rs::Inertial,
) -> Result<(f64, Vector3<f64>, Matrix3<f64>)> {
    let mass = urdf.mass.value;
    if mass <= 0.0 {
        let at = src.std_child(node, "mass").unwrap_or(node);
        return Err(src.err_attr(
            at,
            "value",
            format!("mass must be positive, got {mass}; omit <inertial> for a massless frame"),
        ));
    }
    let i = &urdf.inertia;
    let local = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    if let Err(why) = check_inertia(&local) {
        let at = src.std_child(node, "inertia").unwrap_or(node);
        return Err(src.err(at, format!("inertia is not physical: {why}")));
    }
    let frame = pose(&urdf.origin);
    let r = frame.rotation.to_rotation_matrix().into_inner();
    Ok((mass, frame.translation.vector, r * local * r.transpose()))
}

/// A rigid body's inertia about its centre of mass is positive semi-definite and its principal
/// moments obey the triangle inequality (each at most the sum of the other two).
fn check_inertia(inertia: &Matrix3<f64>) -> Result<(), String> {
    // Scaled to entries of at most 1, so that huge values cannot overflow the eigensolver.
    let scale = inertia.amax();
    if scale == 0.0 {
        return Ok(());
    }
    let Some(eigen) = SymmetricEigen::try_new(inertia / scale, f64::EPSILON, 1000) else {
        return Err("its principal moments cannot be computed".to_string());
    };
    let moments = eigen.eigenvalues;
    let tol = INERTIA_TOL * moments.iter().map(|m| m.abs()).sum::<f64>();
    let list = || {
        let m = moments * scale;
        format!("{:.6e}, {:.6e}, {:.6e}", m[0], m[1], m[2])
    };
    if moments.iter().any(|&m| m < -tol) {
        return Err(format!(
            "it is not positive semi-definite (principal moments {})",
            list()
        ));
    }
    for k in 0..3 {
        let others = moments[(k + 1) % 3] + moments[(k + 2) % 3];
        if moments[k] > others + tol {
            return Err(format!(
                "principal moments {} violate the triangle inequality (each must be at most the \
                 sum of the other two, as Ixx + Iyy >= Izz)",
                list()
            ));
        }
    }
    Ok(())
}

fn shape(geometry: &urdf_rs::Geometry) -> CollisionShape {
    match geometry {
        urdf_rs::Geometry::Box { size } => CollisionShape::Box {
            size: Vector3::from(size.0),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => CollisionShape::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => CollisionShape::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => CollisionShape::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => CollisionShape::Mesh {
            filename: filename.clone(),
            scale: scale.map_or(Vector3::repeat(1.0), |s| Vector3::from(s.0)),
        },
    }
}

/// The parts of a tree joint, from urdf-rs's reading and its `<joint>` element.
pub(super) fn tree_joint_parts(src: &Src, node: Node, urdf: &urdf_rs::Joint) -> Result<JointParts> {
    let dynamics = urdf.dynamics.clone().unwrap_or_default();
    Ok(JointParts {
        name: urdf.name.clone(),
        kind: super::check::joint_kind(src, node)?,
        parent: urdf.parent.link.clone(),
        child: urdf.child.link.clone(),
        origin: pose(&urdf.origin),
        child_origin: Isometry3::identity(),
        axis: urdf.axis.xyz.0,
        coulomb: dynamics.friction,
        damping: dynamics.damping,
        mimic: urdf.mimic.as_ref().map(|m| {
            (
                m.joint.clone(),
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0),
            )
        }),
        limits: (src.std_child(node, "limit").is_some()
            && urdf.limit.lower.is_finite()
            && urdf.limit.upper.is_finite()
            && urdf.limit.lower < urdf.limit.upper)
            .then_some((urdf.limit.lower, urdf.limit.upper)),
    })
}

/// A joint of the model from its parts: link names resolved, axis normalised, dynamics and
/// friction checked. `node` is the `<joint>` or `<tribo:loop_joint>` element.
pub(super) fn joint(
    src: &Src,
    node: Node,
    parts: JointParts,
    is_loop: bool,
    link_ids: &HashMap<String, LinkId>,
) -> Result<Joint> {
    let name = &parts.name;
    let lookup = |which: &str, link: &str| -> Result<LinkId> {
        link_ids.get(link).copied().ok_or_else(|| {
            let at = src.std_child(node, which).unwrap_or(node);
            src.err_attr(
                at,
                "link",
                format!("joint '{name}': unknown {which} link '{link}'"),
            )
        })
    };
    let parent = lookup("parent", &parts.parent)?;
    let child = lookup("child", &parts.child)?;
    if parent == child {
        let at = src.std_child(node, "child").unwrap_or(node);
        return Err(src.err(
            at,
            format!("joint '{name}' connects link '{}' to itself", parts.child),
        ));
    }
    let axis = match Unit::try_new(Vector3::from(parts.axis), ZERO_AXIS) {
        Some(axis) => axis,
        // Fixed and spherical joints have no axis; exporters often write 0 0 0 there.
        None if parts.kind.freedoms() != 1 => Vector3::x_axis(),
        None => {
            let at = src.std_child(node, "axis").unwrap_or(node);
            return Err(src.err_attr(
                at,
                "xyz",
                format!("{} joint '{name}' has a zero axis", parts.kind.name()),
            ));
        }
    };
    for (attr, value) in [("friction", parts.coulomb), ("damping", parts.damping)] {
        if value < 0.0 {
            let at = src.std_child(node, "dynamics").unwrap_or(node);
            return Err(src.err_attr(
                at,
                attr,
                format!("<dynamics> {attr} must not be negative, got {value}"),
            ));
        }
    }
    let mimic = parts.mimic.map(|(leader, multiplier, offset)| Mimic {
        leader,
        multiplier,
        offset,
        pos: src
            .std_child(node, "mimic")
            .map(|m| src.pos(m.range().start)),
    });
    Ok(Joint {
        friction: tags::friction(src, node, parts.kind, name)?,
        name: parts.name,
        kind: parts.kind,
        parent,
        child,
        origin: parts.origin,
        child_origin: parts.child_origin,
        axis,
        is_loop,
        coulomb: parts.coulomb,
        damping: parts.damping,
        mimic,
        limits: parts.limits,
        pos: Some(src.pos(node.range().start)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_checks() {
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 1.0))).is_ok());
        // A thin rod and a thin plate sit on the boundary; rounding is tolerated.
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0))).is_ok());
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(
            0.0833, 0.0833, 0.1667
        )))
        .is_ok());
        assert!(check_inertia(&Matrix3::zeros()).is_ok());
        let neg =
            check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -0.5))).unwrap_err();
        assert!(neg.contains("positive semi-definite"), "{neg}");
        let tri = check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0))).unwrap_err();
        assert!(tri.contains("triangle"), "{tri}");
        // Off-diagonal terms too large for the diagonal: an indefinite matrix.
        let off = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(check_inertia(&off).is_err());
        // Huge but finite values are judged like small ones.
        let huge = Matrix3::from_diagonal(&Vector3::new(1e308, 1e308, 1e308));
        assert!(check_inertia(&huge).is_ok());
        let huge = Matrix3::new(2.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 2.0) * 5e307;
        assert!(check_inertia(&huge).is_ok());
        assert!(check_inertia(&(off * 1e300)).is_err());
    }
}
