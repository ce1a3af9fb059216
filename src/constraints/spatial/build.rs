//! Building the spatial model from a mechanism: bodies, joint frames and rows.

use super::rows::{Equation, Row};
use super::{SpatialBody, SpatialJoint, SpatialModel};
use crate::constraints::{DriverRow, RowRange};
use crate::model::{JointId, JointKind, Mechanism};
use nalgebra::{Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};

/// A unit vector ⊥ the unit `axis`: the coordinate axis least aligned with it, made orthogonal
/// (x before y before z on ties, so the axis z gives u1 = x, u2 = y).
fn perpendicular(axis: &Vector3<f64>) -> Vector3<f64> {
    let k = axis.iamin();
    let mut e = Vector3::zeros();
    e[k] = 1.0;
    (e - axis * axis[k]).normalize()
}

/// Builds the spatial model with drivers on `driven` joints (in that order).
pub fn build(mech: &Mechanism, driven: &[JointId]) -> SpatialModel {
    let poses = mech.reference_poses();
    let mut body_of_link = vec![None; mech.links.len()];
    let mut bodies = Vec::new();
    for (id, link) in mech.links.iter().enumerate() {
        if id == mech.root {
            continue;
        }
        let r = poses[id] * Point3::from(link.com);
        let c = poses[id].rotation.quaternion().coords;
        body_of_link[id] = Some(bodies.len());
        bodies.push(SpatialBody {
            link: id,
            mass: link.mass,
            inertia: link.inertia,
            com_link: link.com,
            q0: [r.x, r.y, r.z, c[3], c[0], c[1], c[2]],
        });
    }
    // A joint frame given in a link's frame, as (origin, axes) on that link's body (relative to
    // its centre of mass), or in the world for the root.
    let on = |link: usize, frame: &Isometry3<f64>| -> (Vector3<f64>, UnitQuaternion<f64>) {
        match body_of_link[link] {
            Some(b) => (
                frame.translation.vector - bodies[b].com_link,
                frame.rotation,
            ),
            None => {
                let w = poses[link] * frame;
                (w.translation.vector, w.rotation)
            }
        }
    };
    let nb = bodies.len();
    let mut rows: Vec<Row> = Vec::new();
    let mut joints = Vec::new();
    let mut hints = 0;
    for (id, j) in mech.joints.iter().enumerate() {
        let (sp, qp) = on(j.parent, &j.origin);
        let (sc, qc) = on(j.child, &j.child_origin);
        let rp: Matrix3<f64> = qp.to_rotation_matrix().into_inner();
        let rc: Matrix3<f64> = qc.to_rotation_matrix().into_inner();
        let axis = j.axis.into_inner();
        let u1 = perpendicular(&axis);
        let u2 = axis.cross(&u1);
        let start = rows.len();
        let mut push = |equation: Equation, angle: bool, label: &str| {
            rows.push(Row {
                equation,
                angle,
                label: label.to_string(),
            })
        };
        let e = [Vector3::x(), Vector3::y(), Vector3::z()];
        let project = |x: Vector3<f64>| Equation::Project {
            joint: id,
            x: rp * x,
        };
        let rotation_rows = |push: &mut dyn FnMut(Equation, bool, &str)| {
            for (k, label) in [
                "rotation about joint x",
                "rotation about joint y",
                "rotation about joint z",
            ]
            .iter()
            .enumerate()
            {
                push(Equation::Orient { joint: id, e: e[k] }, true, label);
            }
        };
        match j.kind {
            JointKind::Spherical | JointKind::Fixed => {
                for (k, label) in [
                    "position along joint x",
                    "position along joint y",
                    "position along joint z",
                ]
                .iter()
                .enumerate()
                {
                    push(project(e[k]), false, label);
                }
                if j.kind == JointKind::Fixed {
                    rotation_rows(&mut push);
                }
            }
            JointKind::Revolute | JointKind::Continuous => {
                push(project(u1), false, "position ⊥ axis (u1)");
                push(project(u2), false, "position ⊥ axis (u2)");
                push(project(axis), false, "position along the axis");
                for (u, label) in [(u1, "rotation about u1"), (u2, "rotation about u2")] {
                    push(Equation::Orient { joint: id, e: u }, true, label);
                }
            }
            JointKind::Prismatic => {
                push(project(u1), false, "position ⊥ axis (u1)");
                push(project(u2), false, "position ⊥ axis (u2)");
                rotation_rows(&mut push);
            }
        }
        let hint = j.kind.is_rotational().then(|| {
            hints += 1;
            7 * nb + hints - 1
        });
        joints.push(SpatialJoint {
            joint: id,
            kind: j.kind,
            rows: RowRange {
                start,
                len: rows.len() - start,
            },
            parent: body_of_link[j.parent],
            child: body_of_link[j.child],
            sp,
            sc,
            rp,
            rc,
            qp,
            qc,
            axis,
            u1,
            u2,
            hint,
        });
    }
    let has_coordinate = |k: JointKind| k.is_rotational() || k == JointKind::Prismatic;
    let mut mimic_rows = Vec::new();
    for (id, j) in mech.joints.iter().enumerate() {
        let Some(mimic) = &j.mimic else { continue };
        let Some(leader) = mech.joint_id(&mimic.leader) else {
            continue;
        };
        if !has_coordinate(j.kind) || !has_coordinate(mech.joints[leader].kind) {
            continue;
        }
        mimic_rows.push((id, rows.len()));
        rows.push(Row {
            equation: Equation::Mimic {
                follower: id,
                leader,
                multiplier: mimic.multiplier,
                offset: mimic.offset,
            },
            angle: j.kind.is_rotational(),
            label: format!("mimic of `{}`", mimic.leader),
        });
    }
    let mut drivers = Vec::new();
    for &id in driven {
        if has_coordinate(mech.joints[id].kind) {
            drivers.push(DriverRow {
                joint: id,
                row: rows.len(),
            });
            rows.push(Row {
                equation: Equation::Coordinate { joint: id },
                angle: mech.joints[id].kind.is_rotational(),
                label: "driver".into(),
            });
        }
    }
    let mut length_scale: f64 = 0.0;
    for b in &bodies {
        length_scale = length_scale.max(Vector3::new(b.q0[0], b.q0[1], b.q0[2]).norm());
    }
    for j in &joints {
        length_scale = length_scale.max(j.sp.norm()).max(j.sc.norm());
    }
    if length_scale == 0.0 {
        length_scale = 1.0;
    }
    let mut model = SpatialModel {
        bodies,
        body_of_link,
        joints,
        rows,
        mimic_rows,
        drivers,
        hints,
        hints0: vec![0.0; hints],
        length_scale,
    };
    // The hints start at the joints' angles in the URDF configuration (0 for tree joints).
    let q0: Vec<f64> = model
        .bodies
        .iter()
        .flat_map(|b| b.q0)
        .chain(std::iter::repeat_n(0.0, hints))
        .collect();
    for j in &model.joints {
        if let Some(h) = j.hint {
            model.hints0[h - 7 * nb] = model.raw_angle(j, &q0);
        }
    }
    model
}

impl SpatialModel {
    /// Makes the contact normal `normal` (in the parent's joint frame, ⊥ the axis) the first
    /// direction u1 of prismatic joint `joint` (u2 = axis × u1): its two position equations become
    /// the displacements along the normal and along u2, and a guide friction law (the planar
    /// [`crate::friction::LoadLaw::Guide`]) takes its normal force along u1 and its moment about u2.
    pub fn set_guide_normal(&mut self, joint: JointId, normal: &Vector3<f64>) {
        let j = &mut self.joints[joint];
        if j.kind != JointKind::Prismatic {
            return;
        }
        let n = (normal - j.axis * j.axis.dot(normal)).normalize();
        j.u1 = n;
        j.u2 = j.axis.cross(&n);
        let (start, rp) = (j.rows.start, j.rp);
        for (k, u) in [n, j.axis.cross(&n)].into_iter().enumerate() {
            self.rows[start + k].equation = Equation::Project { joint, x: rp * u };
        }
        self.rows[start].label = "position along the contact normal".into();
        self.rows[start + 1].label = "position ⊥ axis and normal".into();
    }
}
