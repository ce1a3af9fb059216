//! Property tests (issue 5, item 5): random planar Grashof crank-rocker four-bars and random
//! slider-cranks, written as URDF text and a scenario, analysed with friction by all three methods.
//!
//! Per case (12 samples over one crank turn):
//! * no panic (the runner catches one and shrinks the case);
//! * no NaN or infinity anywhere in the report (serde_json writes a NaN as `null`: the JSON form of
//!   the report must hold no `null` and only finite numbers);
//! * power balance at every sample, to 1e-9 of the largest power term of the trajectory:
//!   Σ effort·speed = dKE/dt − P(gravity) − P(loads, springs) − Σ friction·relative velocity,
//!   with dKE/dt from the report's link motions (`link_states`) and the URDF's mass properties, and
//!   the load powers computed here from the link motions, independently of the analyser;
//! * every joint's friction dissipates: friction·relative velocity ≤ 0;
//! * the three methods (Newton, the paper's, fixed point), each run to a relative residual of
//!   1e-12, agree to 1e-8 of each quantity's largest magnitude (drive efforts, reactions, friction);
//! * a case the analyser refuses must be refused with [`tribo::Error::NoSolution`] whose message names
//!   the sample and a cause (self-locking, singular position, …); such refusals are counted, and
//!   must be a small minority (at most 2 % of the cases for Newton, and no case that another method
//!   solves; the paper's method and the fixed point may give up where Newton solves, at most 5 %).
//!
//! Three bugs the property tests found have regression tests at the end of this file, and their
//! budgets are now 0 (the run still prints every occurrence; `TRIBO_PROPTEST_DUMP=DIR` writes the
//! URDF and scenario of each to DIR):
//! * "no assembly" of a Grashof crank-rocker or a slider-crank, which assemble at every crank
//!   angle (`crank_rocker_assembles_at_30_degree_steps`);
//! * the paper's method claiming self-locking ("the equations have no solution") where Newton
//!   finds a solution that balances power, with a preload or `<dynamics friction>`
//!   (`paper_method_does_not_claim_self_locking_with_a_preload`); the weaker methods now fall back
//!   to Newton, flagging the sample `solved_by:newton` (counted, for the record);
//! * two methods reporting different solutions that both solve the equations (several solutions
//!   of the friction problem at a sample): allowed only where one of the reports flags the sample
//!   (`several_friction_solutions_are_reported`).
//!
//! The mechanisms: lengths on a random overall scale (1 cm to 10 m), masses (log-uniform, 0.01 to
//! 100 kg), centres of mass off the pin line, inertias with a rotated principal frame, speeds 10 to
//! 3000 rpm either way, gravity of random size and direction in the plane, μ ≤ 0.5 with a pin radius
//! and friction model per joint, a third of the joints with a preload, a stiction velocity and
//! `<dynamics friction damping>`, a prismatic reaction arm or none, constant point forces away from
//! the centres of mass, a spring-damper to a fixed point (four-bar) and a tabulated periodic force
//! (slider-crank), every load sized against the mechanism's own inertial and weight forces.
//!
//! Counts: [`CASES`] four-bars and as many slider-cranks (2 × 1500, `PROPTEST_CASES` does
//! not change it), and 500 slider-cranks with strong friction
//! (`random_slider_cranks_at_high_friction`). The seed is fixed for CI (`TRIBO_PROPTEST_SEED=<u64>`
//! picks another; a failure prints the case that fails, shrunk).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use serde_json::Value;
use std::f64::consts::{PI, TAU};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use tribo::analysis::{Analysis, Options};
use tribo::model::Mechanism;
use tribo::report::Report;
use tribo::scene::{ModelChoice, Scene};
use tribo::solve::{Criterion, Method};

/// Cases per mechanism family.
const CASES: u32 = 1500;
/// Samples per case: one crank turn in 30° steps.
const SAMPLES: usize = 12;
const POWER_RTOL: f64 = 1e-9;
const METHOD_RTOL: f64 = 1e-8;
const G0: f64 = 9.80665;

