//! Building the planar model from a mechanism: finding the plane, the bodies and the joint rows.

use super::equations::{coordinate_row, Coordinate, Row, RowBlock};
use super::{PlanarBody, PlanarJoint, PlanarModel, PlaneFrame};
use crate::constraints::DriverRow;
use crate::constraints::RowRange;
use crate::model::{Joint, JointId, JointKind, Mechanism};
use nalgebra::{Isometry3, Matrix3, Vector2, Vector3};

/// Tolerance on unit vectors for "parallel" and "perpendicular".
const AXIS_TOL: f64 = 1e-9;

/// Why a mechanism is not planar: the first joint that breaks the plane.
#[derive(Debug, Clone, PartialEq)]
pub struct NotPlanar {
    /// The joint, if one is to blame.
    pub joint: Option<JointId>,
    /// What makes it non-planar.
    pub reason: String,
}

/// World frames of a joint at the URDF configuration: (on the parent, on the child).
fn joint_frames(joint: &Joint, poses: &[Isometry3<f64>]) -> (Isometry3<f64>, Isometry3<f64>) {
    (
        poses[joint.parent] * joint.origin,
        poses[joint.child] * joint.child_origin,
    )
}

/// Finds the plane of motion, or says which joint makes the mechanism spatial.
pub fn detect_plane(mech: &Mechanism) -> Result<PlaneFrame, NotPlanar> {
    let poses = mech.reference_poses();
    let not = |id: JointId, reason: String| NotPlanar {
        joint: Some(id),
        reason,
    };
    let mut normal: Option<Vector3<f64>> = None;
    for (id, j) in mech.joints.iter().enumerate() {
        if j.kind == JointKind::Spherical {
            return Err(not(id, format!("joint `{}` is spherical", j.name)));
        }
        if j.kind.is_rotational() {
            let (pf, cf) = joint_frames(j, &poses);
            let a = pf.rotation * j.axis.into_inner();
            let n = *normal.get_or_insert(a);
            if n.cross(&a).norm() > AXIS_TOL {
                return Err(not(
                    id,
                    format!(
                        "the axis of revolute joint `{}` is not parallel to the others",
                        j.name
                    ),
                ));
            }
            let ac = cf.rotation * j.axis.into_inner();
            if j.is_loop && ac.cross(&a).norm() > AXIS_TOL {
                return Err(not(
                    id,
                    format!(
                        "loop joint `{}` has its parent and child axes out of parallel",
                        j.name
                    ),
                ));
            }
        }
    }
    let prismatic: Vec<(JointId, Vector3<f64>)> = mech
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.kind == JointKind::Prismatic)
        .map(|(id, j)| {
            (
                id,
                poses[j.parent].rotation * (j.origin.rotation * j.axis.into_inner()),
            )
        })
        .collect();
    let n = match normal {
        Some(n) => n,
        None => {
            // No revolute joint: the prismatic axes fix the plane (any plane holding them).
            let mut n = Vector3::z();
            if let Some((_, a)) = prismatic.first() {
                if let Some((_, b)) = prismatic.iter().find(|(_, b)| a.cross(b).norm() > AXIS_TOL) {
                    n = a.cross(b).normalize();
                } else if a.dot(&n).abs() > AXIS_TOL {
                    n = a.cross(&Vector3::x());
                    if n.norm() < 0.5 {
                        n = a.cross(&Vector3::y());
                    }
                    n = n.normalize();
                }
            }
            n
        }
    };
    for &(id, a) in &prismatic {
        if a.dot(&n).abs() > AXIS_TOL {
            return Err(not(
                id,
                format!(
                    "the axis of prismatic joint `{}` is not in the plane of the revolute joints",
                    mech.joints[id].name
                ),
            ));
        }
    }
    let frame = plane_frame(n);
    // Frames that a loop joint must align (prismatic, fixed) may differ only by a turn about n.
    for (id, j) in mech.joints.iter().enumerate() {
        if j.is_loop && matches!(j.kind, JointKind::Prismatic | JointKind::Fixed) {
            let (pf, cf) = joint_frames(j, &poses);
            let w = cf.rotation.to_rotation_matrix() * pf.rotation.to_rotation_matrix().inverse();
            if (w * frame.n - frame.n).norm() > AXIS_TOL {
                return Err(not(
                    id,
                    format!(
                        "the frames of loop joint `{}` differ by a rotation out of the plane",
                        j.name
                    ),
                ));
            }
        }
    }
    Ok(frame)
}

