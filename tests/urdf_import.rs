//! URDF import: the model read from a good file, and one test per validation, each checking the
//! exact `file:line:col` of the message, its key words and the exit code.

use approx::assert_relative_eq;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::path::Path;
use tribo::model::{FrictionLaw, JointKind, Mechanism, ValueSource};
use tribo::urdf::{parse_urdf, read_urdf};

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/urdf")
        .join(name)
}

/// A `<robot>` whose body lines start at line 2, so positions can be read off the test.
fn robot(lines: &[&str]) -> String {
    let mut text = String::from(r#"<robot name="t" xmlns:tribo="urn:tribo:urdf:1">"#);
    for line in lines {
        text.push('\n');
        text.push_str(line);
    }
    text.push_str("\n</robot>\n");
    text
}

fn parse(text: &str) -> tribo::Result<Mechanism> {
    parse_urdf(text, Path::new("t.urdf"))
}

/// Asserts that `text` fails at `line:col` with a message holding every one of `words`.
#[track_caller]
fn fails_at(text: &str, line_col: &str, words: &[&str]) {
    let err = parse(text).expect_err("the URDF should be refused");
    assert_eq!(err.exit_code(), 2, "{err}");
    let msg = err.to_string();
    let prefix = format!("t.urdf:{line_col}: ");
    assert!(
        msg.starts_with(&prefix),
        "expected the prefix {prefix:?} in: {msg}\n--- in ---\n{text}"
    );
    for word in words {
        assert!(msg.contains(word), "expected {word:?} in: {msg}");
    }
}

const A: &str = r#"<link name="a"/>"#;
const B: &str = r#"<link name="b"/>"#;
const C: &str = r#"<link name="c"/>"#;
const PARENT_A: &str = r#"  <parent link="a"/>"#;
const CHILD_B: &str = r#"  <child link="b"/>"#;
const AXIS_Z: &str = r#"  <axis xyz="0 0 1"/>"#;
const END: &str = "</joint>";
const END_LOOP: &str = "</tribo:loop_joint>";

// ---------------------------------------------------------------------------------------------
// A good model

#[test]
fn slider_crank_imports() {
    let path = fixture("slider_crank.urdf");
    let m = read_urdf(&path).expect("the fixture is valid");
    assert_eq!(m.name, "slider_crank");
    assert_eq!(m.source, path);
    let names: Vec<&str> = m.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["ground", "crank", "rod", "piston"]);
    assert_eq!(m.root, 0);

    // Masses, centres of mass, inertia in link axes.
    let ground = &m.links[0];
    assert_eq!(ground.mass, 0.0);
    assert_eq!(ground.inertia, Matrix3::zeros());
    let crank = &m.links[1];
    assert_relative_eq!(crank.mass, 2.26);
    assert_relative_eq!(crank.com, Vector3::new(0.0381, 0.0, 0.0));
    assert_relative_eq!(
        crank.inertia,
        Matrix3::from_diagonal(&Vector3::new(7.0625e-4, 0.00544, 0.00544))
    );
    let rod = &m.links[2];
    assert_relative_eq!(rod.mass, 3.36);
    // rpy = (0, 0, pi/2) turns the principal axes: ixx and iyy swap in link axes.
    assert_relative_eq!(
        rod.inertia,
        Matrix3::from_diagonal(&Vector3::new(1.05e-3, 0.048, 0.048)),
        epsilon = 1e-15
    );
    assert_eq!(rod.collisions.len(), 3);
    assert_relative_eq!(m.links[3].mass, 2.72);
    assert_eq!(m.links[3].com, Vector3::zeros());

    // Joints: tree joints in file order, then the loop joint.
    let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["crank_joint", "crank_pin", "slider", "piston_pin"]);
    let kinds: Vec<JointKind> = m.joints.iter().map(|j| j.kind).collect();
    use JointKind::*;
    assert_eq!(kinds, [Continuous, Continuous, Prismatic, Revolute]);
    let loops: Vec<bool> = m.joints.iter().map(|j| j.is_loop).collect();
    assert_eq!(loops, [false, false, false, true]);
    let ends: Vec<(usize, usize)> = m.joints.iter().map(|j| (j.parent, j.child)).collect();
    assert_eq!(ends, [(0, 1), (1, 2), (0, 3), (2, 3)]);

    let crank_pin = &m.joints[1];
    assert_relative_eq!(
        crank_pin.origin.translation.vector,
        Vector3::new(0.0762, 0.0, 0.0)
    );
    // "0 0 2" is normalised.
    assert_relative_eq!(crank_pin.axis.into_inner(), Vector3::z());
    assert_eq!(crank_pin.child_origin, nalgebra::Isometry3::identity());
    let slider = &m.joints[2];
    assert_relative_eq!(slider.axis.into_inner(), Vector3::x());
    assert_relative_eq!(slider.coulomb, 1.5);
    assert_relative_eq!(slider.damping, 0.2);
    let pin = &m.joints[3];
    assert_relative_eq!(pin.origin.translation.vector, Vector3::new(0.286, 0.0, 0.0));
    assert_eq!(pin.coulomb, 0.0);

    // Reference poses: the loop closes at the written configuration.
    let poses = m.reference_poses();
    let rod_end = poses[2] * pin.origin;
    let piston_end = poses[3] * pin.child_origin;
    assert_relative_eq!(
        rod_end.translation.vector,
        piston_end.translation.vector,
        epsilon = 1e-12
    );

    // Friction: values and where they came from.
    let f = m.joints[0].friction.as_ref().unwrap();
    assert_eq!(f.mu, 0.3);
    assert_eq!(f.law, FrictionLaw::FrictionCircle);
    let r = f.pin_radius.as_ref().unwrap();
    assert_eq!(r.value, 0.02);
    assert_eq!(
        r.source,
        ValueSource::Geometry("collision cylinder #1 of link crank".into())
    );
    assert_eq!(
        f.pos.as_ref().unwrap().to_string(),
        format!("{}:56:5", path.display())
    );

    let f = m.joints[1].friction.as_ref().unwrap();
    assert_eq!(f.law, FrictionLaw::Linear);
    assert_eq!(f.preload, 0.5);
    assert_eq!(f.stiction_velocity, 0.01);
    let r = f.pin_radius.as_ref().unwrap();
    assert_eq!(r.value, 0.0125);
    assert_eq!(
        r.source,
        ValueSource::Geometry("collision cylinder #2 of link rod".into())
    );

    let f = m.joints[2].friction.as_ref().unwrap();
    assert_eq!(f.mu, 0.1);
    assert!(f.pin_radius.is_none());
    let arm = f.reaction_arm.as_ref().unwrap();
    assert_relative_eq!(arm.value, 0.1);
    assert_eq!(
        arm.source,
        ValueSource::Geometry("extent along the axis of collision box #1 of link piston".into())
    );

    let f = m.joints[3].friction.as_ref().unwrap();
    assert_eq!(f.mu, 0.25);
    assert_eq!(f.thrust_radius, 0.015);
    assert_eq!(f.bending_arm, Some(0.04));
    let r = f.pin_radius.as_ref().unwrap();
    assert_eq!(r.value, 0.01);
    assert_eq!(
        r.source,
        ValueSource::Geometry("collision cylinder #3 of link rod".into())
    );

    // Positions of elements.
    assert_eq!(
        m.links[1].pos.as_ref().unwrap().to_string(),
        format!("{}:7:3", path.display())
    );
    assert_eq!(
        m.joints[3].pos.as_ref().unwrap().to_string(),
        format!("{}:78:3", path.display())
    );
}

