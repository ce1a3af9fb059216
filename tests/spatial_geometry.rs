//! Geometry from parry and mesh files (issue 3, item 7): a prismatic joint's reaction arm from a
//! mesh collision of its child (STL and OBJ, through `package://` and relative paths), the contact
//! normal of a guide from the shapes' contact, and meshes read only when a value needs them.

use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use tribo::geometry::{self, GeometryOptions};
use tribo::model::ValueSource;

/// An ASCII STL of the box [x0, x1] × [y0, y1] × [z0, z1] (12 triangles).
fn box_stl(lo: [f64; 3], hi: [f64; 3]) -> String {
    let c = |i: usize| -> [f64; 3] {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut s = String::from("solid box\n");
    for f in faces {
        for t in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
            s.push_str("facet normal 0 0 0\nouter loop\n");
            for v in t {
                let p = c(v);
                s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            s.push_str("endloop\nendfacet\n");
        }
    }
    s.push_str("endsolid box\n");
    s
}

/// The same box as an OBJ (8 vertices, 6 quads).
fn box_obj(lo: [f64; 3], hi: [f64; 3]) -> String {
    let mut s = String::new();
    for i in 0..8 {
        s.push_str(&format!(
            "v {} {} {}\n",
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] }
        ));
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        s.push_str(&format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]));
    }
    s
}

/// A rail (ground) along x and a carriage sliding on it: the carriage's collision is `mesh`, the
/// rail's a box whose top face is at z = 0; the carriage's frame sits on the rail's top.
fn guide_urdf(mesh: &str, scale: &str, rail: bool) -> String {
    let rail = if rail {
        r#"<collision><origin xyz="0 0 -0.02"/><geometry><box size="1.0 0.06 0.04"/></geometry></collision>"#
    } else {
        ""
    };
    format!(
        r#"<?xml version="1.0"?>
<robot name="guide" xmlns:tribo="urn:tribo:urdf:1">
  <link name="rail">{rail}</link>
  <link name="carriage">
    <inertial><origin xyz="0 0 0.02"/><mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><geometry><mesh filename="{mesh}" scale="{scale}"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="rail"/><child link="carriage"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="1"/>
    <tribo:friction mu="0.2"/>
  </joint>
</robot>
"#
    )
}

struct Case {
    _dir: tempfile::TempDir,
    urdf: PathBuf,
    package: PathBuf,
}

/// Writes the URDF in a temporary directory with the carriage's meshes in `pkg/meshes/`.
fn case(urdf_text: &str) -> Case {
    let dir = tempfile::tempdir().unwrap();
    let package = dir.path().join("pkg");
    std::fs::create_dir_all(package.join("meshes")).unwrap();
    // A carriage 0.12 m long, sitting on z = 0.
    let (lo, hi) = ([-0.06, -0.03, 0.0], [0.06, 0.03, 0.04]);
    std::fs::write(package.join("meshes/carriage.stl"), box_stl(lo, hi)).unwrap();
    std::fs::write(package.join("meshes/carriage.obj"), box_obj(lo, hi)).unwrap();
    let urdf = dir.path().join("guide.urdf");
    std::fs::write(&urdf, urdf_text).unwrap();
    Case {
        _dir: dir,
        urdf,
        package,
    }
}

fn options(package: &Path) -> GeometryOptions {
    GeometryOptions {
        package_paths: vec![("guide_description".into(), package.to_path_buf())],
        use_ros_package_path: false,
    }
}