fn config() -> Config {
    let seed = std::env::var("TRIBO_PROPTEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x7269_626f_2035);
    Config {
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        max_global_rejects: 100_000,
        ..Config::with_cases(CASES)
    }
}

// ------------------------------------------------------------------------------------------------
// Random ingredients
// ------------------------------------------------------------------------------------------------

/// Mass properties of a bar of length `len`, relative to it.
#[derive(Debug, Clone)]
struct Body {
    mass: f64,
    /// izz / (m len²).
    gyration: f64,
    /// ixx / izz (iyy = izz: a bar along x, so the principal moments are physical).
    ixx_frac: f64,
    /// Centre of mass along and across the bar, in bar lengths.
    com: [f64; 2],
    /// Yaw of the inertial frame.
    yaw: f64,
}

fn body() -> impl Strategy<Value = Body> {
    (
        -2.0f64..2.0,
        0.01f64..0.2,
        0.01f64..0.5,
        0.1f64..0.9,
        -0.2f64..0.2,
        -PI..PI,
    )
        .prop_map(|(lm, gyration, ixx_frac, along, across, yaw)| Body {
            mass: 10f64.powf(lm),
            gyration,
            ixx_frac,
            com: [along, across],
            yaw,
        })
}

/// `<tribo:friction>` of a revolute joint: μ, the pin radius as a fraction of the shortest
/// link, and the model.
#[derive(Debug, Clone)]
struct PinFriction {
    mu: f64,
    radius_frac: f64,
    linear: bool,
    extras: Extras,
}

/// The load-independent parts of a joint's friction, relative to the mechanism's units (the
/// torque or force unit, the crank speed): `preload` and `stiction_velocity` of
/// `<tribo:friction>`, `<dynamics friction damping>`.
#[derive(Debug, Clone, Default)]
struct Extras {
    preload: f64,
    stiction: f64,
    coulomb: f64,
    damping: f64,
}

fn extras() -> impl Strategy<Value = Extras> {
    prop_oneof![
        2 => Just(Extras::default()),
        1 => (0.0f64..0.05, 0.0f64..0.05, 0.0f64..0.05, 0.0f64..0.05).prop_map(
            |(preload, stiction, coulomb, damping)| Extras {
                preload,
                stiction,
                coulomb,
                damping,
            }
        ),
    ]
}

fn pin_friction() -> impl Strategy<Value = PinFriction> {
    pin_friction_upto(0.5)
}

/// A pin's friction with μ up to `mu_max`.
fn pin_friction_upto(mu_max: f64) -> impl Strategy<Value = PinFriction> {
    (0.0f64..=mu_max, 0.01f64..0.3, any::<bool>(), extras()).prop_map(
        |(mu, radius_frac, linear, extras)| PinFriction {
            mu,
            radius_frac,
            linear,
            extras,
        },
    )
}

/// The mechanism's units for the load-independent friction: effort (N·m for a revolute joint, N
/// for a prismatic one) and speed (rad/s or m/s).
#[derive(Clone, Copy)]
struct Units {
    effort: f64,
    speed: f64,
}

/// `<tribo:friction>` (with `head` holding μ and the joint kind's own attributes) and
/// `<dynamics>` of a joint.
fn friction_tags(head: Option<String>, x: &Extras, u: Units) -> String {
    let mut out = String::new();
    let extra_attrs = |out: &mut String| {
        if x.preload > 0.0 {
            out.push_str(&format!(" preload=\"{:e}\"", x.preload * u.effort));
        }
        if x.stiction > 0.0 {
            out.push_str(&format!(
                " stiction_velocity=\"{:e}\"",
                x.stiction * u.speed
            ));
        }
    };
    if let Some(head) = head {
        out.push_str(&format!("<tribo:friction {head}"));
        extra_attrs(&mut out);
        out.push_str("/>");
    }
    if x.coulomb > 0.0 || x.damping > 0.0 {
        out.push_str(&format!(
            "<dynamics friction=\"{:e}\" damping=\"{:e}\"/>",
            x.coulomb * u.effort,
            x.damping * u.effort / u.speed
        ));
    }
    out
}

fn pin_tag(f: &PinFriction, shortest: f64, u: Units) -> String {
    let head = (f.mu > 0.0).then(|| {
        format!(
            "mu=\"{:e}\" pin_radius=\"{:e}\" model=\"{}\"",
            f.mu,
            f.radius_frac * shortest,
            if f.linear {
                "linear"
            } else {
                "friction_circle"
            }
        )
    });
    friction_tags(head, &f.extras, u)
}

/// A force relative to the characteristic force, and where it acts (link frame, in link lengths).
#[derive(Debug, Clone)]
struct PointForce {
    force: [f64; 2],
    point: [f64; 2],
}

fn point_force() -> impl Strategy<Value = PointForce> {
    ([-3.0f64..3.0, -3.0f64..3.0], [-0.5f64..1.5, -0.5f64..0.5])
        .prop_map(|(force, point)| PointForce { force, point })
}

/// The drive and the environment.
#[derive(Debug, Clone)]
struct Motion {
    /// Overall length scale, m.
    scale: f64,
    rpm: f64,
    reverse: bool,
    start_deg: f64,
    /// Gravity as a multiple of g, and its direction in the plane.
    gravity: f64,
    gravity_angle: f64,
}

fn motion() -> impl Strategy<Value = Motion> {
    (
        -2.0f64..1.0,
        1.0f64..3.48,
        any::<bool>(),
        -180.0f64..180.0,
        prop_oneof![Just(0.0), 0.0f64..2.0],
        -PI..PI,
    )
        .prop_map(
            |(ls, lr, reverse, start_deg, gravity, gravity_angle)| Motion {
                scale: 10f64.powf(ls),
                rpm: 10f64.powf(lr),
                reverse,
                start_deg,
                gravity,
                gravity_angle,
            },
        )
}

impl Motion {
    fn omega(&self) -> f64 {
        let w = self.rpm * TAU / 60.0;
        if self.reverse {
            -w
        } else {
            w
        }
    }

    fn gravity_vec(&self) -> [f64; 3] {
        let g = self.gravity * G0;
        [
            g * self.gravity_angle.cos(),
            g * self.gravity_angle.sin(),
            0.0,
        ]
    }

    /// Forces are sized against this: the larger of the total weight (at 1 g) and the total
    /// mass times the crank's centripetal acceleration scale.
    fn force_unit(&self, total_mass: f64) -> f64 {
        total_mass * (G0 + self.scale * self.omega() * self.omega())
    }

    fn drive(&self, joint: &str) -> Value {
        let step = if self.reverse { -30.0 } else { 30.0 };
        serde_json::json!({
            "joint": joint,
            "speed": self.omega(),
            "start": format!("{}deg", self.start_deg),
            "step": format!("{step}deg"),
            "steps": SAMPLES,
        })
    }
}

fn inertial(b: &Body, len: f64) -> String {
    let izz = b.mass * len * len * b.gyration;
    format!(
        "<inertial><origin xyz=\"{:e} {:e} 0\" rpy=\"0 0 {:e}\"/><mass value=\"{:e}\"/>\
         <inertia ixx=\"{:e}\" ixy=\"0\" ixz=\"0\" iyy=\"{izz:e}\" iyz=\"0\" izz=\"{izz:e}\"/></inertial>",
        b.com[0] * len,
        b.com[1] * len,
        b.yaw,
        b.mass,
        b.ixx_frac * izz,
    )
}

fn rot(t: f64, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = t.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}

// ------------------------------------------------------------------------------------------------
// The four-bar
// ------------------------------------------------------------------------------------------------

/// A Grashof crank-rocker: ground O–Q of length d along x, crank a (the shortest link, driven),
/// coupler b, rocker c, with s + l < p + q.
#[derive(Debug, Clone)]
struct FourBar {
    motion: Motion,
    /// Ground, coupler, rocker, in units of the scale.
    d: f64,
    b: f64,
    c: f64,
    /// The crank as a fraction of its largest Grashof value.
    a_frac: f64,
    bodies: [Body; 3],
    friction: [PinFriction; 4],
    crank_load: PointForce,
    coupler_load: [f64; 2],
    rocker_load: PointForce,
    /// Stiffness (force units per length unit), damping, fixed end (in units of the scale), rest
    /// length (in units of the scale).
    spring: Option<(f64, f64, [f64; 2], f64)>,
}

fn four_bar() -> impl Strategy<Value = FourBar> {
    let lengths = (0.5f64..2.0, 0.5f64..2.0, 0.5f64..2.0).prop_filter(
        "a crank-rocker needs room for a crank: l < p + q with a margin",
        |&(d, b, c)| {
            let l = d.max(b).max(c);
            d + b + c - 2.0 * l > 0.1 * l
        },
    );
    let spring = prop_oneof![
        Just(None),
        (
            0.0f64..5.0,
            0.0f64..0.5,
            [-1.0f64..2.0, 0.5f64..2.0],
            0.2f64..2.0
        )
            .prop_map(Some),
    ];
    (
        motion(),
        lengths,
        0.1f64..0.9,
        [body(), body(), body()],
        [
            pin_friction(),
            pin_friction(),
            pin_friction(),
            pin_friction(),
        ],
        (point_force(), [-3.0f64..3.0, -3.0f64..3.0], point_force()),
        spring,
    )
        .prop_map(
            |(
                motion,
                (d, b, c),
                a_frac,
                bodies,
                friction,
                (crank_load, coupler_load, rocker_load),
                spring,
            )| {
                FourBar {
                    motion,
                    d,
                    b,
                    c,
                    a_frac,
                    bodies,
                    friction,
                    crank_load,
                    coupler_load,
                    rocker_load,
                    spring,
                }
            },
        )
}

impl FourBar {
    /// Link lengths in metres: crank, coupler, rocker, ground.
    fn lengths(&self) -> [f64; 4] {
        let (b, c, d) = (self.b, self.c, self.d);
        let l = d.max(b).max(c);
        // Crank-rocker: the crank shortest and a + l < p + q.
        let room = (d + b + c - 2.0 * l).min(b.min(c).min(d));
        let a = self.a_frac * room;
        let s = self.motion.scale;
        [a * s, b * s, c * s, d * s]
    }

    fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Coupler yaw relative to the crank and rocker yaw relative to the ground at crank angle 0
    /// (the upper assembly branch).
    fn closed_angles(&self) -> (f64, f64) {
        let [a, b, c, d] = self.lengths();
        let (p, q) = ([a, 0.0], [d, 0.0]);
        let dpq = q[0] - p[0];
        let along = (b * b - c * c + dpq * dpq) / (2.0 * dpq);
        let h = (b * b - along * along).sqrt();
        let cpt = [p[0] + along, h];
        (
            (cpt[1] - p[1]).atan2(cpt[0] - p[0]),
            (cpt[1] - q[1]).atan2(cpt[0] - q[0]),
        )
    }

    fn urdf(&self) -> String {
        let [a, b, c, d] = self.lengths();
        let shortest = a;
        let (gamma, delta) = self.closed_angles();
        let u = Units {
            effort: self.motion.force_unit(self.total_mass()) * a,
            speed: self.motion.omega().abs(),
        };
        let f = |k: usize| pin_tag(&self.friction[k], shortest, u);
        format!(
            r#"<?xml version="1.0"?>
<robot name="random_four_bar" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank">{ic}</link>
  <link name="coupler">{ib}</link>
  <link name="rocker">{ir}</link>
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/><child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>{f0}
  </joint>
  <joint name="coupler_joint" type="continuous">
    <parent link="crank"/><child link="coupler"/>
    <origin xyz="{a:e} 0 0" rpy="0 0 {gamma:e}"/><axis xyz="0 0 1"/>{f1}
  </joint>
  <joint name="rocker_joint" type="revolute">
    <parent link="ground"/><child link="rocker"/>
    <origin xyz="{d:e} 0 0" rpy="0 0 {delta:e}"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1e9" velocity="1e9"/>{f2}
  </joint>
  <tribo:loop_joint name="coupler_rocker" type="revolute">
    <parent link="coupler"/><child link="rocker"/>
    <origin xyz="{b:e} 0 0" rpy="0 0 0"/>
    <tribo:child_origin xyz="{c:e} 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>{f3}
  </tribo:loop_joint>
</robot>
"#,
            ic = inertial(&self.bodies[0], a),
            ib = inertial(&self.bodies[1], b),
            ir = inertial(&self.bodies[2], c),
            f0 = f(0),
            f1 = f(1),
            f2 = f(2),
            f3 = f(3),
        )
    }

    /// The loads, in newtons and metres (link frames).
    fn loads(&self) -> Vec<Load> {
        let [a, b, c, d] = self.lengths();
        let fu = self.motion.force_unit(self.total_mass());
        let s = self.motion.scale;
        let com = |k: usize, len: f64| {
            let bd = &self.bodies[k];
            [bd.com[0] * len, bd.com[1] * len]
        };
        let mut out = vec![
            Load::Force {
                link: "crank",
                point: [self.crank_load.point[0] * a, self.crank_load.point[1] * a],
                force: [self.crank_load.force[0] * fu, self.crank_load.force[1] * fu],
            },
            Load::Force {
                link: "coupler",
                point: com(1, b),
                force: [self.coupler_load[0] * fu, self.coupler_load[1] * fu],
            },
            Load::Force {
                link: "rocker",
                point: [self.rocker_load.point[0] * c, self.rocker_load.point[1] * c],
                force: [
                    self.rocker_load.force[0] * fu,
                    self.rocker_load.force[1] * fu,
                ],
            },
        ];
        if let Some((k, damping, anchor, rest)) = self.spring {
            let w = self.motion.omega().abs();
            out.push(Load::Spring {
                anchor: [anchor[0] * d, anchor[1] * s],
                link: "coupler",
                point: com(1, b),
                stiffness: k * fu / s,
                damping: damping * fu / (s * w),
                rest_length: rest * s,
            });
        }
        out
    }

    fn scenario(&self) -> Value {
        scenario_json(&self.motion, "crank_joint", &self.loads())
    }

    /// Where the test can place link points: the links hinged to the ground (crank about the
    /// origin, rocker about Q) get their angle from the centre of mass about the hinge.
    fn hinges(&self) -> Vec<(&'static str, [f64; 2])> {
        let [_, _, _, d] = self.lengths();
        vec![("crank", [0.0, 0.0]), ("rocker", [d, 0.0])]
    }
}

// ------------------------------------------------------------------------------------------------
// The slider-crank
// ------------------------------------------------------------------------------------------------

/// Crank r about the origin, rod l > r + |e|, piston on the line y = e along x.
#[derive(Debug, Clone)]
struct SliderCrank {
    motion: Motion,
    /// Crank in units of the scale; rod over crank; offset as a fraction of its largest value.
    r: f64,
    rod_ratio: f64,
    offset_frac: f64,
    bodies: [Body; 3],
    friction: [PinFriction; 3],
    slider_mu: f64,
    slider_extras: Extras,
    /// The piston's contact length along the guide, in crank lengths (None: friction μ|N|).
    reaction_arm: Option<f64>,
    crank_load: PointForce,
    rod_load: [f64; 2],
    piston_load: PointForce,
    /// A periodic table of the force magnitude against the crank angle (equally spaced over a
    /// turn), and its direction.
    table: (Vec<f64>, f64),
}

fn slider_crank() -> impl Strategy<Value = SliderCrank> {
    slider_crank_upto(0.5, 0.5)
}

/// A slider-crank with the pins' μ up to `pin_mu` and the slider's up to `slider_mu`.
fn slider_crank_upto(pin_mu: f64, slider_mu: f64) -> impl Strategy<Value = SliderCrank> {
    (
        motion(),
        (0.2f64..1.0, 1.5f64..5.0, -0.8f64..0.8),
        [body(), body(), body()],
        (
            [
                pin_friction_upto(pin_mu),
                pin_friction_upto(pin_mu),
                pin_friction_upto(pin_mu),
            ],
            (0.0f64..=slider_mu, extras()),
            prop_oneof![Just(None), (0.2f64..3.0).prop_map(Some)],
        ),
        (point_force(), [-3.0f64..3.0, -3.0f64..3.0], point_force()),
        (proptest::collection::vec(-3.0f64..3.0, 1..6), -PI..PI),
    )
        .prop_map(
            |(
                motion,
                (r, rod_ratio, offset_frac),
                bodies,
                (friction, (slider_mu, slider_extras), reaction_arm),
                (crank_load, rod_load, piston_load),
                table,
            )| SliderCrank {
                motion,
                r,
                rod_ratio,
                offset_frac,
                bodies,
                friction,
                slider_mu,
                slider_extras,
                reaction_arm,
                crank_load,
                rod_load,
                piston_load,
                table,
            },
        )
}

impl SliderCrank {
    /// Crank, rod, offset in metres.
    fn dims(&self) -> (f64, f64, f64) {
        let r = self.r * self.motion.scale;
        let l = r * self.rod_ratio;
        (r, l, self.offset_frac * (l - r))
    }

    fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// The piston pin at crank angle 0.
    fn x0(&self) -> f64 {
        let (r, l, e) = self.dims();
        r + (l * l - e * e).sqrt()
    }

    /// The piston's length for its inertia: the crank's.
    fn piston_len(&self) -> f64 {
        self.dims().0
    }

    fn urdf(&self) -> String {
        let (r, l, e) = self.dims();
        let beta0 = e.atan2((l * l - e * e).sqrt());
        let fu = self.motion.force_unit(self.total_mass());
        let w = self.motion.omega().abs();
        let u = Units {
            effort: fu * r,
            speed: w,
        };
        let f = |k: usize| pin_tag(&self.friction[k], r, u);
        let head = (self.slider_mu > 0.0).then(|| match self.reaction_arm {
            Some(a) => format!("mu=\"{:e}\" reaction_arm=\"{:e}\"", self.slider_mu, a * r),
            None => format!("mu=\"{:e}\"", self.slider_mu),
        });
        let slider = friction_tags(
            head,
            &self.slider_extras,
            Units {
                effort: fu,
                speed: w * r,
            },
        );
        format!(
            r#"<?xml version="1.0"?>
<robot name="random_slider_crank" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank">{ic}</link>
  <link name="rod">{ir}</link>
  <link name="piston">{ip}</link>
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/><child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>{f0}
  </joint>
  <joint name="crank_pin" type="continuous">
    <parent link="crank"/><child link="rod"/>
    <origin xyz="{r:e} 0 0" rpy="0 0 {beta0:e}"/><axis xyz="0 0 1"/>{f1}
  </joint>
  <joint name="slider" type="prismatic">
    <parent link="ground"/><child link="piston"/>
    <origin xyz="{x0:e} {e:e} 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1e9" upper="1e9" effort="1e9" velocity="1e9"/>{slider}
  </joint>
  <tribo:loop_joint name="piston_pin" type="revolute">
    <parent link="rod"/><child link="piston"/>
    <origin xyz="{l:e} 0 0" rpy="0 0 0"/>
    <tribo:child_origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>{f2}
  </tribo:loop_joint>
</robot>
"#,
            ic = inertial(&self.bodies[0], r),
            ir = inertial(&self.bodies[1], l),
            ip = inertial(&self.bodies[2], self.piston_len()),
            x0 = self.x0(),
            f0 = f(0),
            f1 = f(1),
            f2 = f(2),
        )
    }

    fn loads(&self) -> Vec<Load> {
        let (r, l, _) = self.dims();
        let fu = self.motion.force_unit(self.total_mass());
        let bd = &self.bodies[1];
        let p = self.piston_len();
        let (values, angle) = &self.table;
        vec![
            Load::Force {
                link: "crank",
                point: [self.crank_load.point[0] * r, self.crank_load.point[1] * r],
                force: [self.crank_load.force[0] * fu, self.crank_load.force[1] * fu],
            },
            Load::Force {
                link: "rod",
                point: [bd.com[0] * l, bd.com[1] * l],
                force: [self.rod_load[0] * fu, self.rod_load[1] * fu],
            },
            Load::Force {
                link: "piston",
                point: [self.piston_load.point[0] * p, self.piston_load.point[1] * p],
                force: [
                    self.piston_load.force[0] * fu,
                    self.piston_load.force[1] * fu,
                ],
            },
            Load::Table {
                link: "piston",
                point: [0.0, 0.0],
                direction: [angle.cos(), angle.sin()],
                values: values.iter().map(|v| v * fu).collect(),
            },
        ]
    }

    fn scenario(&self) -> Value {
        scenario_json(&self.motion, "crank_joint", &self.loads())
    }

    /// The crank is hinged at the origin; the piston translates (orientation 0).
    fn hinges(&self) -> Vec<(&'static str, [f64; 2])> {
        vec![("crank", [0.0, 0.0])]
    }
}

// ------------------------------------------------------------------------------------------------
// Loads: the scenario and their power
// ------------------------------------------------------------------------------------------------

#[derive(Debug, Clone)]
enum Load {
    /// A constant world force at a point of a link (link frame).
    Force {
        link: &'static str,
        point: [f64; 2],
        force: [f64; 2],
    },
    /// A spring-damper from a fixed world point to a point of a link.
    Spring {
        anchor: [f64; 2],
        link: &'static str,
        point: [f64; 2],
        stiffness: f64,
        damping: f64,
        rest_length: f64,
    },
    /// A force of tabulated magnitude (equally spaced over a crank turn from angle 0, periodic,
    /// linear in between) along a fixed direction.
    Table {
        link: &'static str,
        point: [f64; 2],
        direction: [f64; 2],
        values: Vec<f64>,
    },
}

fn scenario_json(motion: &Motion, joint: &str, loads: &[Load]) -> Value {
    let loads: Vec<Value> = loads
        .iter()
        .map(|l| match l {
            Load::Force { link, point, force } => serde_json::json!({
                "link": link, "point": [point[0], point[1], 0.0], "force": [force[0], force[1], 0.0]
            }),
            Load::Spring {
                anchor,
                link,
                point,
                stiffness,
                damping,
                rest_length,
            } => serde_json::json!({"spring": {
                "a": {"link": "world", "point": [anchor[0], anchor[1], 0.0]},
                "b": {"link": link, "point": [point[0], point[1], 0.0]},
                "stiffness": stiffness, "rest_length": rest_length, "damping": damping
            }}),
            Load::Table {
                link,
                point,
                direction,
                values,
            } => {
                let n = values.len();
                let points: Vec<Value> = values
                    .iter()
                    .enumerate()
                    .map(|(k, v)| serde_json::json!([TAU * k as f64 / n as f64, v]))
                    .collect();
                serde_json::json!({
                    "link": link, "point": [point[0], point[1], 0.0],
                    "direction": [direction[0], direction[1], 0.0],
                    "magnitude": {"points": points, "against": "angle"}
                })
            }
        })
        .collect();
    serde_json::json!({
        "schema": "tribo.scenario/1",
        "gravity": motion.gravity_vec(),
        "drive": motion.drive(joint),
        "loads": loads,
    })
}

/// The table of a [`Load::Table`] at crank angle `x`: linear between equally spaced points over
/// a turn, periodic.
fn table_value(values: &[f64], x: f64) -> f64 {
    let n = values.len();
    let h = TAU / n as f64;
    let x = x.rem_euclid(TAU);
    let k = ((x / h).floor() as usize).min(n - 1);
    let t = (x - k as f64 * h) / h;
    values[k] + (values[(k + 1) % n] - values[k]) * t
}

/// Positions and velocities of link points from a report step's link motions.
struct Points<'a> {
    mech: &'a Mechanism,
    step: &'a tribo::report::Step,
    /// Links hinged to the ground about z, with the hinge (world).
    hinges: &'a [(&'static str, [f64; 2])],
}