#[test]
fn the_robots_of_the_repository_import() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    for name in ["slider_crank.urdf", "four_bar.urdf"] {
        let m = read_urdf(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.joints.iter().filter(|j| j.is_loop).count(), 1, "{name}");
        for j in &m.joints {
            let f = j.friction.as_ref().unwrap();
            if j.kind.is_rotational() {
                assert_eq!(f.pin_radius.as_ref().unwrap().source, ValueSource::Tag);
            }
        }
    }
}

#[test]
fn rpy_is_yaw_pitch_roll_about_fixed_axes() {
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="fixed">"#,
        PARENT_A,
        CHILD_B,
        r#"  <origin xyz="1 2 3" rpy="0.3 -0.7 1.9"/>"#,
        END,
    ]);
    let m = parse(&text).unwrap();
    let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.9)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.7)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
    let origin = m.joints[0].origin;
    assert_relative_eq!(
        origin.rotation.to_rotation_matrix(),
        expected,
        epsilon = 1e-14
    );
    assert_relative_eq!(origin.translation.vector, Vector3::new(1.0, 2.0, 3.0));
    let direct = Rotation3::from_euler_angles(0.3, -0.7, 1.9);
    assert_relative_eq!(direct, expected, epsilon = 1e-14);
}

#[test]
fn quat_xyzw_of_urdf_1_1_matches_rpy_in_tree_and_loop_joints() {
    let q = nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.7, 1.9);
    let quat = format!("{} {} {} {}", q.i, q.j, q.k, q.w);
    let origin = format!(r#"  <origin xyz="0 0 0" quat_xyzw="{quat}"/>"#);
    let child_origin = format!(r#"  <tribo:child_origin quat_xyzw="{quat}"/>"#);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        &origin,
        END,
        r#"<tribo:loop_joint name="l" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        &child_origin,
        END_LOOP,
    ])
    .replacen("<robot ", r#"<robot version="1.1" "#, 1);
    let m = parse(&text).unwrap();
    assert_relative_eq!(m.joints[0].origin.rotation, q, epsilon = 1e-12);
    assert_relative_eq!(m.joints[1].child_origin.rotation, q, epsilon = 1e-12);
}