#[test]
fn reaction_arm_from_a_mesh_through_package_and_relative_paths() {
    for (mesh, scale, want) in [
        (
            "package://guide_description/meshes/carriage.stl",
            "1 1 1",
            0.12,
        ),
        (
            "package://guide_description/meshes/carriage.obj",
            "1 1 1",
            0.12,
        ),
        ("pkg/meshes/carriage.stl", "2 1 1", 0.24),
        ("pkg/meshes/carriage.obj", "0.5 1 1", 0.06),
    ] {
        let c = case(&guide_urdf(mesh, scale, false));
        let mut mech = tribo::urdf::read_urdf(&c.urdf).unwrap();
        // The importer leaves the arm to the geometry module (it reads no meshes).
        assert!(mech.joints[0]
            .friction
            .as_ref()
            .unwrap()
            .reaction_arm
            .is_none());
        geometry::derive(&mut mech, &options(&c.package)).unwrap();
        let arm = mech.joints[0]
            .friction
            .as_ref()
            .unwrap()
            .reaction_arm
            .clone()
            .expect("a reaction arm from the mesh");
        // Mesh files store single-precision vertices.
        assert!((arm.value - want).abs() < 1e-6, "{mesh}: {}", arm.value);
        match arm.source {
            ValueSource::Geometry(s) => assert!(s.contains("mesh #1 of link carriage"), "{s}"),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn a_needed_mesh_that_is_missing_is_an_error_naming_the_joint_and_the_fixes() {
    let c = case(&guide_urdf(
        "package://guide_description/meshes/nowhere.stl",
        "1 1 1",
        false,
    ));
    let mut mech = tribo::urdf::read_urdf(&c.urdf).unwrap();
    let e = geometry::derive(&mut mech, &options(&c.package))
        .unwrap_err()
        .to_string();
    for word in [
        "slide",
        "carriage",
        "nowhere.stl",
        "reaction_arm",
        "--package-path",
    ] {
        assert!(e.contains(word), "`{word}` missing: {e}");
    }
    // An unknown package says how to give it.
    let c = case(&guide_urdf("package://elsewhere/m.stl", "1 1 1", false));
    let mut mech = tribo::urdf::read_urdf(&c.urdf).unwrap();
    let e = geometry::derive(&mut mech, &options(&c.package))
        .unwrap_err()
        .to_string();
    assert!(e.contains("--package-path elsewhere=DIR"), "{e}");
}

#[test]
fn meshes_nothing_needs_are_never_read() {
    // A tagged reaction arm: the (absent) mesh is not needed.
    let text = guide_urdf(
        "package://guide_description/meshes/nowhere.stl",
        "1 1 1",
        false,
    )
    .replace("mu=\"0.2\"", "mu=\"0.2\" reaction_arm=\"0.1\"");
    let c = case(&text);
    let mut mech = tribo::urdf::read_urdf(&c.urdf).unwrap();
    geometry::derive(&mut mech, &options(&c.package)).unwrap();
    let arm = mech.joints[0]
        .friction
        .as_ref()
        .unwrap()
        .reaction_arm
        .clone();
    assert_eq!(arm.unwrap().value, 0.1);
    // The arm with its absent forearm meshes analyses (robots/arm6.urdf).
    let mut arm6 = tribo::urdf::read_urdf(Path::new("robots/arm6.urdf")).unwrap();
    geometry::derive(&mut arm6, &GeometryOptions::default()).unwrap();
}

#[test]
fn guide_contact_normal_from_the_shapes() {
    let c = case(&guide_urdf(
        "package://guide_description/meshes/carriage.stl",
        "1 1 1",
        true,
    ));
    let mut mech = tribo::urdf::read_urdf(&c.urdf).unwrap();
    let derived = geometry::derive(&mut mech, &options(&c.package)).unwrap();
    let n = derived.guide_normals[0]
        .as_ref()
        .expect("the carriage sits on the rail");
    // From the rail up into the carriage, ⊥ the axis.
    assert!((n.normal - Vector3::z()).norm() < 1e-6, "{:?}", n.normal);
    assert!(n.source.contains("box #1 of link rail"), "{}", n.source);
    // The spatial model then takes the flat-guide law along the normal.
    let model = tribo::scene::spatial_model(&mech, &[], &derived);
    assert!((model.joints[0].u1 - Vector3::z()).norm() < 1e-6);
    assert!((model.joints[0].u2 - Vector3::x().cross(&Vector3::z())).norm() < 1e-6);
    // Without the package the normal is not derived, but the reaction arm is needed: an error.
    let mut mech = tribo::urdf::read_urdf(&c.urdf).unwrap();
    assert!(geometry::derive(
        &mut mech,
        &GeometryOptions {
            package_paths: vec![],
            use_ros_package_path: false
        }
    )
    .is_err());
}

#[test]
fn mesh_paths_resolve() {
    let urdf = Path::new("/robots/r/robot.urdf");
    let opts = GeometryOptions {
        package_paths: vec![("pkg".into(), PathBuf::from("/opt/pkg"))],
        use_ros_package_path: false,
    };
    let r = |f: &str| geometry::resolve_mesh_path(f, urdf, &opts);
    assert_eq!(
        r("package://pkg/meshes/a.stl").unwrap(),
        Path::new("/opt/pkg/meshes/a.stl")
    );
    assert_eq!(
        r("meshes/a.stl").unwrap(),
        Path::new("/robots/r/meshes/a.stl")
    );
    assert_eq!(r("file:///abs/a.obj").unwrap(), Path::new("/abs/a.obj"));
    assert!(r("package://other/a.stl").is_err());
    assert_eq!(
        GeometryOptions::parse_package_path("a=/b").unwrap(),
        ("a".to_string(), PathBuf::from("/b"))
    );
    assert!(GeometryOptions::parse_package_path("nonsense").is_err());
}

/// A carriage (a 0.12 × 0.06 × 0.04 m box sitting on z = 0) on a prismatic joint along x with a
/// ±0.4 m stroke, over the given rail collisions.
fn stroke_urdf(rail: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="stroke" xmlns:tribo="urn:tribo:urdf:1">
  <link name="rail">{rail}</link>
  <link name="carriage">
    <inertial><origin xyz="0 0 0.02"/><mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 0.02"/><geometry><box size="0.12 0.06 0.04"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="rail"/><child link="carriage"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="1"/>
    <tribo:friction mu="0.2"/>
  </joint>
</robot>
"#
    )
}

fn derive_stroke(rail: &str) -> geometry::DerivedGeometry {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("stroke.urdf");
    std::fs::write(&path, stroke_urdf(rail)).unwrap();
    let mut mech = tribo::urdf::read_urdf(&path).unwrap();
    assert_eq!(mech.joints[0].limits, Some((-0.4, 0.4)));
    geometry::derive(&mut mech, &GeometryOptions::default()).unwrap()
}

#[test]
fn guide_contact_normal_along_the_stroke() {
    // The rail only beyond x = 0.25: no contact at the reference position, the nearest stroke
    // sample with one is 0.2 m (the carriage then spans 0.14…0.26 m).
    let d = derive_stroke(
        r#"<collision><origin xyz="0.4 0 -0.02"/><geometry><box size="0.3 0.06 0.04"/></geometry></collision>"#,
    );
    let n = d.guide_normals[0].as_ref().expect("found along the stroke");
    assert!((n.normal - Vector3::z()).norm() < 1e-6, "{:?}", n.normal);
    assert!(
        n.source.contains("at joint position 0.2000 m"),
        "{}",
        n.source
    );
    assert!(d.varying_normals.is_empty(), "{:?}", d.varying_normals);
    // A rail under the reference position and a side wall at the far end: the normal at the
    // reference (+z) is used, and the change along the stroke (−y at the wall) is noted.
    let d = derive_stroke(concat!(
        r#"<collision><origin xyz="0 0 -0.02"/><geometry><box size="0.2 0.06 0.04"/></geometry></collision>"#,
        r#"<collision><origin xyz="0.4 0.05 0.02"/><geometry><box size="0.2 0.04 0.04"/></geometry></collision>"#
    ));
    let n = d.guide_normals[0]
        .as_ref()
        .expect("the carriage sits on the rail");
    assert!((n.normal - Vector3::z()).norm() < 1e-6, "{:?}", n.normal);
    assert!(!n.source.contains("joint position"), "{}", n.source);
    assert_eq!(d.varying_normals.len(), 1, "{:?}", d.varying_normals);
    let note = &d.varying_normals[0];
    assert!(
        note.contains("`slide`") && note.contains("[0.000, -1.000, 0.000] at 0.4000 m"),
        "{note}"
    );
    // No contact anywhere along the stroke: no normal.
    let d = derive_stroke(
        r#"<collision><origin xyz="0 0 -0.5"/><geometry><box size="0.2 0.06 0.04"/></geometry></collision>"#,
    );
    assert!(d.guide_normals[0].is_none());
}