impl Points<'_> {
    /// World position and velocity of a point given in `link`'s frame. The link's angle comes from
    /// its centre of mass about its ground hinge, or is 0 for a link that only translates (the
    /// piston); a point at the centre of mass needs no angle.
    fn at(&self, link: &str, local: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let l = &self.mech.links[self.mech.link_id(link).unwrap()];
        let m = self.step.links.as_ref().unwrap().get(link).unwrap();
        let (com, v, w) = (
            [m.com[0], m.com[1]],
            [m.velocity[0], m.velocity[1]],
            m.angular_velocity[2],
        );
        let d_local = [local[0] - l.com[0], local[1] - l.com[1]];
        if d_local == [0.0, 0.0] {
            return (com, v);
        }
        let angle = match self.hinges.iter().find(|(n, _)| *n == link) {
            Some((_, hinge)) => {
                let r = [com[0] - hinge[0], com[1] - hinge[1]];
                r[1].atan2(r[0]) - l.com[1].atan2(l.com[0])
            }
            // The generators put points off the centre of mass only on the hinged links and on
            // the piston, which only translates along its guide (frame angle 0).
            None => {
                assert_eq!(link, "piston", "the test cannot place a point of {link}");
                0.0
            }
        };
        let d = rot(angle, d_local);
        let p = [com[0] + d[0], com[1] + d[1]];
        (p, [v[0] - w * d[1], v[1] + w * d[0]])
    }
}

