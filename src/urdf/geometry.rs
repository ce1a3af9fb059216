//! Friction parameters a `<tribo:friction>` leaves out, derived from collision geometry
//! (contract §1.1): a revolute joint's pin radius from a coaxial collision cylinder, a prismatic
//! joint's reaction arm from the child's extent along the axis. Mesh files are never read.

use super::source::error_at;
use crate::error::Result;
use crate::model::{CollisionShape, Joint, JointKind, Link, LinkId, Sourced, ValueSource};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};

/// A cylinder is parallel to the joint axis if the sine of the angle between them is below
/// this. It is looser than the position tolerance on purpose: URDF files commonly write a quarter
/// turn as `rpy="1.5708 0 0"`, 3.7e-6 rad off.
const PARALLEL_TOL: f64 = 1e-4;

/// A cylinder's axis passes through the joint origin if it is within this fraction of the link's
/// size of it (contract §1.1).
const THROUGH_TOL: f64 = 1e-6;

/// The smallest link size used for the tolerance, m: a link with no geometry still gets a
/// tolerance of 1 nm rather than 0.
const MIN_SIZE: f64 = 1e-3;

/// Coaxial cylinders whose radii differ by less than this (relative) agree.
const RADIUS_AGREE: f64 = 1e-9;

/// Fills in every pin radius and reaction arm the tags left out.
pub(super) fn resolve_friction(links: &[Link], joints: &mut [Joint]) -> Result<()> {
    for j in 0..joints.len() {
        let joint = &joints[j];
        let Some(spec) = &joint.friction else {
            continue;
        };
        let mut pin = None;
        if joint.kind.is_rotational() && spec.pin_radius.is_none() {
            pin = Some(pin_radius(links, joints, j).map_err(|m| error_at(&spec.pos, m))?);
        }
        let mut arm = None;
        if joint.kind == JointKind::Prismatic && spec.reaction_arm.is_none() {
            arm = reaction_arm(&links[joint.child], joint);
        }
        if let Some(spec) = joints[j].friction.as_mut() {
            spec.pin_radius = spec.pin_radius.take().or(pin);
            spec.reaction_arm = spec.reaction_arm.take().or(arm);
        }
    }
    Ok(())
}

/// The size of link `id` for tolerances: the largest distance from its origin reached by its
/// collision shapes (their bounding spheres) or by the frames of the joints on it, at least
/// [`MIN_SIZE`].
fn link_size(links: &[Link], joints: &[Joint], id: LinkId) -> f64 {
    let shapes = links[id]
        .collisions
        .iter()
        .map(|c| c.origin.translation.vector.norm() + bounding_radius(&c.shape));
    let frames = joints
        .iter()
        .flat_map(|j| [(j.parent, &j.origin), (j.child, &j.child_origin)])
        .filter(|(l, _)| *l == id)
        .map(|(_, f)| f.translation.vector.norm());
    shapes.chain(frames).fold(MIN_SIZE, f64::max)
}

fn bounding_radius(shape: &CollisionShape) -> f64 {
    match shape {
        CollisionShape::Box { size } => 0.5 * size.norm(),
        CollisionShape::Cylinder { radius, length } => radius.hypot(0.5 * length),
        CollisionShape::Capsule { radius, length } => 0.5 * length + radius,
        CollisionShape::Sphere { radius } => *radius,
        CollisionShape::Mesh { .. } => 0.0,
    }
}

/// How far a collision cylinder is from being coaxial with a joint.
struct Fit {
    link: LinkId,
    /// 1-based index among the link's collisions.
    index: usize,
    radius: f64,
    /// Sine of the angle between the cylinder's and the joint's axes.
    tilt: f64,
    /// Distance of the joint origin from the cylinder's axis, m.
    offset: f64,
    tolerance: f64,
}

impl Fit {
    fn coaxial(&self) -> bool {
        self.tilt <= PARALLEL_TOL && self.offset <= self.tolerance
    }

