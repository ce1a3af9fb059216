//! Generated mechanisms for benchmarks and scaling tests: an inline N-cylinder engine, a planar
//! chain of N four-bar loops and a spatial serial chain of N bodies (a fully driven tree), all with
//! friction in every joint, as URDF text (so that they go through the same importer as a user's
//! file) with a matching scenario.

use crate::error::Result;
use crate::scenario::Scenario;
use std::fmt::Write;
use std::path::Path;

/// A generated mechanism: URDF text and its scenario.
#[derive(Debug, Clone)]
pub struct Generated {
    /// A name for messages and tables, e.g. `engine_4` or `chain_8`.
    pub name: String,
    /// The URDF text.
    pub urdf: String,
    /// The scenario that drives it.
    pub scenario: Scenario,
}

impl Generated {
    /// Imports the URDF (as if read from `<name>.urdf`).
    pub fn mechanism(&self) -> Result<crate::model::Mechanism> {
        crate::urdf::parse_urdf(&self.urdf, Path::new(&format!("{}.urdf", self.name)))
    }

    /// The scene of this mechanism and scenario.
    pub fn scene(&self) -> Result<crate::scene::Scene> {
        crate::scene::Scene::new(
            self.mechanism()?,
            &self.scenario,
            crate::scene::ModelChoice::Auto,
        )
    }
}

fn inertial(out: &mut String, mass: f64, com: [f64; 3], izz: f64) {
    // A slender body in the plane: izz as given, the out-of-plane moments consistent with it.
    let _ = write!(
        out,
        r#"<inertial><origin xyz="{} {} {}"/><mass value="{mass}"/><inertia ixx="{}" ixy="0" ixz="0" iyy="{izz}" iyz="0" izz="{izz}"/></inertial>"#,
        com[0],
        com[1],
        com[2],
        izz * 0.05
    );
}

fn scenario(joint: &str, rpm: f64, steps: usize, loads: Vec<crate::scenario::Load>) -> Scenario {
    use crate::scenario::{Drive, Named};
    use crate::units::{Dim, Quantity};
    Scenario {
        gravity: nalgebra::Vector3::new(0.0, -9.80665, 0.0),
        drive: Drive::Constant {
            joint: Named {
                name: joint.into(),
                pos: None,
            },
            speed: Quantity {
                value: rpm * std::f64::consts::TAU / 60.0,
                dim: Some(Dim::AngularSpeed),
            },
            start: Quantity {
                value: 2.5f64.to_radians(),
                dim: Some(Dim::Angle),
            },
            step: Quantity {
                value: (360.0 / steps as f64).to_radians(),
                dim: Some(Dim::Angle),
            },
            steps,
            pos: None,
            value_pos: Default::default(),
        },
        loads,
        source: None,
    }
}

