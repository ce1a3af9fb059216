//! Joint geometry from collision shapes, with parry3d-f64 (issue 3, item 7).
//!
//! The importer (`src/urdf/geometry.rs`) derives what primitives give without reading files: a
//! revolute joint's pin radius from a coaxial collision cylinder, a prismatic joint's reaction arm
//! from the extent of the child's primitive shapes along the axis. This module adds what needs
//! parry or mesh files, and reads a mesh only when a value needs it:
//!
//! * the **reaction arm** of a prismatic joint whose child has mesh collisions (STL or OBJ): the
//!   extent of all the child's collision shapes along the axis (meshes by their vertices);
//! * the **contact normal** of a prismatic guide where both links have collision shapes: parry's
//!   contact between the parent's and the child's shapes (meshes as their convex hulls) with the
//!   joint at its reference position 0, or, where the shapes do not touch there, at the position
//!   nearest 0 along the stroke (the URDF `<limit>`, sampled at [`STROKE_SAMPLES`] points) where
//!   they do. The child translates along the axis without turning, so a straight guide's normal
//!   is the same wherever it touches; where the stroke samples find another normal (a guide whose
//!   surfaces change along the stroke) the one nearest the reference is used and a note says so,
//!   since one constant normal is all the model takes. A contact normal ⊥ the axis makes the joint
//!   a *flat guide*: the spatial model then
//!   loads its friction with the normal force along that normal and the moment about axis × normal
//!   (the planar guide law in the plane of the axis and the normal) instead of both normal
//!   components of a round bore.
//!
//! Mesh paths: `package://name/rest` is looked up in the `--package-path name=dir` pairs, then in
//! the directories of `ROS_PACKAGE_PATH` (`dir/name/rest`); `file://` and absolute paths as they
//! are; relative paths relative to the URDF file.

use crate::error::{Error, Result};
use crate::model::{Collision, CollisionShape, JointKind, Link, Mechanism, Sourced, ValueSource};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape};
use std::path::{Path, PathBuf};

/// Where to find mesh files.
#[derive(Debug, Clone)]
pub struct GeometryOptions {
    /// `--package-path name=dir`: the directory of ROS package `name`.
    pub package_paths: Vec<(String, PathBuf)>,
    /// Also search the directories of the `ROS_PACKAGE_PATH` environment variable.
    pub use_ros_package_path: bool,
}

impl Default for GeometryOptions {
    fn default() -> Self {
        Self {
            package_paths: Vec::new(),
            use_ros_package_path: true,
        }
    }
}

impl GeometryOptions {
    /// Parses one `--package-path` value, `name=dir`.
    pub fn parse_package_path(s: &str) -> std::result::Result<(String, PathBuf), String> {
        match s.split_once('=') {
            Some((name, dir)) if !name.is_empty() && !dir.is_empty() => {
                Ok((name.to_string(), PathBuf::from(dir)))
            }
            _ => Err(format!(
                "--package-path {s}: expected NAME=DIR, e.g. my_robot_description=/path/to/it"
            )),
        }
    }
}

/// A contact normal of a prismatic guide, from geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct GuideNormal {
    /// Unit normal ⊥ the joint axis, in the parent's joint frame (from the parent's shape towards
    /// the child's).
    pub normal: Vector3<f64>,
    /// Which shapes touch, for `tribo check`.
    pub source: String,
}

/// What the geometry gave beyond the importer, per mechanism joint.
#[derive(Debug, Clone, Default)]
pub struct DerivedGeometry {
    /// Contact normals of prismatic guides (index = joint).
    pub guide_normals: Vec<Option<GuideNormal>>,
    /// Values that could not be derived, with why (the analysis goes on without them).
    pub notes: Vec<String>,
    /// Guides whose contact normal changes along the stroke (the one nearest the reference
    /// position is used), for the report's warnings.
    pub varying_normals: Vec<String>,
}