fn load_power(loads: &[Load], pts: &Points, drive_angle: f64) -> f64 {
    loads
        .iter()
        .map(|l| match l {
            Load::Force { link, point, force } => {
                let (_, v) = pts.at(link, *point);
                force[0] * v[0] + force[1] * v[1]
            }
            Load::Spring {
                anchor,
                link,
                point,
                stiffness,
                damping,
                rest_length,
            } => {
                let (p, v) = pts.at(link, *point);
                let d = [p[0] - anchor[0], p[1] - anchor[1]];
                let len = d[0].hypot(d[1]);
                let ldot = (d[0] * v[0] + d[1] * v[1]) / len;
                -(stiffness * (len - rest_length) + damping * ldot) * ldot
            }
            Load::Table {
                link,
                point,
                direction,
                values,
            } => {
                let (_, v) = pts.at(link, *point);
                table_value(values, drive_angle) * (direction[0] * v[0] + direction[1] * v[1])
            }
        })
        .sum()
}

// ------------------------------------------------------------------------------------------------
// The checks
// ------------------------------------------------------------------------------------------------

/// What happened over a run, case by case.
#[derive(Default)]
struct Tally {
    family: &'static str,
    cases: AtomicUsize,
    /// Newton found no solution, for a reason the test cannot disprove (self-locking, …).
    refused: AtomicUsize,
    /// Newton refused, the paper's method or the fixed point solved: must not happen.
    newton_only_refused: AtomicUsize,
    /// Newton found no assembly, but every generated mechanism assembles at every crank angle
    /// (fixed bug, budget 0: `crank_rocker_assembles_at_30_degree_steps`).
    false_assembly: AtomicUsize,
    /// The paper's method or the fixed point gave up (did not converge, diverged) where Newton
    /// solved: allowed, they are the weaker methods.
    gave_up: AtomicUsize,
    /// The paper's method or the fixed point claimed self-locking (no solution) where Newton found
    /// one that balances power (fixed bug, budget 0: `paper_method_does_not_claim_self_locking_with_a_preload`).
    false_self_locking: AtomicUsize,
    /// Cases where another method found a different solution, which solves the equations too
    /// (several solutions, not flagged; budget 0: `several_friction_solutions_are_reported`).
    non_unique: AtomicUsize,
    /// Samples of the paper's method or the fixed point solved by Newton instead (flag
    /// `solved_by:newton`), for the record.
    fallbacks: AtomicUsize,
    /// Newton's samples flagged as (possibly) not unique, for the record.
    flagged_non_unique: AtomicUsize,
    examples: std::sync::Mutex<Vec<String>>,
}