#[test]
fn loop_joint_defaults_and_child_origin() {
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        AXIS_Z,
        END,
        r#"<tribo:loop_joint name="l" type="spherical">"#,
        PARENT_A,
        CHILD_B,
        r#"  <origin xyz="0.5 0 0"/>"#,
        r#"  <tribo:child_origin xyz="0 0.5 0" rpy="0 0 1"/>"#,
        r#"  <tribo:friction mu="0.1" ball_radius="0.01" preload="0.2"/>"#,
        END_LOOP,
    ]);
    let m = parse(&text).unwrap();
    let l = &m.joints[1];
    assert!(l.is_loop);
    assert_eq!(l.kind, JointKind::Spherical);
    assert_relative_eq!(l.axis.into_inner(), Vector3::x());
    assert_relative_eq!(
        l.child_origin.translation.vector,
        Vector3::new(0.0, 0.5, 0.0)
    );
    assert_relative_eq!(l.child_origin.rotation.angle(), 1.0, epsilon = 1e-14);
    let f = l.friction.as_ref().unwrap();
    assert_eq!(f.ball_radius, Some(0.01));
    assert_eq!(f.preload, 0.2);
    assert!(f.pin_radius.is_none());
    // A plain joint without <axis> has URDF's default axis.
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
    ]);
    assert_relative_eq!(
        parse(&text).unwrap().joints[0].axis.into_inner(),
        Vector3::x()
    );
}

#[test]
fn mimic_is_read() {
    let text = robot(&[
        A,
        B,
        C,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
        r#"<joint name="k" type="revolute">"#,
        r#"  <parent link="b"/>"#,
        r#"  <child link="c"/>"#,
        r#"  <mimic joint="j" multiplier="-2"/>"#,
        END,
    ]);
    let m = parse(&text).unwrap();
    let mimic = m.joints[1].mimic.as_ref().unwrap();
    assert_eq!(
        (mimic.leader.as_str(), mimic.multiplier, mimic.offset),
        ("j", -2.0, 0.0)
    );
    assert_eq!(mimic.pos.as_ref().unwrap().to_string(), "t.urdf:12:3");
}

#[test]
fn root_need_not_come_first_and_world_links_are_massless() {
    let text = robot(&[
        B,
        r#"<link name="world"/>"#,
        r#"<joint name="j" type="fixed">"#,
        r#"  <parent link="world"/>"#,
        r#"  <child link="b"/>"#,
        r#"  <axis xyz="0 0 0"/>"#,
        END,
    ]);
    let m = parse(&text).unwrap();
    assert_eq!(m.links[m.root].name, "world");
    assert_eq!(m.joints[0].kind, JointKind::Fixed);
}

// ---------------------------------------------------------------------------------------------
// Geometry-derived friction parameters