/// The file a mesh `filename` names, for a URDF at `urdf`.
pub fn resolve_mesh_path(
    filename: &str,
    urdf: &Path,
    opts: &GeometryOptions,
) -> std::result::Result<PathBuf, String> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        if let Some((_, dir)) = opts.package_paths.iter().find(|(n, _)| n == package) {
            return Ok(dir.join(inner));
        }
        if opts.use_ros_package_path {
            if let Some(paths) = std::env::var_os("ROS_PACKAGE_PATH") {
                for dir in std::env::split_paths(&paths) {
                    let candidate = dir.join(package);
                    if candidate.is_dir() {
                        return Ok(candidate.join(inner));
                    }
                }
            }
        }
        return Err(format!(
            "cannot resolve `{filename}`: package `{package}` is not given by --package-path {package}=DIR nor found in ROS_PACKAGE_PATH"
        ));
    }
    let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
    if path.is_absolute() {
        return Ok(path.to_path_buf());
    }
    Ok(urdf.parent().unwrap_or_else(|| Path::new(".")).join(path))
}

/// The vertices of a mesh file (STL or OBJ), scaled, in the mesh's frame.
pub fn load_mesh_vertices(
    path: &Path,
    scale: &Vector3<f64>,
) -> std::result::Result<Vec<Vector3<f64>>, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let points: Vec<[f64; 3]> = match ext.as_deref() {
        Some("stl") => {
            let mut file = std::fs::File::open(path)
                .map_err(|e| format!("cannot read mesh {}: {e}", path.display()))?;
            let mesh = stl_io::read_stl(&mut file)
                .map_err(|e| format!("cannot read STL mesh {}: {e}", path.display()))?;
            mesh.vertices
                .iter()
                .map(|v| [v.0[0] as f64, v.0[1] as f64, v.0[2] as f64])
                .collect()
        }
        Some("obj") => {
            let (models, _) = tobj::load_obj(path, &tobj::LoadOptions::default())
                .map_err(|e| format!("cannot read OBJ mesh {}: {e}", path.display()))?;
            models
                .iter()
                .flat_map(|m| {
                    m.mesh
                        .positions
                        .chunks_exact(3)
                        .map(|p| [p[0] as f64, p[1] as f64, p[2] as f64])
                        .collect::<Vec<_>>()
                })
                .collect()
        }
        _ => {
            return Err(format!(
                "mesh {}: only STL and OBJ meshes are read",
                path.display()
            ))
        }
    };
    if points.is_empty() {
        return Err(format!("mesh {} has no vertices", path.display()));
    }
    Ok(points
        .into_iter()
        .map(|p| Vector3::new(p[0] * scale.x, p[1] * scale.y, p[2] * scale.z))
        .collect())
}