impl Tally {
    fn note(&self, what: &str, msg: &str) {
        let mut ex = self.examples.lock().unwrap();
        if ex.len() < 12 {
            ex.push(format!("{what}: {msg}"));
        }
    }
}

/// Budgets of the bugs the property tests found, as a fraction of the cases (measured before the
/// fixes: about 0.1 %, 1.5 % and 0.1 % with the default seed; 0 since). Each has a regression test.
const KNOWN_FALSE_ASSEMBLY: f64 = 0.0;
const KNOWN_FALSE_SELF_LOCKING: f64 = 0.0;
const KNOWN_NON_UNIQUE: f64 = 0.0;

/// A refusal must be a `NoSolution` whose message names its sample and a cause.
fn acceptable_refusal(e: &tribo::Error) -> Result<String, TestCaseError> {
    match e {
        tribo::Error::NoSolution { sample, message } => {
            let names_sample = message.contains(&format!("sample {sample} "));
            let causes = [
                "self-locking",
                "singular",
                "did not converge",
                "diverged",
                "no assembly",
                "cannot assemble",
                "not finite",
            ];
            let has_cause = causes.iter().any(|c| message.contains(c));
            if names_sample && has_cause {
                Ok(message.clone())
            } else {
                Err(TestCaseError::fail(format!(
                    "a refusal must name the sample ({sample}) and a cause: {message}"
                )))
            }
        }
        other => Err(TestCaseError::fail(format!(
            "the analyser refused with an error that is not NoSolution: {other}"
        ))),
    }
}

fn run(scene: &Scene, method: Method) -> Result<Report, tribo::Error> {
    Analysis::new(scene).run(&Options {
        method,
        criterion: Criterion::Relative(1e-12),
        link_states: true,
    })
}

