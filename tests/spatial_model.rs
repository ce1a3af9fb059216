//! The spatial model against finite differences: the Jacobian φ_q (columns along (δr, δπ′)), the
//! bias φ̇_q·v, joint rates, and the friction laws' load rows, at configurations off the
//! constraint manifold, for a mechanism with every joint kind (tree and loop), a mimic and drivers.

use std::path::Path;
use tribo::constraints::spatial::{self, SpatialModel};
use tribo::constraints::{ConstraintEval, FrictionGeometry, Model};
use tribo::friction::LoadLaw;

/// Every joint kind, axes off the frame axes, two loop joints (spherical and prismatic) and a
/// mimic. The configuration need not close: the tests probe arbitrary q.
const URDF: &str = r#"<?xml version="1.0"?>
<robot name="zoo" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.1 0.02 -0.03" rpy="0.1 0.2 0.3"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0.002" izz="0.015"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.05 0.1 0"/><mass value="0.8"/>
    <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.005"/></inertial></link>
  <link name="c"><inertial><origin xyz="0 0 0.12"/><mass value="0.6"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial></link>
  <link name="d"><inertial><origin xyz="0.03 0 0.01"/><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="e"><inertial><origin xyz="0.2 0 0"/><mass value="0.9"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/></inertial></link>
  <joint name="ja" type="revolute">
    <parent link="base"/><child link="a"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0.2 0.5 0.84"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="jb" type="prismatic">
    <parent link="a"/><child link="b"/>
    <origin xyz="0.3 0.05 0" rpy="0 0.4 0"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="jc" type="spherical">
    <parent link="b"/><child link="c"/>
    <origin xyz="0.1 0.2 0" rpy="0.2 0 0"/>
  </joint>
  <joint name="jd" type="fixed">
    <parent link="c"/><child link="d"/>
    <origin xyz="0 0 0.25" rpy="0.1 0.2 -0.3"/>
  </joint>
  <joint name="je" type="continuous">
    <parent link="a"/><child link="e"/>
    <origin xyz="0 0.1 0.1" rpy="-0.4 0 0.2"/>
    <axis xyz="1 0 0"/>
    <mimic joint="ja" multiplier="-1.5" offset="0.2"/>
  </joint>
  <tribo:loop_joint name="loop_ball" type="spherical">
    <parent link="e"/><child link="d"/>
    <origin xyz="0.4 0 0"/>
    <tribo:child_origin xyz="0.05 0 0"/>
  </tribo:loop_joint>
  <tribo:loop_joint name="loop_slide" type="prismatic">
    <parent link="base"/><child link="e"/>
    <origin xyz="0.5 0.5 0" rpy="0 0 0.7"/>
    <tribo:child_origin xyz="0.1 0 0" rpy="0.2 0 0"/>
    <axis xyz="0 1 0"/>
  </tribo:loop_joint>
  <tribo:loop_joint name="loop_pin" type="revolute">
    <parent link="d"/><child link="base"/>
    <origin xyz="0.02 0.03 0.04" rpy="0.5 0.1 0"/>
    <tribo:child_origin xyz="0.3 0.1 0.6" rpy="0 0.3 0.2"/>
    <axis xyz="0 0.6 0.8"/>
  </tribo:loop_joint>
</robot>
"#;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

fn model() -> (tribo::model::Mechanism, SpatialModel) {
    let mech = tribo::urdf::parse_urdf(URDF, Path::new("zoo.urdf")).expect("the URDF reads");
    let driven: Vec<usize> = ["ja", "jb", "je"]
        .iter()
        .map(|n| mech.joint_id(n).unwrap())
        .collect();
    let model = spatial::build(&mech, &driven);
    (mech, model)
}

/// A configuration away from the reference and off the manifold.
fn scrambled(model: &SpatialModel, rng: &mut Rng) -> Vec<f64> {
    let mut q = model.q0();
    let dv = rng.vec(model.nv(), 0.6);
    model.integrate(&mut q, &dv, 1.0);
    q
}

fn eval(model: &SpatialModel, q: &[f64], v: &[f64]) -> ConstraintEval {
    let mut e = ConstraintEval::new(model.m(), model.nv());
    model.eval(q, v, &mut e);
    e
}

fn dense(e: &ConstraintEval, m: usize, n: usize) -> nalgebra::DMatrix<f64> {
    let mut j = nalgebra::DMatrix::zeros(m, n);
    e.jac.to_dense(&mut j);
    j
}

