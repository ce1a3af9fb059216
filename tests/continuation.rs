//! Following the assembly branch from sample to sample (`Analysis::position`): random Grashof
//! crank-rockers sampled in long crank steps (up to half a turn) must give, at every sample, what
//! the same mechanism gives sampled finely — the same branch, not merely an assembly. And near
//! the change point (s + l = p + q, where the two assembly branches come close) in short steps.
//!
//! The reference is the analysis in 5° (or 1°) steps of the same scenario; the quantity compared is
//! the drive torque (no friction, no gravity, unit masses: inertia alone, which differs between the
//! branches). The geometry of the first configuration is computed here, on the upper branch.

use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::scene::{ModelChoice, Scene};

/// A crank-rocker with crank `a`, coupler `b`, rocker `c`, ground `d`, written assembled at crank
/// angle 0 on the branch with the coupler-rocker pin above the ground line; None if it cannot be.
fn urdf(a: f64, b: f64, c: f64, d: f64) -> Option<String> {
    // The pin P: on the circle of radius b about the crank tip (a, 0) and of radius c about (d, 0).
    let dx = d - a;
    let along = (b * b - c * c + dx * dx) / (2.0 * dx.abs());
    let h2 = b * b - along * along;
    if h2 <= 0.0 {
        return None;
    }
    let (px, py) = (a + along * dx.signum(), h2.sqrt());
    let (coupler, rocker) = (py.atan2(px - a), py.atan2(px - d));
    let inertial = |x: f64| {
        format!(
            "<inertial><origin xyz=\"{x} 0 0\"/><mass value=\"1\"/><inertia ixx=\"1e-4\" \
             ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial>"
        )
    };
    Some(format!(
        r#"<robot name="crank_rocker" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank">{}</link>
  <link name="coupler">{}</link>
  <link name="rocker">{}</link>
  <joint name="crank_joint" type="continuous"><parent link="ground"/><child link="crank"/><axis xyz="0 0 1"/></joint>
  <joint name="coupler_joint" type="continuous"><parent link="crank"/><child link="coupler"/><origin xyz="{a} 0 0" rpy="0 0 {coupler}"/><axis xyz="0 0 1"/></joint>
  <joint name="rocker_joint" type="continuous"><parent link="ground"/><child link="rocker"/><origin xyz="{d} 0 0" rpy="0 0 {rocker}"/><axis xyz="0 0 1"/></joint>
  <tribo:loop_joint name="coupler_rocker" type="revolute"><parent link="coupler"/><child link="rocker"/><origin xyz="{b} 0 0"/><tribo:child_origin xyz="{c} 0 0"/><axis xyz="0 0 1"/></tribo:loop_joint>
</robot>"#,
        inertial(a / 2.0),
        inertial(b / 2.0),
        inertial(c / 2.0)
    ))
}

/// The drive torque at every sample, crank from 0° in `step`° steps.
fn torques(urdf: &str, step: usize, steps: usize) -> Result<Vec<f64>, String> {
    let scenario = format!(
        r#"{{"gravity": [0, 0, 0], "drive": {{"joint": "crank_joint", "speed": 1.0, "start": "0deg", "step": "{step}deg", "steps": {steps}}}}}"#
    );
    let mech =
        tribo::urdf::parse_urdf(urdf, Path::new("crank_rocker.urdf")).map_err(|e| e.to_string())?;
    let scen = tribo::scenario::read::parse_scenario(&scenario, Path::new("crank_rocker.json"))
        .map_err(|e| e.to_string())?;
    let scene = Scene::new(mech, &scen, ModelChoice::Auto).map_err(|e| e.to_string())?;
    let report = Analysis::new(&scene)
        .run(&Options::default())
        .map_err(|e| e.to_string())?;
    Ok(report
        .steps
        .iter()
        .map(|s| s.drive_efforts.0[0].1)
        .collect())
}

/// A small deterministic generator (the cases are the same on every run).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Analyses each mechanism in each of `steps` (degrees) and in `fine` degrees; returns the
/// number of runs compared and the failures (a refusal, or a sample off the fine run's branch).
fn compare(mechanisms: &[[f64; 4]], fine: usize, steps: &[usize]) -> (usize, Vec<String>) {
    let (mut runs, mut bad) = (0, Vec::new());
    for &[a, b, c, d] in mechanisms {
        let text = urdf(a, b, c, d).expect("the generated mechanism assembles");
        let reference = torques(&text, fine, 360 / fine).expect("the fine run succeeds");
        let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for &step in steps {
            runs += 1;
            match torques(&text, step, 360 / step) {
                Ok(coarse) => {
                    let off = coarse
                        .iter()
                        .enumerate()
                        .find(|(k, x)| (*x - reference[k * step / fine]).abs() > 1e-7 * scale);
                    if let Some((k, x)) = off {
                        bad.push(format!(
                            "[{a}, {b}, {c}, {d}] in {step}° steps: sample {k} has torque {x}, \
                             the {fine}° run {}",
                            reference[k * step / fine]
                        ));
                    }
                }
                Err(e) => bad.push(format!("[{a}, {b}, {c}, {d}] in {step}° steps: {e}")),
            }
        }
    }
    (runs, bad)
}

#[test]
fn long_crank_steps_stay_on_the_branch() {
    let mut rng = Lcg(12345);
    let mut mechanisms = Vec::new();
    while mechanisms.len() < 60 {
        let a = 0.1 + 0.3 * rng.next();
        let (b, c, d) = (0.5 + rng.next(), 0.5 + rng.next(), 0.5 + rng.next());
        let longest = b.max(c).max(d);
        // Grashof with the crank shortest, not too close to the change point.
        if a + longest < b + c + d - longest - 1e-3 && urdf(a, b, c, d).is_some() {
            mechanisms.push([a, b, c, d]);
        }
    }
    let (runs, bad) = compare(&mechanisms, 5, &[15, 30, 45, 60, 90, 120, 180]);
    assert!(runs >= 400);
    assert!(
        bad.is_empty(),
        "{} of {runs}:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn short_steps_near_the_change_point_stay_on_the_branch() {
    let mut rng = Lcg(54321);
    let mut mechanisms = Vec::new();
    while mechanisms.len() < 40 {
        let a = 0.1 + 0.3 * rng.next();
        let (b, c) = (0.5 + rng.next(), 0.5 + rng.next());
        // The ground the longest link, s + l = p + q − ε with ε from 1e-4 to 1e-1.
        let d = b + c - a - 1e-4 * 10f64.powf(3.0 * rng.next());
        if urdf(a, b, c, d).is_some() {
            mechanisms.push([a, b, c, d]);
        }
    }
    let (runs, bad) = compare(&mechanisms, 1, &[5, 10, 12, 20, 30]);
    assert!(
        bad.is_empty(),
        "{} of {runs}:\n{}",
        bad.len(),
        bad.join("\n")
    );
}