/// An inline engine: one crankshaft with `n` throws spread evenly over a revolution, `n` rods and
/// `n` pistons in parallel planes (so the mechanism is planar), the slider-crank proportions of the
/// paper, μ = `mu` in every joint (2.5 cm pins), a constant gas force of 5 kN on each piston,
/// 36 samples over a revolution at 2000 rpm.
pub fn inline_engine(n: usize, mu: f64) -> Generated {
    let (r, l) = (0.0762, 0.286);
    let mut u = String::new();
    let _ = write!(
        u,
        r#"<robot name="engine_{n}" xmlns:tribo="urn:tribo:urdf:1"><link name="block"/><link name="crankshaft">"#
    );
    inertial(
        &mut u,
        2.26 * n as f64,
        [0.0, 0.0, 0.05 * n as f64],
        0.00544 * n as f64,
    );
    u.push_str("</link>\n");
    let friction = |u: &mut String| {
        let _ = write!(u, r#"<tribo:friction mu="{mu}" pin_radius="0.025"/>"#);
    };
    let _ = write!(
        u,
        r#"<joint name="crank_joint" type="continuous"><parent link="block"/><child link="crankshaft"/><axis xyz="0 0 1"/>"#
    );
    friction(&mut u);
    u.push_str("</joint>\n");
    let mut loads = Vec::new();
    for i in 0..n {
        let theta = std::f64::consts::TAU * i as f64 / n as f64;
        let z = 0.1 * i as f64;
        let (px, py) = (r * theta.cos(), r * theta.sin());
        let xp = px + (l * l - py * py).sqrt();
        let beta = (-py).atan2(xp - px);
        let _ = write!(u, r#"<link name="rod{i}">"#);
        inertial(&mut u, 3.36, [l / 2.0, 0.0, 0.0], 0.048);
        let _ = write!(u, r#"</link><link name="piston{i}">"#);
        inertial(&mut u, 2.72, [0.0, 0.0, 0.0], 0.005);
        u.push_str("</link>\n");
        let _ = write!(
            u,
            r#"<joint name="crank_pin{i}" type="continuous"><parent link="crankshaft"/><child link="rod{i}"/><origin xyz="{px} {py} {z}" rpy="0 0 {beta}"/><axis xyz="0 0 1"/>"#
        );
        friction(&mut u);
        let _ = write!(
            u,
            r#"</joint><joint name="slider{i}" type="prismatic"><parent link="block"/><child link="piston{i}"/><origin xyz="{xp} 0 {z}"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1e6" velocity="100"/>"#
        );
        let _ = write!(u, r#"<tribo:friction mu="{mu}"/>"#);
        let _ = write!(
            u,
            r#"</joint><tribo:loop_joint name="piston_pin{i}" type="revolute"><parent link="rod{i}"/><child link="piston{i}"/><origin xyz="{l} 0 0"/><axis xyz="0 0 1"/>"#
        );
        friction(&mut u);
        u.push_str("</tribo:loop_joint>\n");
        loads.push(crate::scenario::Load::Force {
            link: crate::scenario::Named {
                name: format!("piston{i}"),
                pos: None,
            },
            point: nalgebra::Vector3::zeros(),
            force: crate::scenario::ForceValue::Constant(nalgebra::Vector3::new(-5000.0, 0.0, 0.0)),
        });
    }
    u.push_str("</robot>");
    Generated {
        name: format!("engine_{n}"),
        urdf: u,
        scenario: scenario("crank_joint", 2000.0, 36, loads),
    }
}

/// A chain of `n` four-bar loops side by side along x: a Grashof crank-rocker (ground 0.30, crank
/// 0.08, coupler 0.28, rocker 0.20 m), then parallelograms (ground and coupler 0.25, input and
/// rocker 0.20 m), each driven by the previous loop's rocker, which swings far from the
/// parallelograms' change points. μ = `mu` with 1 cm pins in every joint, 36 samples at 120 rpm of
/// the crank.
pub fn four_bar_chain(n: usize, mu: f64) -> Generated {
    let (g, a, b, c) = (0.30, 0.08, 0.28, 0.20);
    let mut u = String::new();
    let _ = write!(
        u,
        r#"<robot name="chain_{n}" xmlns:tribo="urn:tribo:urdf:1"><link name="ground"/>"#
    );
    let friction = |u: &mut String| {
        let _ = write!(u, r#"<tribo:friction mu="{mu}" pin_radius="0.01"/>"#);
    };
    // Loop k: input link k (the crank for k = 0, the previous rocker after), its pivot at x = k·g.
    // The coupler and rocker start at the angles that close loop k (upper branch) given the input
    // link's angle, so the URDF configuration is assembled.
    // Pivot of rocker k on the ground, and the coupler length of loop k.
    let pivot = |k: usize| g + 0.25 * k as f64;
    let coupler = |k: usize| if k == 0 { b } else { 0.25 };
    let close = |k: usize, len: f64, angle: f64| -> (f64, f64) {
        let x_in = if k == 0 { 0.0 } else { pivot(k - 1) };
        let b = coupler(k);
        let (px, py) = (x_in + len * angle.cos(), len * angle.sin());
        let (qx, qy) = (pivot(k), 0.0);
        let d = ((qx - px) * (qx - px) + (qy - py) * (qy - py)).sqrt();
        let along = (b * b - c * c + d * d) / (2.0 * d);
        let h = (b * b - along * along).max(0.0).sqrt();
        let (ex, ey) = ((qx - px) / d, (qy - py) / d);
        let (jx, jy) = (px + along * ex - h * ey, py + along * ey + h * ex);
        ((jy - py).atan2(jx - px), (jy - qy).atan2(jx - qx))
    };
    let mut input_angle = 0.0;
    for k in 0..n {
        let input = if k == 0 {
            "crank".to_string()
        } else {
            format!("rocker{}", k - 1)
        };
        if k == 0 {
            let _ = write!(u, r#"<link name="crank">"#);
            inertial(&mut u, 0.157, [a / 2.0, 0.0, 0.0], 0.157 * a * a / 12.0);
            let _ = write!(
                u,
                r#"</link><joint name="crank_joint" type="continuous"><parent link="ground"/><child link="crank"/><axis xyz="0 0 1"/>"#
            );
            friction(&mut u);
            u.push_str("</joint>\n");
        }
        let input_len = if k == 0 { a } else { c };
        let (theta, phi) = close(k, input_len, input_angle);
        let b = coupler(k);
        let _ = write!(u, r#"<link name="coupler{k}">"#);
        inertial(&mut u, 0.55, [b / 2.0, 0.0, 0.0], 0.55 * b * b / 12.0);
        let _ = write!(u, r#"</link><link name="rocker{k}">"#);
        inertial(&mut u, 0.39, [c / 2.0, 0.0, 0.0], 0.39 * c * c / 12.0);
        u.push_str("</link>\n");
        // The coupler hangs off the input link's tip; for k > 0 the input is a rocker, whose own
        // frame is turned by φ, so the coupler's angle relative to it is θ − φ.
        let rel = theta - input_angle;
        let next_input = phi;
        let _ = write!(
            u,
            r#"<joint name="coupler_joint{k}" type="continuous"><parent link="{input}"/><child link="coupler{k}"/><origin xyz="{input_len} 0 0" rpy="0 0 {rel}"/><axis xyz="0 0 1"/>"#
        );
        friction(&mut u);
        let x0 = pivot(k);
        let _ = write!(
            u,
            r#"</joint><joint name="rocker_joint{k}" type="revolute"><parent link="ground"/><child link="rocker{k}"/><origin xyz="{x0} 0 0" rpy="0 0 {phi}"/><axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="1e4" velocity="100"/>"#
        );
        friction(&mut u);
        let _ = write!(
            u,
            r#"</joint><tribo:loop_joint name="rocker_pin{k}" type="revolute"><parent link="coupler{k}"/><child link="rocker{k}"/><origin xyz="{b} 0 0"/><tribo:child_origin xyz="{c} 0 0"/><axis xyz="0 0 1"/>"#
        );
        friction(&mut u);
        u.push_str("</tribo:loop_joint>\n");
        input_angle = next_input;
    }
    u.push_str("</robot>");
    let loads = vec![crate::scenario::Load::Force {
        link: crate::scenario::Named {
            name: format!("rocker{}", n - 1),
            pos: None,
        },
        point: nalgebra::Vector3::new(c, 0.0, 0.0),
        force: crate::scenario::ForceValue::Constant(nalgebra::Vector3::new(0.0, -50.0, 0.0)),
    }];
    Generated {
        name: format!("chain_{n}"),
        urdf: u,
        scenario: scenario("crank_joint", 120.0, 36, loads),
    }
}

/// A spatial serial chain of `n` bodies: revolute joints 0.1 m apart along each link's z, their
/// axes cycling through z, y and x (so the chain is not planar), 1 kg links with box inertias,
/// μ = `mu` with 1 cm pins, 5 mm thrust radius and 3 cm bearing span in every joint, gravity
/// along −z and 10 N on the tip. Every joint is driven by a trajectory (36 samples over 1 s,
/// qᵢ = 0.3·sin(2πt + i) rad with exact rates): a fully driven tree, which takes the tree's fast
/// path ([`crate::solve::tree`]).
pub fn serial_chain(n: usize, mu: f64) -> Generated {
    use crate::scenario::{Drive, Named, Trajectory, TrajectoryColumn};
    let mut u = String::new();
    let _ = write!(
        u,
        r#"<robot name="serial_{n}" xmlns:tribo="urn:tribo:urdf:1"><link name="base"/>"#
    );
    let axes = ["0 0 1", "0 1 0", "1 0 0"];
    for i in 0..n {
        let _ = write!(
            u,
            r#"<link name="l{i}"><inertial><origin xyz="0 0 0.05"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0004"/></inertial></link>"#
        );
        let parent = if i == 0 {
            "base".to_string()
        } else {
            format!("l{}", i - 1)
        };
        let z = if i == 0 { 0.0 } else { 0.1 };
        let _ = write!(
            u,
            r#"<joint name="j{i}" type="continuous"><parent link="{parent}"/><child link="l{i}"/><origin xyz="0 0 {z}"/><axis xyz="{}"/><tribo:friction mu="{mu}" pin_radius="0.01" thrust_radius="0.005" bending_arm="0.03"/></joint>"#,
            axes[i % 3]
        );
        u.push('\n');
    }
    u.push_str("</robot>");
    let samples = 36;
    let time: Vec<f64> = (0..samples).map(|k| k as f64 / samples as f64).collect();
    let w = std::f64::consts::TAU;
    let columns = (0..n)
        .map(|i| {
            let phase = |t: f64| w * t + i as f64;
            TrajectoryColumn {
                joint: Named {
                    name: format!("j{i}"),
                    pos: None,
                },
                position: time.iter().map(|&t| 0.3 * phase(t).sin()).collect(),
                velocity: Some(time.iter().map(|&t| 0.3 * w * phase(t).cos()).collect()),
                acceleration: Some(
                    time.iter()
                        .map(|&t| -0.3 * w * w * phase(t).sin())
                        .collect(),
                ),
            }
        })
        .collect();
    let loads = vec![crate::scenario::Load::Force {
        link: Named {
            name: format!("l{}", n - 1),
            pos: None,
        },
        point: nalgebra::Vector3::new(0.0, 0.0, 0.1),
        force: crate::scenario::ForceValue::Constant(nalgebra::Vector3::new(10.0, 0.0, 0.0)),
    }];
    Generated {
        name: format!("serial_{n}"),
        urdf: u,
        scenario: Scenario {
            gravity: nalgebra::Vector3::new(0.0, 0.0, -9.80665),
            drive: Drive::Trajectory(Trajectory {
                file: format!("serial_{n}.csv").into(),
                time,
                columns,
                pos: None,
            }),
            loads,
            source: None,
        },
    }
}