#[test]
fn sizes_follow_the_joint_kinds() {
    let (mech, model) = model();
    assert_eq!(model.bodies.len(), 5);
    assert_eq!(model.nv(), 30);
    // 7 per body plus a branch hint per revolute/continuous joint (ja, je, loop_pin).
    assert_eq!(model.nq(), 35 + 3);
    let rows = |n: &str| model.joint_rows(mech.joint_id(n).unwrap()).len;
    assert_eq!(rows("ja"), 5);
    assert_eq!(rows("jb"), 5);
    assert_eq!(rows("jc"), 3);
    assert_eq!(rows("jd"), 6);
    assert_eq!(rows("loop_ball"), 3);
    assert_eq!(rows("loop_slide"), 5);
    assert_eq!(rows("loop_pin"), 5);
    // Joint rows, one mimic row, three drivers.
    assert_eq!(model.m(), 5 + 5 + 3 + 6 + 5 + 3 + 5 + 5 + 1 + 3);
    for i in 0..model.nv() {
        assert_eq!(model.velocity_is_angular(i), i % 6 >= 3);
    }
    assert_eq!(
        model.out_of_model(&nalgebra::Vector3::new(1.0, 2.0, 3.0)),
        0.0
    );
}

#[test]
fn jacobian_matches_finite_differences() {
    let (_, model) = model();
    let (m, n) = (model.m(), model.nv());
    let mut rng = Rng(7);
    for _ in 0..3 {
        let q = scrambled(&model, &mut rng);
        let jac = dense(&eval(&model, &q, &vec![0.0; n]), m, n);
        let h = 1e-6;
        for i in 0..n {
            let mut dv = vec![0.0; n];
            dv[i] = 1.0;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            model.integrate(&mut qp, &dv, h);
            model.integrate(&mut qm, &dv, -h);
            let (ep, em) = (
                eval(&model, &qp, &vec![0.0; n]),
                eval(&model, &qm, &vec![0.0; n]),
            );
            for r in 0..m {
                let fd = (ep.phi[r] - em.phi[r]) / (2.0 * h);
                assert!(
                    (fd - jac[(r, i)]).abs() < 1e-7,
                    "row {r} ({}) column {i}: finite difference {fd}, Jacobian {}",
                    model.row_label(r),
                    jac[(r, i)]
                );
            }
        }
    }
}

#[test]
fn bias_is_the_rate_of_the_jacobian_along_the_motion() {
    // Along q(t) = q ⊕ t·v (constant body-frame velocity, so v̇ = 0): φ̈ = φ̇_q·v = d/dt (φ_q v).
    let (_, model) = model();
    let (m, n) = (model.m(), model.nv());
    let mut rng = Rng(11);
    for _ in 0..3 {
        let q = scrambled(&model, &mut rng);
        let v = rng.vec(n, 2.0);
        let e = eval(&model, &q, &v);
        let h = 1e-5;
        let (mut qp, mut qm) = (q.clone(), q.clone());
        model.integrate(&mut qp, &v, h);
        model.integrate(&mut qm, &v, -h);
        let (jp, jm) = (
            dense(&eval(&model, &qp, &v), m, n),
            dense(&eval(&model, &qm, &v), m, n),
        );
        let vv = nalgebra::DVector::from_vec(v.clone());
        let rate = (jp * &vv - jm * &vv) / (2.0 * h);
        let jac = dense(&e, m, n);
        let phidot = &jac * &vv;
        for r in 0..m {
            let scale = 1.0 + e.bias[r].abs();
            assert!(
                (rate[r] - e.bias[r]).abs() < 1e-6 * scale,
                "row {r} ({}): d/dt(φ_q v) = {}, bias {}",
                model.row_label(r),
                rate[r],
                e.bias[r]
            );
            // And φ̇ itself: the finite difference of φ along the motion.
            let fd = (eval(&model, &qp, &v).phi[r] - eval(&model, &qm, &v).phi[r]) / (2.0 * h);
            assert!(
                (fd - phidot[r]).abs() < 1e-6 * (1.0 + fd.abs()),
                "row {r}: φ̇ {fd} vs φ_q v {}",
                phidot[r]
            );
        }
    }
}