/// A revolute joint a→b about `axis` with origin `origin`, friction without pin_radius, and the
/// given collision lines on link b (line 2 is link a).
fn pin_case(b_collisions: &[&str], a_collisions: &[&str]) -> String {
    let mut lines = vec![r#"<link name="a">"#];
    lines.extend_from_slice(a_collisions);
    lines.push("</link>");
    lines.push(r#"<link name="b">"#);
    lines.extend_from_slice(b_collisions);
    lines.extend_from_slice(&[
        "</link>",
        r#"<joint name="pin" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <origin xyz="0.2 0 0"/>"#,
        r#"  <axis xyz="0 1 0"/>"#,
        r#"  <tribo:friction mu="0.2"/>"#,
        END,
    ]);
    robot(&lines)
}

/// A collision cylinder on one line.
fn cylinder(xyz: &str, rpy: &str, radius: f64) -> String {
    let shape = format!(r#"<cylinder radius="{radius}" length="0.01"/>"#);
    format!(
        r#"  <collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{shape}</geometry></collision>"#
    )
}

fn pin_radius(text: &str) -> (f64, ValueSource) {
    let m = parse(text).unwrap_or_else(|e| panic!("{e}"));
    let r = m.joints[0]
        .friction
        .as_ref()
        .unwrap()
        .pin_radius
        .clone()
        .unwrap();
    (r.value, r.source)
}

#[test]
fn pin_radius_from_a_coaxial_cylinder_of_the_child() {
    // The cylinder's z is turned onto y (roll of -pi/2); a box and an off-axis cylinder are
    // ignored.
    let boxed = r#"  <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>"#;
    let off = cylinder("0.05 0 0", "-1.5707963267948966 0 0", 0.5);
    let good = cylinder("0 0.02 0", "-1.5707963267948966 0 0", 0.004);
    let text = pin_case(&[boxed, &off, &good], &[]);
    assert_eq!(
        pin_radius(&text),
        (
            0.004,
            ValueSource::Geometry("collision cylinder #3 of link b".into())
        )
    );
    // rpy written with 4 decimals (3.7e-6 rad off) still counts as parallel.
    let rounded = cylinder("0 0 0", "1.5708 0 0", 0.004);
    assert_eq!(pin_radius(&pin_case(&[&rounded], &[])).0, 0.004);
}

#[test]
fn pin_radius_from_the_parent_when_the_child_has_none() {
    let parent = cylinder("0.2 0 0", "1.5707963267948966 0 0", 0.006);
    let text = pin_case(&[], &[&parent]);
    assert_eq!(
        pin_radius(&text),
        (
            0.006,
            ValueSource::Geometry("collision cylinder #1 of link a".into())
        )
    );
}

#[test]
fn pin_radius_of_a_loop_joint_child_uses_child_origin() {
    let text = robot(&[
        A,
        r#"<link name="b">"#,
        &cylinder("0.3 0 0", "0 0 0", 0.007),
        "</link>",
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
        r#"<tribo:loop_joint name="l" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <origin xyz="1 0 0"/>"#,
        r#"  <tribo:child_origin xyz="0.3 0 0"/>"#,
        r#"  <axis xyz="0 0 -1"/>"#,
        r#"  <tribo:friction mu="0.2"/>"#,
        END_LOOP,
    ]);
    let m = parse(&text).unwrap();
    let r = m.joints[1]
        .friction
        .as_ref()
        .unwrap()
        .pin_radius
        .clone()
        .unwrap();
    assert_eq!(r.value, 0.007);
    assert_eq!(
        r.source,
        ValueSource::Geometry("collision cylinder #1 of link b".into())
    );
}

#[test]
fn pin_radius_tag_wins_over_geometry() {
    let text = pin_case(&[&cylinder("0 0 0", "1.5707963267948966 0 0", 0.004)], &[])
        .replace(r#"mu="0.2""#, r#"mu="0.2" pin_radius="0.03""#);
    assert_eq!(pin_radius(&text), (0.03, ValueSource::Tag));
}

#[test]
fn pin_radius_missing_is_an_error_naming_the_joint_and_both_fixes() {
    // The <tribo:friction> is on line 11 of pin_case, plus one line per collision.
    let off = cylinder("0.01 0 0", "1.5707963267948966 0 0", 0.004);
    fails_at(
        &pin_case(&[&off], &[]),
        "12:3",
        &[
            "joint 'pin'",
            "pin_radius=",
            "collision cylinder",
            "nearest",
            "cylinder #1 of link b",
        ],
    );
    fails_at(
        &pin_case(&[], &[]),
        "11:3",
        &["joint 'pin'", "pin_radius=", "collision cylinder"],
    );
}

#[test]
fn coaxial_cylinders_that_disagree_are_an_error() {
    let one = cylinder("0 0 0", "1.5707963267948966 0 0", 0.004);
    let two = cylinder("0 0.1 0", "-1.5707963267948966 0 0", 0.005);
    fails_at(
        &pin_case(&[&one, &two], &[]),
        "13:3",
        &["joint 'pin'", "disagree", "#1", "#2", "pin_radius="],
    );
}

#[test]
fn reaction_arm_from_geometry_or_none() {
    let slide = |collisions: &[&str]| {
        let mut lines = vec![A, r#"<link name="b">"#];
        lines.extend_from_slice(collisions);
        lines.extend_from_slice(&[
            "</link>",
            r#"<joint name="s" type="prismatic">"#,
            PARENT_A,
            CHILD_B,
            r#"  <axis xyz="0 1 0"/>"#,
            r#"  <tribo:friction mu="0.2"/>"#,
            END,
        ]);
        parse(&robot(&lines)).unwrap().joints[0]
            .friction
            .clone()
            .unwrap()
            .reaction_arm
    };
    let boxed = r#"  <collision><geometry><box size="0.1 0.3 0.1"/></geometry></collision>"#;
    let mesh = r#"  <collision><geometry><mesh filename="x.stl"/></geometry></collision>"#;
    let arm = slide(&[mesh, boxed]).unwrap();
    assert_relative_eq!(arm.value, 0.3);
    assert_eq!(
        arm.source,
        ValueSource::Geometry("extent along the axis of collision box #2 of link b".into())
    );
    assert!(slide(&[mesh]).is_none());
    assert!(slide(&[]).is_none());
}

// ---------------------------------------------------------------------------------------------
// Structure of the joint graph

#[test]
fn unknown_links_in_tree_and_loop_joints() {
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        r#"  <parent link="zz"/>"#,
        CHILD_B,
        END,
    ]);
    fails_at(&text, "5:11", &["joint 'j'", "unknown parent link 'zz'"]);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
        r#"<tribo:loop_joint name="l" type="revolute">"#,
        PARENT_A,
        r#"  <child link="piston"/>"#,
        END_LOOP,
    ]);
    fails_at(
        &text,
        "10:10",
        &["joint 'l'", "unknown child link 'piston'"],
    );
}

#[test]
fn a_link_with_two_parents() {
    let text = robot(&[
        A,
        B,
        C,
        r#"<joint name="j1" type="revolute">"#,
        PARENT_A,
        r#"  <child link="c"/>"#,
        END,
        r#"<joint name="j2" type="revolute">"#,
        r#"  <parent link="b"/>"#,
        r#"  <child link="c"/>"#,
        END,
    ]);
    fails_at(
        &text,
        "11:3",
        &[
            "link 'c' has two parents",
            "'j2'",
            "'j1'",
            "line 5",
            "tribo:loop_joint",
        ],
    );
}

#[test]
fn a_cycle_of_tree_joints() {
    let joint = |name: &str, parent: &str, child: &str| {
        let ends = format!(r#"<parent link="{parent}"/><child link="{child}"/>"#);
        format!(r#"<joint name="{name}" type="revolute">{ends}</joint>"#)
    };
    let (j1, j2, j3) = (
        joint("j1", "a", "b"),
        joint("j2", "b", "c"),
        joint("j3", "c", "b"),
    );
    // a is the root; b and c form a cycle that j3 closes.
    let text = robot(&[A, B, C, &j1, &j2, &j3]);
    fails_at(&text, "7:52", &["link 'b' has two parents", "'j3'"]);
    let (j1, j2, j3) = (
        joint("j1", "a", "b"),
        joint("j2", "b", "c"),
        joint("j3", "c", "a"),
    );
    let text = robot(&[A, B, C, &j1, &j2, &j3]);
    fails_at(
        &text,
        "7:1",
        &["cycle", "a -> b -> c -> a", "'j3'", "tribo:loop_joint"],
    );
}

#[test]
fn a_link_not_connected_to_the_root() {
    let text = robot(&[
        A,
        B,
        C,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
    ]);
    fails_at(
        &text,
        "4:1",
        &["link 'c'", "not connected to the root link 'a'"],
    );
}

#[test]
fn duplicate_names() {
    let text = robot(&[A, B, r#"<link  name="a"/>"#]);
    fails_at(&text, "4:8", &["duplicate link name 'a'", "line 2"]);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
        r#"<tribo:loop_joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END_LOOP,
    ]);
    fails_at(&text, "8:19", &["duplicate joint name 'j'", "line 4"]);
}

#[test]
fn no_links() {
    fails_at(r#"<robot name="empty"/>"#, "1:1", &["no <link>"]);
}

#[test]
fn a_joint_from_a_link_to_itself() {
    let text = robot(&[
        A,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        r#"  <child link="a"/>"#,
        END,
    ]);
    fails_at(&text, "5:3", &["joint 'j'", "itself"]);
}

// ---------------------------------------------------------------------------------------------
// Values

#[test]
fn non_positive_mass_hints_at_a_massless_frame() {
    let text = robot(&[
        r#"<link name="a">"#,
        "  <inertial>",
        r#"    <mass value="0"/>"#,
        r#"    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#,
        "  </inertial>",
        "</link>",
    ]);
    fails_at(&text, "4:11", &["mass must be positive", "omit <inertial>"]);
    fails_at(
        &text.replace(r#"value="0""#, r#"value="-2""#),
        "4:11",
        &["mass must be positive"],
    );
}

#[test]
fn non_physical_inertia() {
    let link = |inertia: &str| {
        robot(&[
            r#"<link name="a">"#,
            "  <inertial>",
            r#"    <mass value="1"/>"#,
            inertia,
            "  </inertial>",
            "</link>",
        ])
    };
    let text = link(r#"    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="-1"/>"#);
    fails_at(
        &text,
        "5:5",
        &["inertia is not physical", "positive semi-definite"],
    );
    let text = link(r#"    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="2.5"/>"#);
    fails_at(&text, "5:5", &["inertia is not physical", "triangle"]);
    let text = link(r#"    <inertia ixx="1" ixy="3" ixz="0" iyy="1" iyz="0" izz="1"/>"#);
    fails_at(&text, "5:5", &["inertia is not physical"]);
}

#[test]
fn zero_axis() {
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="prismatic">"#,
        PARENT_A,
        CHILD_B,
        r#"  <axis xyz="0 0 0"/>"#,
        END,
    ]);
    fails_at(&text, "7:9", &["prismatic joint 'j'", "zero axis"]);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="fixed">"#,
        PARENT_A,
        CHILD_B,
        END,
        r#"<tribo:loop_joint name="l" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <axis xyz="0 0 0"/>"#,
        END_LOOP,
    ]);
    fails_at(&text, "11:9", &["revolute joint 'l'", "zero axis"]);
}

#[test]
fn numbers_that_are_not_numbers_or_not_finite() {
    let joint = |line: &str| {
        robot(&[
            A,
            B,
            r#"<joint name="j" type="revolute">"#,
            PARENT_A,
            CHILD_B,
            line,
            END,
        ])
    };
    fails_at(
        &joint(r#"  <origin xyz="0 nan 0"/>"#),
        "7:11",
        &["xyz=\"0 nan 0\"", "'nan' is not a finite number"],
    );
    fails_at(
        &joint(r#"  <origin rpy="0 0 x"/>"#),
        "7:11",
        &["'x' is not a number"],
    );
    fails_at(
        &joint(r#"  <origin xyz="0 0"/>"#),
        "7:11",
        &["expected 3 numbers"],
    );
    fails_at(
        &joint(r#"  <axis xyz="1 0 inf"/>"#),
        "7:9",
        &["not a finite number"],
    );
    fails_at(
        &joint(r#"  <limit lower="-1" upper="one" effort="1" velocity="1"/>"#),
        "7:21",
        &["upper", "'one' is not a number"],
    );
    fails_at(
        &joint(r#"  <dynamics damping="0.1" friction="lots"/>"#),
        "7:27",
        &["friction", "not a number"],
    );
    fails_at(
        &joint(r#"  <tribo:friction mu="0.3" pin_radius="1e999"/>"#),
        "7:28",
        &["pin_radius", "not a finite number"],
    );
    fails_at(
        &joint(r#"  <tribo:friction mu="x"/>"#),
        "7:19",
        &["mu=\"x\"", "not a number"],
    );
    let text = robot(&[
        A,
        B,
        C,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
        r#"<joint name="k" type="revolute">"#,
        r#"  <parent link="b"/>"#,
        r#"  <child link="c"/>"#,
        r#"  <mimic joint="j" multiplier="two"/>"#,
        END,
    ]);
    fails_at(&text, "12:20", &["multiplier", "not a number"]);
    let text = robot(&[
        r#"<link name="a">"#,
        "  <inertial>",
        r#"    <mass value="Infinity"/>"#,
        r#"    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#,
        "  </inertial>",
        "</link>",
    ]);
    fails_at(&text, "4:11", &["not a finite number"]);
    let text = robot(&[
        r#"<link name="a">"#,
        "  <inertial>",
        r#"    <mass value="1"/>"#,
        r#"    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz=""/>"#,
        "  </inertial>",
        "</link>",
    ]);
    fails_at(&text, "5:54", &["izz", "expected one number"]);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
        r#"<tribo:loop_joint name="l" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <tribo:child_origin xyz="0 0 --1"/>"#,
        END_LOOP,
    ]);
    fails_at(&text, "11:23", &["'--1' is not a number"]);
}

#[test]
fn negative_dynamics() {
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <dynamics damping="-0.1"/>"#,
        END,
    ]);
    fails_at(&text, "7:13", &["damping must not be negative"]);
}

#[test]
fn mimic_of_an_unknown_joint() {
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <mimic joint="ghost"/>"#,
        END,
    ]);
    fails_at(&text, "7:10", &["joint 'j' mimics unknown joint 'ghost'"]);
}

#[test]
fn joint_types() {
    let typed = |ty: &str| {
        robot(&[
            A,
            B,
            &format!(r#"<joint name="j" type="{ty}">"#),
            PARENT_A,
            CHILD_B,
            END,
        ])
    };
    fails_at(
        &typed("floating"),
        "4:17",
        &["'floating' is not supported", "fixed to the world"],
    );
    fails_at(
        &typed("planar"),
        "4:17",
        &["'planar' is not supported", "constrained mechanisms"],
    );
    fails_at(&typed("hinge"), "4:17", &["unknown joint type 'hinge'"]);
    let text = robot(&[
        A,
        B,
        r#"<tribo:loop_joint name="l" type="universal">"#,
        PARENT_A,
        CHILD_B,
        END_LOOP,
    ]);
    fails_at(&text, "4:28", &["unknown joint type 'universal'"]);
    let text = robot(&[A, B, r#"<joint name="j">"#, PARENT_A, CHILD_B, END]);
    fails_at(&text, "4:1", &["type=\"...\""]);
}

// ---------------------------------------------------------------------------------------------
// The tribo tags

/// Link a, link b and a joint of type `ty` whose line 7 is `friction`.
fn friction_case(ty: &str, friction: &str) -> String {
    robot(&[
        A,
        B,
        &format!(r#"<joint name="j" type="{ty}">"#),
        PARENT_A,
        CHILD_B,
        AXIS_Z,
        friction,
        END,
    ])
}

#[test]
fn friction_attributes_on_the_wrong_joint_type() {
    let cases = [
        (
            "prismatic",
            r#"  <tribo:friction mu="0.2" pin_radius="0.01"/>"#,
            28,
            "pin_radius applies to revolute and continuous",
        ),
        (
            "prismatic",
            r#"  <tribo:friction mu="0.2" model="linear"/>"#,
            28,
            "model applies to revolute",
        ),
        (
            "prismatic",
            r#"  <tribo:friction mu="0.2" thrust_radius="0.01"/>"#,
            28,
            "thrust_radius",
        ),
        (
            "prismatic",
            r#"  <tribo:friction mu="0.2" bending_arm="0.01"/>"#,
            28,
            "bending_arm",
        ),
        (
            "revolute",
            r#"  <tribo:friction mu="0.2" pin_radius="1" reaction_arm="0.01"/>"#,
            43,
            "reaction_arm applies to prismatic",
        ),
        (
            "continuous",
            r#"  <tribo:friction mu="0.2" pin_radius="1" ball_radius="0.01"/>"#,
            43,
            "ball_radius applies to spherical",
        ),
    ];
    for (ty, line, col, words) in cases {
        fails_at(
            &friction_case(ty, line),
            &format!("8:{col}"),
            &[words, "joint 'j'", ty],
        );
    }
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        END,
        r#"<tribo:loop_joint name="l" type="spherical">"#,
        PARENT_A,
        CHILD_B,
        r#"  <tribo:friction mu="0.2" pin_radius="0.01"/>"#,
        END_LOOP,
    ]);
    fails_at(&text, "11:28", &["pin_radius", "spherical joint 'l'"]);
}

#[test]
fn friction_values_out_of_range() {
    let cases = [
        (
            r#"  <tribo:friction mu="-0.1" pin_radius="1"/>"#,
            19,
            "mu must not be negative",
        ),
        (
            r#"  <tribo:friction mu="0.1" pin_radius="0"/>"#,
            28,
            "pin_radius must be positive",
        ),
        (
            r#"  <tribo:friction mu="0.1" pin_radius="1" preload="-1"/>"#,
            43,
            "preload must not be negative",
        ),
        (
            r#"  <tribo:friction mu="0.1" pin_radius="1" bending_arm="0"/>"#,
            43,
            "bending_arm must be positive",
        ),
        (
            r#"  <tribo:friction mu="0.1" pin_radius="1" model="tanh"/>"#,
            43,
            "unknown friction model 'tanh'",
        ),
    ];
    for (line, col, words) in cases {
        fails_at(
            &friction_case("revolute", line),
            &format!("8:{col}"),
            &[words],
        );
    }
}

#[test]
fn friction_tag_mistakes() {
    fails_at(
        &friction_case("revolute", r#"  <tribo:friction mu="0.1" radius="1"/>"#),
        "8:28",
        &["unknown attribute 'radius'", "pin_radius"],
    );
    fails_at(
        &friction_case("revolute", r#"  <tribo:friction pin_radius="1"/>"#),
        "8:3",
        &["needs mu="],
    );
    let two =
        r#"  <tribo:friction mu="0.1" pin_radius="1"/><tribo:friction mu="0.2" pin_radius="1"/>"#;
    fails_at(&friction_case("revolute", two), "8:44", &["appears twice"]);
    fails_at(
        &friction_case("fixed", r#"  <tribo:friction mu="0.1"/>"#),
        "8:3",
        &["fixed joint 'j'"],
    );
}

#[test]
fn tribo_tags_in_the_wrong_place() {
    let text = robot(&[A, r#"<tribo:friction mu="0.1"/>"#]);
    fails_at(
        &text,
        "3:1",
        &["<tribo:friction> belongs inside a <joint> or a <tribo:loop_joint>"],
    );
    let text = robot(&[
        r#"<link name="a">"#,
        r#"  <tribo:friction mu="0.1"/>"#,
        "</link>",
    ]);
    fails_at(&text, "3:3", &["belongs inside a <joint>"]);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <tribo:child_origin xyz="0 0 0"/>"#,
        END,
    ]);
    fails_at(
        &text,
        "7:3",
        &["<tribo:child_origin> belongs inside a <tribo:loop_joint>"],
    );
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <tribo:loop_joint name="l" type="revolute"/>"#,
        END,
    ]);
    fails_at(&text, "7:3", &["must be a direct child of <robot>"]);
    let text = robot(&[A, r#"<tribo:gear ratio="2"/>"#]);
    fails_at(&text, "3:1", &["unknown tribo element 'gear'"]);
    // Another prefix bound to the tribo namespace works the same.
    let text = robot(&[A, r#"<t:friction xmlns:t="urn:tribo:urdf:1" mu="0.1"/>"#]);
    fails_at(&text, "3:1", &["<t:friction> belongs inside"]);
}

#[test]
fn tribo_namespace_mistakes() {
    let text = robot(&[A]).replace("urn:tribo:urdf:1", "urn:tribo:urdf:2");
    let text = text.replace("</robot>", "<tribo:loop_joint/>\n</robot>");
    fails_at(
        &text,
        "3:1",
        &[
            "namespace 'urn:tribo:urdf:2'",
            "xmlns:tribo=\"urn:tribo:urdf:1\"",
        ],
    );
    let text = robot(&[A, r#"<tribo:friction mu="0.1"/>"#])
        .replace(r#" xmlns:tribo="urn:tribo:urdf:1""#, "");
    fails_at(&text, "3:2", &["not well-formed XML", "xmlns:tribo"]);
}

#[test]
fn loop_joint_structure_mistakes() {
    let looped = |lines: &[&str]| {
        let mut all = vec![A, B, r#"<tribo:loop_joint name="l" type="revolute">"#];
        all.extend_from_slice(lines);
        all.push(END_LOOP);
        robot(&all)
    };
    fails_at(
        &looped(&[PARENT_A]),
        "4:1",
        &["<tribo:loop_joint> needs a <child> element"],
    );
    let text = looped(&[PARENT_A, CHILD_B, r#"  <mimic joint="j"/>"#]);
    fails_at(&text, "7:3", &["<mimic> is not supported in a loop joint"]);
    let text = looped(&[PARENT_A, CHILD_B, r#"  <calibration rising="0"/>"#]);
    fails_at(&text, "7:3", &["unexpected <calibration>"]);
    let text = looped(&[PARENT_A, CHILD_B, AXIS_Z, AXIS_Z]);
    fails_at(&text, "8:3", &["may hold only one <axis>"]);
    let two = r#"  <tribo:child_origin xyz="0 0 0"/><tribo:child_origin xyz="0 0 0"/>"#;
    fails_at(
        &looped(&[PARENT_A, CHILD_B, two]),
        "7:36",
        &["appears twice"],
    );
    let text = robot(&[
        A,
        B,
        r#"<tribo:loop_joint name="l" type="revolute" axis="z">"#,
        END_LOOP,
    ]);
    fails_at(&text, "4:44", &["unknown attribute 'axis'"]);
    let text = looped(&[
        PARENT_A,
        CHILD_B,
        r#"  <tribo:friction mu="0.1" pin_radius="1">"#,
        "  </tribo:friction>",
        "  <axis xyz=\"0 0 1\"/> stray",
    ]);
    fails_at(&text, "9:23", &["unexpected text 'stray'"]);
}

// ---------------------------------------------------------------------------------------------
// Standard URDF structure and bad input

#[test]
fn standard_structure_mistakes() {
    let text = robot(&[A, B, r#"<joint name="j" type="revolute">"#, PARENT_A, END]);
    fails_at(&text, "4:1", &["<joint> needs a <child> element"]);
    let text = robot(&[r#"<link>"#, "</link>"]);
    fails_at(&text, "2:1", &["<link> needs a name="]);
    let text = robot(&[
        r#"<link name="a">"#,
        r#"  <collision><geometry><cone radius="1"/></geometry></collision>"#,
        "</link>",
    ]);
    fails_at(&text, "3:24", &["unknown geometry <cone>"]);
    let text = robot(&[
        r#"<link name="a">"#,
        r#"  <collision><geometry><cylinder radius="1"/></geometry></collision>"#,
        "</link>",
    ]);
    fails_at(&text, "3:24", &["length=\"...\""]);
    let text = robot(&[
        r#"<link name="a">"#,
        r#"  <collision><geometry><sphere radius="-1"/></geometry></collision>"#,
        "</link>",
    ]);
    fails_at(&text, "3:32", &["radius must not be negative"]);
    let text = robot(&[
        r#"<link name="a">"#,
        r#"  <inertial><mass value="1"/></inertial>"#,
        "</link>",
    ]);
    fails_at(&text, "3:3", &["<inertial> needs a <inertia> element"]);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        AXIS_Z,
        AXIS_Z,
        END,
    ]);
    fails_at(&text, "8:3", &["only one <axis>"]);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        r#"  <origin quat_xyzw="0 0 0 1"/>"#,
        END,
    ]);
    fails_at(&text, "7:11", &["quat_xyzw needs <robot version=\"1.1\">"]);
    let text = robot(&[
        A,
        B,
        r#"<joint name="j" type="revolute">"#,
        PARENT_A,
        CHILD_B,
        "</:joint>",
    ]);
    // At the closing tag, naming where the element opened.
    fails_at(
        &text,
        "7:1",
        &["<joint> (opened at line 4, column 1) is closed by a malformed tag '</:joint>'"],
    );
    let text = robot(&[
        r#"<link name="a">"#,
        r#"  <collision :name="c"/>"#,
        "</link>",
    ]);
    fails_at(&text, "3:14", &["malformed attribute name ':name'"]);
}

#[test]
fn not_a_urdf() {
    fails_at("", "1:1", &["empty"]);
    fails_at("   \n  ", "1:1", &["empty"]);
    fails_at("garbage", "1:1", &["not well-formed XML"]);
    fails_at(
        "<robot name='x'>\n  <link name='a'>\n</robot>",
        "3:1",
        &["not well-formed XML", "'link'"],
    );
    fails_at(
        "<sdf version='1.6'/>",
        "1:1",
        &["expected a URDF <robot> element, found <sdf>"],
    );
    fails_at("<robot", "1:1", &["not well-formed XML"]);
}

#[test]
fn garbage_never_panics() {
    let good = std::fs::read_to_string(fixture("slider_crank.urdf")).unwrap();
    // Every prefix of a good file, and a few byte-level manglings of it.
    for cut in (0..good.len())
        .step_by(7)
        .filter(|&c| good.is_char_boundary(c))
    {
        let _ = parse(&good[..cut]);
    }
    let mangled = [
        good.replace('"', "'\""),
        good.replace("0.", "0..").replace(' ', "\u{0}"),
        good.replace("<", "<<"),
        good.replace("tribo:", ""),
        good.replace("link", "joint"),
        good.replace("joint", "link"),
        "<robot>".repeat(10_000),
        format!(
            "<robot name='x'>{}{}</robot>",
            "<link name='a'>".repeat(1000),
            "</link>".repeat(1000)
        ),
        "\u{feff}<robot name='x'><link name='a'/></robot>".to_string(),
        format!(
            "<robot name='x'><link name='a' {}='1'/></robot>",
            "ä".repeat(40_000)
        ),
        format!(
            "<robot name='x'><link name='a'><{} x:y='1'/></link></robot>",
            "ä".repeat(40_000)
        ),
        "<!DOCTYPE robot [<!ENTITY e 'a'>]><robot name='x'><link name='&e;'/></robot>".to_string(),
    ];
    for text in &mangled {
        if let Err(e) = parse(text) {
            assert_eq!(e.exit_code(), 2);
        }
    }
    assert_eq!(parse(&mangled[8]).unwrap().links[0].name, "a");
    assert!(parse(&mangled[9]).is_ok());
}

#[test]
fn files_that_are_not_text_or_missing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bin.urdf");
    std::fs::write(
        &path,
        b"<robot name='x'>\n  <link name='\xff\xfe'/>\n</robot>",
    )
    .unwrap();
    let err = read_urdf(&path).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    assert!(
        err.to_string()
            .starts_with(&format!("{}:2:15: ", path.display())),
        "{err}"
    );
    assert!(err.to_string().contains("not UTF-8"));
    let err = read_urdf(&dir.path().join("missing.urdf")).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("missing.urdf"), "{err}");
}