    fn describe(&self, links: &[Link]) -> String {
        format!(
            "collision cylinder #{} of link {}",
            self.index, links[self.link].name
        )
    }
}

/// The collision cylinders of link `id`, measured against the joint frame `frame` (in that
/// link's frame) and the joint axis `axis` (in the joint frame).
fn fits(
    links: &[Link],
    joints: &[Joint],
    id: LinkId,
    frame: &Isometry3<f64>,
    axis: &Vector3<f64>,
) -> Vec<Fit> {
    let tolerance = THROUGH_TOL * link_size(links, joints, id);
    let axis = frame.rotation * axis;
    let origin = frame.translation.vector;
    let mut out = Vec::new();
    for (k, c) in links[id].collisions.iter().enumerate() {
        let CollisionShape::Cylinder { radius, .. } = c.shape else {
            continue;
        };
        if radius <= 0.0 {
            continue;
        }
        let along = c.origin.rotation * Vector3::z();
        out.push(Fit {
            link: id,
            index: k + 1,
            radius,
            tilt: along.cross(&axis).norm(),
            offset: (origin - c.origin.translation.vector).cross(&along).norm(),
            tolerance,
        });
    }
    out
}

/// The pin radius of rotational joint `j` from a coaxial collision cylinder of its child link,
/// else of its parent link; the message says what is wrong otherwise.
fn pin_radius(links: &[Link], joints: &[Joint], j: usize) -> Result<Sourced<f64>, String> {
    let joint = &joints[j];
    let axis = joint.axis.into_inner();
    let sides = [
        (joint.child, &joint.child_origin),
        (joint.parent, &joint.origin),
    ];
    let mut all = Vec::new();
    for (link, frame) in sides {
        let fits = fits(links, joints, link, frame, &axis);
        let coaxial: Vec<&Fit> = fits.iter().filter(|f| f.coaxial()).collect();
        if let Some(first) = coaxial.first() {
            if let Some(other) = coaxial
                .iter()
                .find(|f| (f.radius - first.radius).abs() > RADIUS_AGREE * first.radius)
            {
                return Err(format!(
                    "joint '{}': {} (radius {}) and {} (radius {}) are both coaxial with the \
                     joint but disagree on the pin radius; add pin_radius=\"...\" to \
                     <tribo:friction>, or keep one coaxial collision cylinder",
                    joint.name,
                    first.describe(links),
                    first.radius,
                    other.describe(links),
                    other.radius
                ));
            }
            return Ok(Sourced {
                value: first.radius,
                source: ValueSource::Geometry(first.describe(links)),
            });
        }
        all.extend(fits);
    }
    let nearest = all
        .iter()
        .min_by(|a, b| (a.tilt + a.offset).total_cmp(&(b.tilt + b.offset)))
        .map(|f| {
            format!(
                " (the nearest, {}, is {:.3e} m from the joint origin and tilted {:.3e} rad \
                 from the axis)",
                f.describe(links),
                f.offset,
                f.tilt.min(1.0).asin()
            )
        })
        .unwrap_or_default();
    Err(format!(
        "{} joint '{}' has <tribo:friction> without pin_radius, and no collision cylinder of link \
         '{}' or '{}' is coaxial with it{nearest}; add pin_radius=\"...\" to <tribo:friction>, or \
         add a collision cylinder whose axis is the joint axis through the joint origin",
        joint.kind.name(),
        joint.name,
        links[joint.child].name,
        links[joint.parent].name
    ))
}

/// The reaction arm of prismatic joint `joint`: the extent of its child's collision primitives
/// along the axis (meshes are skipped); `None` when there are none.
fn reaction_arm(child: &Link, joint: &Joint) -> Option<Sourced<f64>> {
    let axis = joint.child_origin.rotation * joint.axis.into_inner();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut used = Vec::new();
    for (k, c) in child.collisions.iter().enumerate() {
        let Some((half, kind)) = half_extent(&c.shape, &c.origin.rotation, &axis) else {
            continue;
        };
        let mid = c.origin.translation.vector.dot(&axis);
        lo = lo.min(mid - half);
        hi = hi.max(mid + half);
        used.push(format!("{kind} #{}", k + 1));
    }
    (hi - lo > 0.0).then(|| Sourced {
        value: hi - lo,
        source: ValueSource::Geometry(format!(
            "extent along the axis of collision {} of link {}",
            used.join(", "),
            child.name
        )),
    })
}