#[test]
fn joint_rates_are_the_derivatives_of_the_positions() {
    let (mech, model) = model();
    let n = model.nv();
    let mut rng = Rng(5);
    let q = scrambled(&model, &mut rng);
    let v = rng.vec(n, 1.5);
    let h = 1e-6;
    let (mut qp, mut qm) = (q.clone(), q.clone());
    model.integrate(&mut qp, &v, h);
    model.integrate(&mut qm, &v, -h);
    for name in ["ja", "jb", "je", "loop_slide", "loop_pin"] {
        let j = mech.joint_id(name).unwrap();
        let (_, rate) = model.joint_coordinate(j, &q, &v).unwrap();
        let fd = (model.joint_coordinate(j, &qp, &v).unwrap().0
            - model.joint_coordinate(j, &qm, &v).unwrap().0)
            / (2.0 * h);
        assert!((fd - rate).abs() < 1e-7, "{name}: {fd} vs {rate}");
    }
}

#[test]
fn angles_stay_continuous_over_many_turns() {
    // Drive the revolute joint round three times in steps < π: the angle keeps counting.
    let (mech, model) = model();
    let n = model.nv();
    let ja = mech.joint_id("ja").unwrap();
    let mut q = model.q0();
    let (a, _) = model.joint_coordinate(ja, &q, &vec![0.0; n]).unwrap();
    assert!(a.abs() < 1e-12);
    // Body a turns about the joint axis (in its body frame: the axis is fixed on the parent, the
    // ground, but at q0 the joint frame and the body frame share the axis).
    let body = model.body_of_link[mech.link_id("a").unwrap()].unwrap();
    let axis_body = model.joints[ja].rc * model.joints[ja].axis;
    let steps = 30;
    let turn = 6.0 * std::f64::consts::PI / steps as f64;
    // The angle depends on the orientations only: turn the body about its joint axis.
    let mut dv = vec![0.0; n];
    for k in 0..3 {
        dv[6 * body + 3 + k] = axis_body[k] * turn;
    }
    for _ in 0..steps {
        model.integrate(&mut q, &dv, 1.0);
    }
    let (a, _) = model.joint_coordinate(ja, &q, &vec![0.0; n]).unwrap();
    assert!(
        (a - 6.0 * std::f64::consts::PI).abs() < 1e-9,
        "angle after three turns: {a}"
    );
}

#[test]
fn friction_load_rows_are_the_reaction_components() {
    // The load rows of each law applied to λ give the reaction's components on the parent's joint
    // basis (u1, u2, axis), as the reaction itself reports them.
    let (mech, model) = model();
    let (m, n) = (model.m(), model.nv());
    let mut rng = Rng(3);
    let q = scrambled(&model, &mut rng);
    let v = rng.vec(n, 1.0);
    let e = eval(&model, &q, &v);
    let lambda = rng.vec(m, 100.0);
    let mut g = FrictionGeometry::default();
    let apply = |row: &Vec<(usize, f64)>| row.iter().map(|&(c, x)| x * lambda[c]).sum::<f64>();
    for (name, law) in [
        (
            "ja",
            LoadLaw::Bearing {
                arm: 0.01,
                thrust_arm: 0.01,
                bending_arm: Some(0.1),
            },
        ),
        (
            "jb",
            LoadLaw::Slider {
                mu: 0.2,
                reaction_arm: Some(0.1),
            },
        ),
        ("jc", LoadLaw::Ball { arm: 0.01 }),
    ] {
        let j = mech.joint_id(name).unwrap();
        let (f, mo) = model.reaction(j, &q, &e, &lambda);
        model.friction_geometry_at(j, &law, &q, &v, &e, &mut g);
        assert_eq!(g.load.len(), law.load_dim());
        let sj = &model.joints[j];
        let fp = tribo::constraints::spatial::BodyFrame::of(sj.parent, &q, &[]);
        let u1 = fp.rot * (sj.rp * sj.u1);
        let u2 = fp.rot * (sj.rp * sj.u2);
        let ax = fp.rot * (sj.rp * sj.axis);
        let want: Vec<f64> = match law {
            LoadLaw::Bearing { .. } => {
                vec![f.dot(&u1), f.dot(&u2), f.dot(&ax), mo.dot(&u1), mo.dot(&u2)]
            }
            LoadLaw::Slider { .. } => vec![f.dot(&u1), f.dot(&u2), mo.dot(&u1), mo.dot(&u2)],
            _ => vec![f.x, f.y, f.z],
        };
        for (k, w) in want.iter().enumerate() {
            let got = apply(&g.load[k]);
            assert!(
                (got - w).abs() < 1e-9 * (1.0 + w.abs()),
                "{name} load {k}: {got} vs {w}"
            );
        }
        assert!(!g.dir.is_empty(), "{name}: a friction direction");
    }
}