/// Every number of the report is finite (a NaN would be `null` in JSON).
fn all_finite(v: &Value, path: &mut String) -> Result<(), String> {
    match v {
        Value::Null => Err(format!("null (a NaN or infinity) at {path}")),
        Value::Number(n) if !n.as_f64().is_some_and(f64::is_finite) => {
            Err(format!("{n} at {path}"))
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                all_finite(x, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        Value::Object(o) => {
            for (k, x) in o {
                let len = path.len();
                path.push('.');
                path.push_str(k);
                all_finite(x, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

fn power_balance(
    mech: &Mechanism,
    report: &Report,
    gravity: [f64; 3],
    omega: f64,
    loads: &[Load],
    hinges: &[(&'static str, [f64; 2])],
) -> Result<(), TestCaseError> {
    let mut rows = Vec::new();
    let mut scale = 0.0f64;
    for s in &report.steps {
        let links = s.links.as_ref().expect("link states");
        let (mut dke, mut pg) = (0.0, 0.0);
        for (name, m) in &links.0 {
            let l = &mech.links[mech.link_id(name).unwrap()];
            dke += l.mass
                * (0..3)
                    .map(|i| m.velocity[i] * m.acceleration[i])
                    .sum::<f64>()
                + l.inertia[(2, 2)] * m.angular_velocity[2] * m.angular_acceleration[2];
            pg += l.mass * (0..3).map(|i| gravity[i] * m.velocity[i]).sum::<f64>();
        }
        let pts = Points {
            mech,
            step: s,
            hinges,
        };
        let angle = s.drive_positions.0[0].1;
        let pl = load_power(loads, &pts, angle);
        let mut pf = 0.0;
        for (name, j) in &s.joints.0 {
            let p = j.friction * j.relative_velocity;
            pf += p;
            rows.push((s.index, format!("joint {name} friction power"), p, 0.0));
        }
        let pd = s.drive_efforts.0[0].1 * omega;
        for x in [pd, dke, pg, pl, pf] {
            scale = scale.max(x.abs());
        }
        rows.push((s.index, "power balance".to_string(), pd, dke - pg - pl - pf));
    }
    for (k, what, got, want) in rows {
        let bad = if what == "power balance" {
            (got - want).abs() > POWER_RTOL * scale
        } else {
            got > POWER_RTOL * scale // friction must dissipate
        };
        if bad || got.is_nan() {
            return Err(TestCaseError::fail(format!(
                "sample {k}: {what}: {got:.12e} against {want:.12e} (scale {scale:.3e}, \
                 error {:.3e} of it)",
                (got - want).abs() / scale
            )));
        }
    }
    Ok(())
}

/// Drive efforts, reactions and friction of two reports agree to [`METHOD_RTOL`] of each
/// quantity's largest magnitude (a quantity that is zero but for round-off: of the largest of its
/// kind).
fn agree(a: &Report, b: &Report, label: &str) -> Result<(), TestCaseError> {
    // (quantity, is a moment, per-step values)
    let mut q: Vec<(String, bool, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut add =
        |name: String, moment: bool, x: f64, y: f64| match q.iter_mut().find(|e| e.0 == name) {
            Some(e) => {
                e.2.push(x);
                e.3.push(y);
            }
            None => q.push((name, moment, vec![x], vec![y])),
        };
    for (sa, sb) in a.steps.iter().zip(&b.steps) {
        for ((n, x), (_, y)) in sa.drive_efforts.0.iter().zip(&sb.drive_efforts.0) {
            add(format!("drive effort {n}"), true, *x, *y);
        }
        for ((n, ja), (_, jb)) in sa.joints.0.iter().zip(&sb.joints.0) {
            for c in 0..3 {
                add(format!("{n}.force[{c}]"), false, ja.force[c], jb.force[c]);
                add(format!("{n}.moment[{c}]"), true, ja.moment[c], jb.moment[c]);
            }
            add(
                format!("{n}.friction"),
                n != "slider",
                ja.friction,
                jb.friction,
            );
        }
    }
    let kind_scale = |moment: bool| {
        q.iter()
            .filter(|e| e.1 == moment)
            .flat_map(|e| e.2.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()))
    };
    let (fs, ms) = (kind_scale(false), kind_scale(true));
    for (name, moment, xa, xb) in &q {
        let floor = if *moment { ms } else { fs };
        let own = xa.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let scale = if own > 1e-12 * floor { own } else { floor };
        for (k, (x, y)) in xa.iter().zip(xb).enumerate() {
            let d = (x - y).abs();
            if d > METHOD_RTOL * scale || d.is_nan() {
                return Err(TestCaseError::fail(format!(
                    "{label}: {name} at sample {k}: newton {x:.12e}, other {y:.12e} \
                     (difference {:.3e} of {scale:.3e})",
                    (x - y).abs() / scale
                )));
            }
        }
    }
    Ok(())
}

/// With `TRIBO_PROPTEST_DUMP=DIR`, a refused case is written to DIR as `refused_N.urdf`,
/// `.json` and `.txt` (the message), named after the family, the method and a count, to look at
/// with `tribo analyse`.
fn dump(id: &str, urdf: &str, scenario: &str, message: &str) {
    let Some(dir) = std::env::var_os("TRIBO_PROPTEST_DUMP") else {
        return;
    };
    let dir = Path::new(&dir);
    let _ = std::fs::create_dir_all(dir);
    let _ = std::fs::write(dir.join(format!("{id}.urdf")), urdf);
    let _ = std::fs::write(dir.join(format!("{id}.json")), scenario);
    let _ = std::fs::write(dir.join(format!("{id}.txt")), message);
}

/// Everything about one case.
fn check_case(
    tally: &Tally,
    urdf: &str,
    scenario: &Value,
    omega: f64,
    loads: &[Load],
    hinges: &[(&'static str, [f64; 2])],
) -> Result<(), TestCaseError> {
    tally.cases.fetch_add(1, Ordering::Relaxed);
    let urdf_path = Path::new("random.urdf");
    let mech = tribo::urdf::parse_urdf(urdf, urdf_path)
        .map_err(|e| TestCaseError::fail(format!("the generated URDF is refused: {e}\n{urdf}")))?;
    let text = serde_json::to_string(scenario).unwrap();
    let scen = tribo::scenario::read::parse_scenario(&text, Path::new("random.json"))
        .map_err(|e| TestCaseError::fail(format!("the generated scenario is refused: {e}")))?;
    let scene = Scene::new(mech.clone(), &scen, ModelChoice::Auto)
        .map_err(|e| TestCaseError::fail(format!("the scene is refused: {e}")))?;
    if scene.model.name() != "planar" {
        return Err(TestCaseError::fail("not analysed as planar"));
    }
    let gravity = [scen.gravity[0], scen.gravity[1], scen.gravity[2]];
    let family = tally.family;
    let newton = match run(&scene, Method::Newton) {
        Ok(r) => r,
        Err(e) => {
            let msg = acceptable_refusal(&e)?;
            if msg.contains("no assembly") || msg.contains("cannot assemble") {
                let n = tally.false_assembly.fetch_add(1, Ordering::Relaxed);
                tally.note("newton, no assembly", &msg);
                dump(&format!("{family}_assembly_{n}"), urdf, &text, &msg);
                return Ok(());
            }
            let n = tally.refused.fetch_add(1, Ordering::Relaxed);
            tally.note("newton", &msg);
            dump(&format!("{family}_newton_{n}"), urdf, &text, &msg);
            // Where Newton finds no solution, neither may the others.
            for method in [Method::Paper, Method::FixedPoint] {
                if let Ok(other) = run(&scene, method) {
                    let ok = power_balance(&mech, &other, gravity, omega, loads, hinges);
                    tally.note(
                        "solved where newton refused",
                        &format!("{}: power balance {ok:?}", method.name()),
                    );
                    tally.newton_only_refused.fetch_add(1, Ordering::Relaxed);
                }
            }
            return Ok(());
        }
    };
    let mut path = String::new();
    all_finite(&newton.to_json(), &mut path).map_err(TestCaseError::fail)?;
    power_balance(&mech, &newton, gravity, omega, loads, hinges)?;
    let count = |r: &Report, what: &str| {
        r.steps
            .iter()
            .filter(|s| s.flags.iter().any(|f| f.contains(what)))
            .count()
    };
    let flagged = count(&newton, "unique") + count(&newton, "solutions");
    tally
        .flagged_non_unique
        .fetch_add(flagged, Ordering::Relaxed);
    let mut non_unique = false;
    for method in [Method::Paper, Method::FixedPoint] {
        match run(&scene, method) {
            Ok(other) => {
                tally
                    .fallbacks
                    .fetch_add(count(&other, "solved_by:"), Ordering::Relaxed);
                all_finite(&other.to_json(), &mut path).map_err(TestCaseError::fail)?;
                if let Err(disagreement) = agree(&newton, &other, method.name()) {
                    // Two different answers are acceptable only if both solve the equations: the
                    // other one balances power too and has a small residual. Then the friction
                    // problem has several solutions at that sample.
                    power_balance(&mech, &other, gravity, omega, loads, hinges).map_err(|e| {
                        TestCaseError::fail(format!(
                            "{disagreement}, and the {} solution is wrong: {e}",
                            method.name()
                        ))
                    })?;
                    let worst = other.steps.iter().map(|s| s.residual).fold(0.0, f64::max);
                    if worst > 1e-10 {
                        return Err(TestCaseError::fail(format!(
                            "{disagreement}, and the {} solution has residual {worst:e}",
                            method.name()
                        )));
                    }
                    // Then the samples where they differ must say so (a flag on either report).
                    if !non_unique && !flagged_where_different(&newton, &other) {
                        let n = tally.non_unique.fetch_add(1, Ordering::Relaxed);
                        let msg = disagreement.to_string();
                        tally.note("several solutions, not flagged", &msg);
                        dump(&format!("{family}_non_unique_{n}"), urdf, &text, &msg);
                        non_unique = true;
                    }
                }
            }
            Err(e) => {
                let msg = acceptable_refusal(&e)?;
                // Newton's solution balances power: "no solution" is false.
                let (counter, what) = if msg.contains("self-locking") {
                    (&tally.false_self_locking, "false self-locking")
                } else {
                    (&tally.gave_up, "gave up")
                };
                let n = counter.fetch_add(1, Ordering::Relaxed);
                tally.note(&format!("{}, {what}", method.name()), &msg);
                dump(
                    &format!("{family}_{}_{n}", method.name()),
                    urdf,
                    &text,
                    &msg,
                );
            }
        }
    }
    Ok(())
}

/// Whether every sample where the two reports' drive efforts differ (beyond 1e-8 of the
/// trajectory's largest effort) carries a flag of several or possibly several solutions in one of
/// them.
fn flagged_where_different(a: &Report, b: &Report) -> bool {
    let scale = a
        .steps
        .iter()
        .flat_map(|s| s.drive_efforts.0.iter().map(|e| e.1.abs()))
        .fold(0.0f64, f64::max);
    let says = |flags: &[String]| {
        flags
            .iter()
            .any(|f| f.contains("unique") || f.contains("solutions"))
    };
    a.steps.iter().zip(&b.steps).all(|(sa, sb)| {
        let differ = sa
            .drive_efforts
            .0
            .iter()
            .zip(&sb.drive_efforts.0)
            .any(|(x, y)| (x.1 - y.1).abs() > 1e-8 * scale);
        !differ || says(&sa.flags) || says(&sb.flags)
    })
}

fn finish(tally: &Tally) {
    finish_with(tally, CASES as usize, 0.02);
}

/// The checks over a run of at least `min_cases`, Newton refusing at most `max_refused` of them.
fn finish_with(tally: &Tally, min_cases: usize, max_refused: f64) {
    let get = |c: &AtomicUsize| c.load(Ordering::Relaxed);
    let cases = get(&tally.cases);
    let family = tally.family;
    let (refused, newton_only, false_assembly) = (
        get(&tally.refused),
        get(&tally.newton_only_refused),
        get(&tally.false_assembly),
    );
    let (gave_up, false_locking, non_unique) = (
        get(&tally.gave_up),
        get(&tally.false_self_locking),
        get(&tally.non_unique),
    );
    eprintln!(
        "{family}: {cases} cases; Newton refused {refused} (and {false_assembly} false 'no \
         assembly'); the other methods gave up {gave_up} times and claimed self-locking falsely \
         {false_locking} times; {non_unique} cases with several solutions not flagged; {} \
         samples of theirs solved by Newton instead; {} of Newton's samples flagged as not unique",
        get(&tally.fallbacks),
        get(&tally.flagged_non_unique),
    );
    for e in tally.examples.lock().unwrap().iter() {
        eprintln!("  {e}");
    }
    let share = |n: usize| n as f64 / cases as f64;
    assert!(cases >= min_cases, "{family}: only {cases} cases ran");
    assert!(
        share(refused) <= max_refused,
        "{family}: Newton refused {refused} of {cases} cases"
    );
    assert_eq!(
        newton_only, 0,
        "{family}: another method solved where Newton refused"
    );
    assert!(
        share(gave_up) <= 0.05,
        "{family}: the paper's method or the fixed point gave up {gave_up} times in {cases} cases"
    );
    assert!(
        share(false_assembly) <= KNOWN_FALSE_ASSEMBLY,
        "{family}: {false_assembly} false 'no assembly' in {cases} cases"
    );
    assert!(
        share(false_locking) <= KNOWN_FALSE_SELF_LOCKING,
        "{family}: {false_locking} false self-locking claims in {cases} cases"
    );
    assert!(
        share(non_unique) <= KNOWN_NON_UNIQUE,
        "{family}: {non_unique} cases with several solutions in {cases}"
    );
}

#[test]
fn random_four_bars() {
    let tally = Tally {
        family: "four_bar",
        ..Tally::default()
    };
    let mut runner = TestRunner::new(config());
    let result = runner.run(&four_bar(), |fb| {
        let hinges = fb.hinges();
        check_case(
            &tally,
            &fb.urdf(),
            &fb.scenario(),
            fb.motion.omega(),
            &fb.loads(),
            &hinges,
        )
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    finish(&tally);
}

#[test]
fn random_slider_cranks() {
    let tally = Tally {
        family: "slider_crank",
        ..Tally::default()
    };
    let mut runner = TestRunner::new(config());
    let result = runner.run(&slider_crank(), |sc| {
        let hinges = sc.hinges();
        check_case(
            &tally,
            &sc.urdf(),
            &sc.scenario(),
            sc.motion.omega(),
            &sc.loads(),
            &hinges,
        )
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    finish(&tally);
}

/// Slider-cranks with strong friction (the pins' μ up to 1, the slider's up to 2, where it locks
/// for rod ratios below about 2.2): many cases self-lock somewhere, and Newton's refusal is then
/// accepted (its message must name the sample and the cause). Every case it solves must pass the
/// same checks as above; in particular the paper's method and the fixed point must not claim
/// self-locking where Newton solves (they fall back to it), and where two methods find different
/// solutions the sample must be flagged. Measured with the default seed: Newton refuses 136 of
/// the 500 cases (self-locking), 121 of its samples are flagged as not unique, and 107 samples of
/// the other two methods are Newton's (`solved_by:newton`).
#[test]
fn random_slider_cranks_at_high_friction() {
    const HIGH_CASES: u32 = 500;
    let tally = Tally {
        family: "slider_crank_high_friction",
        ..Tally::default()
    };
    let mut runner = TestRunner::new(Config {
        cases: HIGH_CASES,
        ..config()
    });
    let result = runner.run(&slider_crank_upto(1.0, 2.0), |sc| {
        let hinges = sc.hinges();
        check_case(
            &tally,
            &sc.urdf(),
            &sc.scenario(),
            sc.motion.omega(),
            &sc.loads(),
            &hinges,
        )
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    finish_with(&tally, HIGH_CASES as usize, 0.5);
    assert!(
        tally.flagged_non_unique.load(Ordering::Relaxed) > 0,
        "strong friction and no sample flagged as not unique: the criterion never fires"
    );
}

// ------------------------------------------------------------------------------------------------
// Regression tests of the bugs the property tests found (fixed; their budgets above are 0)
// ------------------------------------------------------------------------------------------------

/// A Grashof crank-rocker (crank 0.7, coupler 0.9, rocker 1.0, ground 0.9: s + l = 1.7 < p + q =
/// 1.8, the crank shortest) assembles at every crank angle, but driven in 30° steps from 0° the
/// analyser reports "no assembly: the loops do not close (remaining constraint error 5.2e-1)" at
/// sample 1 (30°). A single sample at 30°, or 25° steps, succeed: the continuation from one sample
/// to the next (`Analysis::position`: Taylor prediction over the whole step, then the step split
/// in pieces of at most 0.2 rad started from that prediction) loses the loop. No friction, no loads.
/// Fixed (moves longer than 0.2 rad by continuation in the drive coordinate, each piece predicted
/// along the path's tangent): the result must also be on the same assembly branch as a run in 5°
/// steps (the samples at the same crank angles agree), not merely assembled, in steps from 30° to
/// 120°.
#[test]
fn crank_rocker_assembles_at_30_degree_steps() {
    let inertial = |x: f64| {
        format!(
            "<inertial><origin xyz=\"{x} 0 0\"/><mass value=\"1\"/><inertia ixx=\"1e-4\" \
             ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial>"
        )
    };
    let urdf = format!(
        r#"<robot name="crank_rocker" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank">{}</link>
  <link name="coupler">{}</link>
  <link name="rocker">{}</link>
  <joint name="crank_joint" type="continuous"><parent link="ground"/><child link="crank"/><axis xyz="0 0 1"/></joint>
  <joint name="coupler_joint" type="continuous"><parent link="crank"/><child link="coupler"/><origin xyz="0.7 0 0" rpy="0 0 2.000571758099424"/><axis xyz="0 0 1"/></joint>
  <joint name="rocker_joint" type="continuous"><parent link="ground"/><child link="rocker"/><origin xyz="0.9 0 0" rpy="0 0 2.183400474843519"/><axis xyz="0 0 1"/></joint>
  <tribo:loop_joint name="coupler_rocker" type="revolute"><parent link="coupler"/><child link="rocker"/><origin xyz="0.9 0 0"/><tribo:child_origin xyz="1.0 0 0"/><axis xyz="0 0 1"/></tribo:loop_joint>
</robot>"#,
        inertial(0.35),
        inertial(0.45),
        inertial(0.5)
    );
    let analyse = |step: &str, steps: usize| {
        let scenario = format!(
            r#"{{"gravity": [0, 0, 0],
        "drive": {{"joint": "crank_joint", "speed": 1.0, "start": "0deg", "step": "{step}", "steps": {steps}}}}}"#
        );
        let mech = tribo::urdf::parse_urdf(&urdf, Path::new("crank_rocker.urdf")).unwrap();
        let scen = tribo::scenario::read::parse_scenario(&scenario, Path::new("crank_rocker.json"))
            .unwrap();
        let scene = Scene::new(mech, &scen, ModelChoice::Auto).unwrap();
        run(&scene, Method::Newton).unwrap_or_else(|e| panic!("{step} steps: {e}"))
    };
    let fine = analyse("5deg", 72);
    // Up to steps of a third of a turn, where a Newton step from the prediction lands on the other
    // assembly branch or nowhere: every sample on the branch the 5° run follows.
    for degrees in [30, 45, 60, 90, 120] {
        let coarse = analyse(&format!("{degrees}deg"), 360 / degrees);
        let mut same_angles = fine.clone();
        same_angles.steps = fine.steps.iter().step_by(degrees / 5).cloned().collect();
        assert_eq!(same_angles.steps.len(), coarse.steps.len());
        if let Err(e) = agree(
            &same_angles,
            &coarse,
            &format!("{degrees}° steps against 5° steps"),
        ) {
            panic!("{e}");
        }
    }
}

/// robots/slider_crank.urdf with `preload="1000"` (N) on the slider's friction: Newton and the
/// fixed point solve every sample, but `--method paper` stops at sample 14 with "self-locking: the
/// equations have no solution with the friction of joints `crank_joint`, `crank_pin`, `slider`,
/// `piston_pin` together opposing the motion". The equations have a solution (Newton's, which
/// balances power). The paper's secant iteration does not converge with a preload (a non-homogeneous
/// law), and `solve::unsatisfiable_friction` then tests subsets of the terms but never the full set:
/// every joint "locks together" when the full set is solvable too. Fixed: where the paper's method
/// (or the fixed point) gives up, Newton from the frictionless start solves the sample, which is
/// flagged `solved_by:newton`; `unsatisfiable_friction` first tries the full set.
#[test]
fn paper_method_does_not_claim_self_locking_with_a_preload() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/slider_crank.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let slider = "<tribo:friction mu=\"0.3\"/>";
    assert_eq!(
        text.matches(slider).count(),
        1,
        "the shipped slider-crank changed"
    );
    let urdf = text.replace(slider, "<tribo:friction mu=\"0.3\" preload=\"1000\"/>");
    let mech = tribo::urdf::parse_urdf(&urdf, &path).unwrap();
    let scen = tribo::scenario::read::read_scenario(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/slider_crank.json"),
    )
    .unwrap();
    let scene = Scene::new(mech, &scen, ModelChoice::Auto).unwrap();
    let newton = run(&scene, Method::Newton).unwrap_or_else(|e| panic!("newton: {e}"));
    match run(&scene, Method::Paper) {
        Ok(paper) => {
            if let Err(e) = agree(&newton, &paper, "paper") {
                panic!("{e}");
            }
            // Where the paper's secant gave up (sample 14 on), the sample says Newton solved it.
            assert!(
                paper.steps[14]
                    .flags
                    .iter()
                    .any(|f| f == "solved_by:newton"),
                "{:?}",
                paper.steps[14].flags
            );
        }
        Err(e) => assert!(
            !e.to_string().contains("self-locking"),
            "Newton solves every sample, yet: {e}"
        ),
    }
}

/// A slider-crank (shrunk by proptest) where the friction equations have two solutions at sample 9
/// (crank at 90°, turning backwards at 10 rpm, a 90 N load on the rod): Newton, warm-started
/// along the trajectory, reports a drive torque of −23.11 N·m with a guide normal force of +63.5
/// N; the paper's method and the fixed point, started from the frictionless solution, report
/// −17.33 N·m with −4.19 N. Both have a residual below 1e-15 and both balance power. The report
/// gives one of them without a word. Expected: the sample is flagged (or refused) as not unique.
/// Fixed (`solve::uniqueness`): Newton's solution has the friction-augmented matrix oriented
/// against φ_qᵀ (`several_friction_solutions`), the other one has it so with the guide's load
/// reversed (`friction_solution_may_not_be_unique`).
#[test]
fn several_friction_solutions_are_reported() {
    let urdf = r#"<?xml version="1.0"?>
<robot name="random_slider_crank" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank"><inertial><origin xyz="0.02 0 0" rpy="0 0 0"/><mass value="1"/><inertia ixx="4e-6" ixy="0" ixz="0" iyy="4e-4" iyz="0" izz="4e-4"/></inertial></link>
  <link name="rod"><inertial><origin xyz="0.03 5.76794712950148e-2 0" rpy="0 0 0"/><mass value="1"/><inertia ixx="9e-6" ixy="0" ixz="0" iyy="9e-4" iyz="0" izz="9e-4"/></inertial></link>
  <link name="piston"><inertial><origin xyz="0.02 0 0" rpy="0 0 0"/><mass value="1"/><inertia ixx="4e-6" ixy="0" ixz="0" iyy="4e-4" iyz="0" izz="4e-4"/></inertial></link>
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/><child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="crank_pin" type="continuous">
    <parent link="crank"/><child link="rod"/>
    <origin xyz="0.2 0 0" rpy="0 0 -2.6330959025646583e-1"/><axis xyz="0 0 1"/>
    <tribo:friction mu="4.5179333198727506e-1" pin_radius="4.1644514238257935e-2" model="friction_circle"/>
  </joint>
  <joint name="slider" type="prismatic">
    <parent link="ground"/><child link="piston"/>
    <origin xyz="4.8966015673426655e-1 -7.808324788762415e-2 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1e9" upper="1e9" effort="1e9" velocity="1e9"/>
    <tribo:friction mu="3.982805580923087e-1"/>
  </joint>
  <tribo:loop_joint name="piston_pin" type="revolute">
    <parent link="rod"/><child link="piston"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <tribo:child_origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </tribo:loop_joint>
</robot>"#;
    let scenario = r#"{"gravity": [0, 0, 0],
        "drive": {"joint": "crank_joint", "speed": -1.0471975511965976, "start": "0deg", "step": "-30deg", "steps": 12},
        "loads": [{"link": "rod", "point": [0.03, 0.0576794712950148, 0], "force": [-76.69304365985668, 47.94717227099793, 0]}]}"#;
    let mech = tribo::urdf::parse_urdf(urdf, Path::new("non_unique.urdf")).unwrap();
    let scen =
        tribo::scenario::read::parse_scenario(scenario, Path::new("non_unique.json")).unwrap();
    let scene = Scene::new(mech, &scen, ModelChoice::Auto).unwrap();
    let newton = match run(&scene, Method::Newton) {
        Ok(r) => r,
        Err(e) => {
            // Refusing the sample, saying why, is an acceptable answer too.
            assert!(e.to_string().contains("sample 9"), "{e}");
            return;
        }
    };
    let paper = run(&scene, Method::Paper).unwrap();
    let (a, b) = (&newton.steps[9], &paper.steps[9]);
    let (ta, tb) = (a.drive_efforts.0[0].1, b.drive_efforts.0[0].1);
    assert!(
        a.residual < 1e-12 && b.residual < 1e-12,
        "both are solutions of the equations"
    );
    // Both reports must say it: the solution on the folded sheet (Newton's here) as
    // `several_friction_solutions`, the other one at least as possibly not unique.
    if (ta - tb).abs() > 1e-8 * ta.abs() {
        let says = |flags: &[String]| {
            flags
                .iter()
                .any(|f| f.contains("unique") || f.contains("solutions"))
        };
        assert!(
            says(&a.flags) && says(&b.flags),
            "sample 9 has two solutions (drive torque {ta} and {tb} N·m), but the reports say \
             nothing: flags {:?} and {:?}",
            a.flags,
            b.flags
        );
    }
}