/// Half the extent of a primitive along unit `axis` (in the link frame), and the shape's name.
fn half_extent(
    shape: &CollisionShape,
    rotation: &UnitQuaternion<f64>,
    axis: &Vector3<f64>,
) -> Option<(f64, &'static str)> {
    let local = rotation.inverse() * axis;
    match *shape {
        CollisionShape::Box { size } => Some((0.5 * size.component_mul(&local).abs().sum(), "box")),
        CollisionShape::Cylinder { radius, length } => {
            let cos = local.z.abs().min(1.0);
            Some((
                0.5 * length * cos + radius * (1.0 - cos * cos).sqrt(),
                "cylinder",
            ))
        }
        CollisionShape::Capsule { radius, length } => {
            Some((0.5 * length * local.z.abs() + radius, "capsule"))
        }
        CollisionShape::Sphere { radius } => Some((radius, "sphere")),
        CollisionShape::Mesh { .. } => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Collision;

    #[test]
    fn extents_along_an_axis() {
        let rot = UnitQuaternion::identity();
        let x = Vector3::x();
        let boxed = CollisionShape::Box {
            size: Vector3::new(0.2, 0.1, 0.05),
        };
        assert!((half_extent(&boxed, &rot, &x).unwrap().0 - 0.1).abs() < 1e-15);
        let cyl = CollisionShape::Cylinder {
            radius: 0.03,
            length: 0.5,
        };
        assert!((half_extent(&cyl, &rot, &x).unwrap().0 - 0.03).abs() < 1e-15);
        assert!((half_extent(&cyl, &rot, &Vector3::z()).unwrap().0 - 0.25).abs() < 1e-15);
        let cap = CollisionShape::Capsule {
            radius: 0.03,
            length: 0.5,
        };
        assert!((half_extent(&cap, &rot, &Vector3::z()).unwrap().0 - 0.28).abs() < 1e-15);
        // A box turned a quarter turn about z shows its y size along x.
        let quarter = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!((half_extent(&boxed, &quarter, &x).unwrap().0 - 0.05).abs() < 1e-12);
        let mesh = CollisionShape::Mesh {
            filename: "m.stl".into(),
            scale: Vector3::repeat(1.0),
        };
        assert!(half_extent(&mesh, &rot, &x).is_none());
    }

    #[test]
    fn union_of_shapes_along_the_axis() {
        let at = |x: f64, shape| Collision {
            origin: Isometry3::translation(x, 0.0, 0.0),
            shape,
            pos: None,
        };
        let link = Link {
            name: "slider".into(),
            mass: 1.0,
            com: Vector3::zeros(),
            inertia: nalgebra::Matrix3::identity(),
            collisions: vec![
                at(-0.1, CollisionShape::Sphere { radius: 0.02 }),
                at(
                    0.2,
                    CollisionShape::Box {
                        size: Vector3::new(0.1, 1.0, 1.0),
                    },
                ),
            ],
            pos: None,
        };
        let joint = Joint {
            name: "slide".into(),
            kind: JointKind::Prismatic,
            parent: 0,
            child: 1,
            origin: Isometry3::identity(),
            child_origin: Isometry3::identity(),
            axis: Vector3::x_axis(),
            is_loop: false,
            friction: None,
            coulomb: 0.0,
            damping: 0.0,
            mimic: None,
            limits: None,
            pos: None,
        };
        let arm = reaction_arm(&link, &joint).unwrap();
        assert!((arm.value - 0.37).abs() < 1e-12);
        assert_eq!(
            arm.source,
            ValueSource::Geometry(
                "extent along the axis of collision sphere #1, box #2 of link slider".into()
            )
        );
    }
}