/// A right-handed basis with the given normal; n's largest component is made positive and e1 is
/// the world axis closest to the plane, so a mechanism in the xy plane keeps x and y.
fn plane_frame(n: Vector3<f64>) -> PlaneFrame {
    let mut n = n.normalize();
    let k = n.iamax();
    if n[k] < 0.0 {
        n = -n;
    }
    let candidates = [Vector3::x(), Vector3::y(), Vector3::z()];
    // The first world axis with the largest projection on the plane (x before y before z).
    let e1 = candidates
        .iter()
        .map(|c| c - n * n.dot(c))
        .fold(Vector3::zeros(), |best: Vector3<f64>, v| {
            if v.norm() > best.norm() + 1e-12 {
                v
            } else {
                best
            }
        })
        .normalize();
    let e2 = n.cross(&e1);
    PlaneFrame { e1, e2, n }
}

/// Angle of a rotation about n (assumed to be one).
fn angle_about(frame: &PlaneFrame, w: &Matrix3<f64>) -> f64 {
    let we1 = w * frame.e1;
    we1.dot(&frame.e2).atan2(we1.dot(&frame.e1))
}

/// Builds the planar model with drivers on `driven` joints (in that order).
pub fn build(mech: &Mechanism, frame: PlaneFrame, driven: &[JointId]) -> PlanarModel {
    let poses = mech.reference_poses();
    let mut body_of_link = vec![None; mech.links.len()];
    let mut bodies = Vec::new();
    for (id, link) in mech.links.iter().enumerate() {
        if id == mech.root {
            continue;
        }
        let rot0 = poses[id].rotation.to_rotation_matrix().into_inner();
        let com_world = poses[id] * nalgebra::Point3::from(link.com);
        let inertia_world = rot0 * link.inertia * rot0.transpose();
        let c = com_world.coords;
        body_of_link[id] = Some(bodies.len());
        bodies.push(PlanarBody {
            link: id,
            mass: link.mass,
            inertia: frame.n.dot(&(inertia_world * frame.n)),
            inertia_world,
            com_link: link.com,
            rot0,
            z: frame.n.dot(&c),
            q0: [frame.e1.dot(&c), frame.e2.dot(&c), 0.0],
        });
    }
    // Body-fixed planar vector of a link-frame point.
    let local = |link: usize, p: &Vector3<f64>| -> Vector2<f64> {
        match body_of_link[link] {
            Some(b) => bodies[b].local(&frame, p),
            None => frame.to_plane(&(poses[link] * nalgebra::Point3::from(*p)).coords),
        }
    };
    let mut rows = Vec::new();
    let mut joints = Vec::new();
    for (id, j) in mech.joints.iter().enumerate() {
        let (pf, cf) = joint_frames(j, &poses);
        let (i, c) = (body_of_link[j.parent], body_of_link[j.child]);
        let sp = local(j.parent, &j.origin.translation.vector);
        let sc = local(j.child, &j.child_origin.translation.vector);
        let w = cf.rotation.to_rotation_matrix().into_inner()
            * pf.rotation.to_rotation_matrix().into_inner().transpose();
        let beta = angle_about(&frame, &w);
        let axis_world = pf.rotation * j.axis.into_inner();
        let start = rows.len();
        let mut sigma = 0.0;
        let mut u = Vector2::zeros();
        let mut coordinate = None;
        match j.kind {
            JointKind::Revolute | JointKind::Continuous => {
                sigma = axis_world.dot(&frame.n).signum();
                for axis in 0..2 {
                    rows.push(Row::Coincident {
                        axis,
                        i,
                        si: sp,
                        j: c,
                        sj: sc,
                    });
                }
                coordinate = Some(Coordinate::Angle {
                    i,
                    j: c,
                    sigma,
                    offset: sigma * beta,
                });
            }
            JointKind::Prismatic => {
                // The axis, body-fixed in the parent (its rotation is φ_i = 0 at the reference).
                u = frame.to_plane(&axis_world).normalize();
                let w_perp = super::perp(u);
                rows.push(Row::Projection {
                    i,
                    si: sp,
                    w: w_perp,
                    j: c,
                    sj: sc,
                    offset: 0.0,
                });
                rows.push(Row::Angle {
                    i,
                    j: c,
                    sigma: 1.0,
                    offset: beta,
                });
                coordinate = Some(Coordinate::Slide {
                    i,
                    si: sp,
                    u,
                    j: c,
                    sj: sc,
                    offset: 0.0,
                });
            }
            JointKind::Fixed => {
                for axis in 0..2 {
                    rows.push(Row::Coincident {
                        axis,
                        i,
                        si: sp,
                        j: c,
                        sj: sc,
                    });
                }
                rows.push(Row::Angle {
                    i,
                    j: c,
                    sigma: 1.0,
                    offset: beta,
                });
            }
            JointKind::Spherical => unreachable!("detect_plane refuses spherical joints"),
        }
        joints.push(PlanarJoint {
            joint: id,
            kind: j.kind,
            rows: RowRange {
                start,
                len: rows.len() - start,
            },
            parent: i,
            child: c,
            sp,
            sc,
            sigma,
            u,
            coordinate,
        });
    }
    let mut mimic_rows = Vec::new();
    for (id, j) in mech.joints.iter().enumerate() {
        let Some(mimic) = &j.mimic else { continue };
        let Some(leader) = mech.joint_id(&mimic.leader) else {
            continue;
        };
        let (Some(cf), Some(cl)) = (&joints[id].coordinate, &joints[leader].coordinate) else {
            continue;
        };
        mimic_rows.push((id, rows.len()));
        rows.push(Row::Sum(vec![
            (1.0, coordinate_row(cf)),
            (-mimic.multiplier, coordinate_row(cl)),
            (1.0, Row::Constant(-mimic.offset)),
        ]));
    }
    let mut drivers = Vec::new();
    for &id in driven {
        if let Some(cd) = &joints[id].coordinate {
            drivers.push(DriverRow {
                joint: id,
                row: rows.len(),
            });
            rows.push(coordinate_row(cd));
        }
    }
    let mut length_scale: f64 = 0.0;
    for b in &bodies {
        length_scale = length_scale.max(b.q0[0].hypot(b.q0[1]));
    }
    for j in &joints {
        length_scale = length_scale.max(j.sp.norm()).max(j.sc.norm());
    }
    if length_scale == 0.0 {
        length_scale = 1.0;
    }
    PlanarModel {
        frame,
        bodies,
        body_of_link,
        joints,
        plan: RowBlock::plan(&rows),
        rows,
        mimic_rows,
        drivers,
        length_scale,
    }
}

#[cfg(test)]
mod tests {
    use super::plane_frame;
    use nalgebra::Vector3;

    #[test]
    fn plane_frame_keeps_world_x_and_y_for_a_mechanism_in_the_xy_plane() {
        // Regression: ties between candidate axes once picked y as e1, rotating plane coordinates.
        for n in [Vector3::z(), -Vector3::z()] {
            let f = plane_frame(n);
            assert_eq!(f.e1, Vector3::x());
            assert_eq!(f.e2, Vector3::y());
            assert_eq!(f.n, Vector3::z());
        }
    }

    #[test]
    fn plane_frame_is_right_handed_for_a_tilted_normal() {
        let f = plane_frame(Vector3::new(0.3, -0.2, 0.9));
        assert!((f.e1.cross(&f.e2) - f.n).norm() < 1e-12);
        assert!(f.e1.dot(&f.n).abs() < 1e-12);
    }
}