fn to_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        to_vector(&iso.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A collision element as a parry shape in its link's frame: primitives as they are (a URDF
/// cylinder's axis is z, parry's is y), meshes as the convex hulls of their vertices.
struct LinkShape {
    /// Pose in the link frame.
    pose: Isometry3<f64>,
    shape: SharedShape,
    /// Vertices in the shape's frame, for meshes (their extent).
    vertices: Option<Vec<Vector3<f64>>>,
    what: String,
}

fn link_shapes(
    link: &Link,
    urdf: &Path,
    opts: &GeometryOptions,
) -> std::result::Result<Vec<LinkShape>, String> {
    let quarter = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    let mut out = Vec::new();
    for (k, c) in link.collisions.iter().enumerate() {
        let Collision { origin, shape, .. } = c;
        let (pose, shape, vertices, what) = match shape {
            CollisionShape::Box { size } => (
                *origin,
                SharedShape::new(Cuboid::new(to_vector(&(size * 0.5)))),
                None,
                "box",
            ),
            CollisionShape::Sphere { radius } => (
                *origin,
                SharedShape::new(Ball::new(*radius)),
                None,
                "sphere",
            ),
            CollisionShape::Cylinder { radius, length } => (
                origin * quarter,
                SharedShape::new(Cylinder::new(0.5 * length, *radius)),
                None,
                "cylinder",
            ),
            CollisionShape::Capsule { radius, length } => (
                *origin,
                SharedShape::new(Capsule::new_z(0.5 * length, *radius)),
                None,
                "capsule",
            ),
            CollisionShape::Mesh { filename, scale } => {
                let path = resolve_mesh_path(filename, urdf, opts)?;
                let v = load_mesh_vertices(&path, scale)?;
                let points: Vec<Vector> = v.iter().map(to_vector).collect();
                let hull = SharedShape::convex_hull(&points).ok_or_else(|| {
                    format!(
                        "mesh {}: no convex hull (flat or degenerate)",
                        path.display()
                    )
                })?;
                (*origin, hull, Some(v), "mesh")
            }
        };
        out.push(LinkShape {
            pose,
            shape,
            vertices,
            what: format!("{what} #{}", k + 1),
        });
    }
    Ok(out)
}

/// The extent along unit `axis` (link frame) of a link's shapes: (low, high).
fn extent_along(shapes: &[LinkShape], axis: &Vector3<f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in shapes {
        match &s.vertices {
            Some(v) => {
                for p in v {
                    let x = (s.pose * nalgebra::Point3::from(*p)).coords.dot(axis);
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
            }
            None => {
                let map = s.shape.as_support_map()?;
                let pose = to_pose(&s.pose);
                let a = to_vector(axis);
                let top = map.support_point(&pose, a);
                let bottom = map.support_point(&pose, -a);
                hi = hi.max(top.dot(a));
                lo = lo.min(bottom.dot(a));
            }
        }
    }
    (hi > lo).then_some((lo, hi))
}

/// Relative distance (of the link size) within which two shapes count as touching.
const TOUCH: f64 = 1e-3;

/// Points along a prismatic joint's stroke (its `<limit>`, ends included) at which the guide's
/// contact is also sought.
pub const STROKE_SAMPLES: usize = 9;

/// Angle (rad) beyond which two contact normals of one guide count as different.
const NORMAL_ANGLE: f64 = 1e-3;

/// Derives the reaction arms that need meshes (written into `mech`'s friction parameters) and the
/// contact normals of prismatic guides. A mesh needed for a reaction arm that cannot be read is an
/// input error naming the joint; a contact normal that cannot be derived is a note.
pub fn derive(mech: &mut Mechanism, opts: &GeometryOptions) -> Result<DerivedGeometry> {
    let urdf = mech.source.clone();
    let poses = mech.reference_poses();
    let mut out = DerivedGeometry {
        guide_normals: vec![None; mech.joints.len()],
        notes: Vec::new(),
        varying_normals: Vec::new(),
    };
    for id in 0..mech.joints.len() {
        let j = &mech.joints[id];
        if j.kind != JointKind::Prismatic {
            continue;
        }
        let Some(spec) = &j.friction else { continue };
        let child = &mech.links[j.child];
        let parent = &mech.links[j.parent];
        let has_mesh = |l: &Link| {
            l.collisions
                .iter()
                .any(|c| matches!(c.shape, CollisionShape::Mesh { .. }))
        };
        // The reaction arm, where the child has meshes and no tag gave one.
        let from_tag = matches!(
            spec.reaction_arm,
            Some(Sourced {
                source: ValueSource::Tag,
                ..
            })
        );
        if !from_tag && has_mesh(child) {
            let shapes = link_shapes(child, &urdf, opts).map_err(|m| {
                let msg = format!(
                    "prismatic joint '{}': its reaction_arm comes from link '{}''s collision geometry, which cannot be read: {m}; add reaction_arm=\"...\" to <tribo:friction>, or give the package with --package-path NAME=DIR",
                    j.name, child.name
                );
                match &spec.pos {
                    Some(p) => Error::input_at(p.clone(), msg),
                    None => Error::input(msg),
                }
            })?;
            let axis = j.child_origin.rotation * j.axis.into_inner();
            if let Some((lo, hi)) = extent_along(&shapes, &axis) {
                let used: Vec<&str> = shapes.iter().map(|s| s.what.as_str()).collect();
                let arm = Sourced {
                    value: hi - lo,
                    source: ValueSource::Geometry(format!(
                        "extent along the axis of collision {} of link {} (parry)",
                        used.join(", "),
                        child.name
                    )),
                };
                if let Some(s) = mech.joints[id].friction.as_mut() {
                    s.reaction_arm = Some(arm);
                }
            }
        }
        // The contact normal, where both links have shapes.
        let j = &mech.joints[id];
        if child.collisions.is_empty() || parent.collisions.is_empty() {
            continue;
        }
        let shapes = link_shapes(child, &urdf, opts)
            .and_then(|c| link_shapes(parent, &urdf, opts).map(|p| (p, c)));
        let (ps, cs) = match shapes {
            Ok(s) => s,
            Err(m) => {
                out.notes.push(format!(
                    "joint `{}`: no contact normal from geometry ({m}); its friction takes both normal components",
                    j.name
                ));
                continue;
            }
        };
        // The joint at position x along the axis: the child's joint frame on the parent's.
        let frame = poses[j.parent] * j.origin;
        let size = ps
            .iter()
            .chain(&cs)
            .map(|s| {
                s.pose.translation.vector.norm()
                    + s.shape.compute_local_aabb().half_extents().length()
            })
            .fold(1e-3, f64::max);
        let axis = frame.rotation * j.axis.into_inner();
        let guide_contact = |x: f64| -> Option<(Vector3<f64>, String)> {
            let child_pose = frame
                * nalgebra::Translation3::from(j.axis.into_inner() * x)
                * j.child_origin.inverse();
            let mut best: Option<(f64, Vector3<f64>, String)> = None;
            for p in &ps {
                for c in &cs {
                    let contact = parry3d_f64::query::contact(
                        &to_pose(&(poses[j.parent] * p.pose)),
                        p.shape.as_ref(),
                        &to_pose(&(child_pose * c.pose)),
                        c.shape.as_ref(),
                        TOUCH * size,
                    );
                    let Ok(Some(contact)) = contact else { continue };
                    let n = Vector3::new(contact.normal1.x, contact.normal1.y, contact.normal1.z);
                    let across = n - axis * axis.dot(&n);
                    if across.norm() < 0.5 {
                        continue; // an end stop, not a guide surface
                    }
                    if best.as_ref().is_none_or(|b| contact.dist < b.0) {
                        best = Some((
                            contact.dist,
                            across.normalize(),
                            format!(
                                "contact of collision {} of link {} with {} of link {} (parry)",
                                p.what, parent.name, c.what, child.name
                            ),
                        ));
                    }
                }
            }
            best.map(|(_, n, source)| (n, source))
        };
        // The reference position first, then along the stroke.
        let mut positions = vec![0.0];
        if let Some((lo, hi)) = j.limits {
            positions.extend(
                (0..STROKE_SAMPLES)
                    .map(|k| lo + (hi - lo) * k as f64 / (STROKE_SAMPLES - 1) as f64),
            );
        }
        let found: Vec<(f64, Vector3<f64>, String)> = positions
            .iter()
            .filter_map(|&x| guide_contact(x).map(|(n, s)| (x, n, s)))
            .collect();
        let Some((at, n, source)) = found
            .iter()
            .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
            .cloned()
        else {
            continue;
        };
        let local = frame.rotation.inverse() * n;
        let other: Vec<String> = found
            .iter()
            .filter(|(_, m, _)| m.dot(&n).clamp(-1.0, 1.0).acos() > NORMAL_ANGLE)
            .map(|(x, m, _)| {
                let m = frame.rotation.inverse() * m;
                format!("[{:.3}, {:.3}, {:.3}] at {x:.4} m", m.x, m.y, m.z)
            })
            .collect();
        if !other.is_empty() {
            out.varying_normals.push(format!(
                "joint `{}`: the guide's contact normal changes along the stroke ({}); the one at {at:.4} m, [{:.3}, {:.3}, {:.3}] in the joint frame, is used throughout",
                j.name,
                other.join(", "),
                local.x,
                local.y,
                local.z
            ));
        }
        let source = if at == 0.0 {
            source
        } else {
            format!("{source}, at joint position {at:.4} m (the shapes do not touch at 0)")
        };
        out.guide_normals[id] = Some(GuideNormal {
            normal: local,
            source,
        });
    }
    Ok(out)
}
