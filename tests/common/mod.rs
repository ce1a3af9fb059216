//! Shared helpers for the independent verification tests (`slider_crank_newton_euler`,
//! `power_balance`).
//!
//! Nothing here uses the `tribo` library: the analyser is run through its command line and its JSON
//! report is read back, and the reference is written out from first principles (closed-form
//! slider-crank kinematics, per-body Newton–Euler equations in the plane, solved by a Newton
//! iteration with a finite-difference Jacobian).
//!
//! Sign and frame conventions (contract, `/work/shared/spec/interface.md` §4):
//! * `force`/`moment` of a joint: constraint reaction of the PARENT link on the CHILD link, world
//!   frame, at the joint frame's origin on the child side (a tree joint: the child link's frame
//!   origin; a loop joint: its `child_origin`), without friction and drive effort;
//! * `friction`: friction torque/force on the child about/along the joint axis;
//! * `relative_velocity`: child relative to parent about/along the axis;
//! * `drive_efforts`: the actuator's effort on the child, friction included.

#![allow(dead_code)]

use assert_cmd::Command;
use nalgebra::{SMatrix, SVector};
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use tempfile::TempDir;

/// Standard gravity, m/s².
pub const G0: f64 = 9.80665;

/// A crank speed in rpm, as rad/s.
pub fn rpm(n: f64) -> f64 {
    n * 2.0 * PI / 60.0
}

// ------------------------------------------------------------------------------------------------
// Running the analyser
// ------------------------------------------------------------------------------------------------

/// A URDF and a scenario written into a temporary directory (kept alive as long as this is).
pub struct CaseFiles {
    pub dir: TempDir,
    pub urdf: PathBuf,
    pub scenario: PathBuf,
}

/// Write `urdf` and `scenario` into a fresh temporary directory.
pub fn write_case(urdf: &str, scenario: &Value) -> CaseFiles {
    let dir = tempfile::tempdir().expect("temporary directory");
    let urdf_path = dir.path().join("mechanism.urdf");
    let scen_path = dir.path().join("scenario.json");
    std::fs::write(&urdf_path, urdf).expect("write URDF");
    std::fs::write(&scen_path, serde_json::to_string_pretty(scenario).unwrap())
        .expect("write scenario");
    CaseFiles {
        dir,
        urdf: urdf_path,
        scenario: scen_path,
    }
}

/// Run `tribo analyse URDF --scenario SCEN --format json EXTRA…` and parse the report.
/// Panics with the exit code and stderr when the analyser fails.
pub fn analyse(urdf: &Path, scenario: &Path, extra: &[&str]) -> Value {
    let out = Command::cargo_bin("tribo")
        .expect("the tribo binary")
        .arg("analyse")
        .arg(urdf)
        .arg("--scenario")
        .arg(scenario)
        .args(["--format", "json"])
        .args(extra)
        .output()
        .expect("run tribo");
    assert!(
        out.status.success(),
        "tribo analyse {} --scenario {} {:?} failed with {:?}\nstderr:\n{}",
        urdf.display(),
        scenario.display(),
        extra,
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "the report is not JSON ({e}); stdout starts with:\n{}",
            String::from_utf8_lossy(&out.stdout[..out.stdout.len().min(2000)])
        )
    })
}

/// The `steps` array of a report.
pub fn steps(report: &Value) -> &[Value] {
    report["steps"]
        .as_array()
        .unwrap_or_else(|| panic!("report has no `steps` array"))
}

/// A number at a path of object keys, panicking with the path when it is missing.
pub fn num(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("expected a number at {path:?}, found {x}"))
}

/// A 3-vector at a path of object keys.
pub fn vec3(v: &Value, path: &[&str]) -> [f64; 3] {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    let a = x
        .as_array()
        .unwrap_or_else(|| panic!("expected a 3-vector at {path:?}, found {x}"));
    assert_eq!(a.len(), 3, "expected a 3-vector at {path:?}, found {x}");
    [0, 1, 2].map(|i| a[i].as_f64().expect("number"))
}

// ------------------------------------------------------------------------------------------------
// Comparing series
// ------------------------------------------------------------------------------------------------

/// Collects comparisons of whole trajectories and reports every failing quantity at once, with its
/// worst sample.
#[derive(Default)]
pub struct Checker {
    failures: Vec<String>,
    pub checked: usize,
    /// The largest error relative to its quantity's scale seen so far, and where.
    worst: Option<(f64, String)>,
}

impl Checker {
    pub fn new() -> Self {
        Self::default()
    }

    /// Compare `got` with `want` sample by sample: `|got − want| ≤ rtol·scale`, where
    /// `scale = max(max |want|, floor)`; `floor` is used for quantities that are (nearly) zero
    /// along the whole trajectory, and should be a magnitude of the same dimension.
    pub fn series(&mut self, name: &str, want: &[f64], got: &[f64], floor: f64, rtol: f64) {
        assert_eq!(want.len(), got.len(), "{name}: lengths differ");
        let scale = want.iter().fold(floor, |m, w| m.max(w.abs()));
        let mut worst: Option<(usize, f64)> = None;
        let mut bad = 0;
        for (k, (w, g)) in want.iter().zip(got).enumerate() {
            let err = (g - w).abs();
            let rel = if scale > 0.0 { err / scale } else { err };
            if self
                .worst
                .as_ref()
                .is_none_or(|(r, _)| rel > *r || rel.is_nan())
            {
                self.worst = Some((rel, format!("{name} at step {k}")));
            }
            if err > rtol * scale || err.is_nan() {
                bad += 1;
                if worst.is_none_or(|(_, e)| err > e || err.is_nan()) {
                    worst = Some((k, err));
                }
            }
        }
        self.checked += want.len();
        if let Some((k, err)) = worst {
            self.failures.push(format!(
                "{name}: {bad}/{} samples off; worst at step {k}: expected {:.12e}, got {:.12e} \
                 (error {:.3e} = {:.3e} of scale {:.6e})",
                want.len(),
                want[k],
                got[k],
                err,
                err / scale,
                scale
            ));
        }
    }

    /// Compare 3-vectors component-wise, with one scale for the quantity: the largest Euclidean
    /// norm of `want` over the trajectory (or `floor`).
    pub fn vectors(
        &mut self,
        name: &str,
        want: &[[f64; 3]],
        got: &[[f64; 3]],
        floor: f64,
        rtol: f64,
    ) {
        let scale = want.iter().fold(floor, |m, w| {
            m.max((w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt())
        });
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            let w: Vec<f64> = want.iter().map(|v| v[c]).collect();
            let g: Vec<f64> = got.iter().map(|v| v[c]).collect();
            self.series(&format!("{name}.{axis}"), &w, &g, scale, rtol);
        }
    }

    /// Record a failure that is not a series comparison.
    pub fn fail(&mut self, msg: String) {
        self.failures.push(msg);
    }

    /// Panic with every recorded failure.
    pub fn finish(self, label: &str) {
        if let Some((rel, at)) = &self.worst {
            eprintln!(
                "{label}: {} comparisons, largest relative error {rel:.3e} ({at})",
                self.checked
            );
        }
        assert!(
            self.failures.is_empty(),
            "{label}: {} quantities disagree:\n  {}",
            self.failures.len(),
            self.failures.join("\n  ")
        );
    }
}

// ------------------------------------------------------------------------------------------------
// Small planar vector algebra
// ------------------------------------------------------------------------------------------------

pub type V2 = [f64; 2];

pub fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}
pub fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
pub fn scale(s: f64, a: V2) -> V2 {
    [s * a[0], s * a[1]]
}
pub fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
/// z component of a × b.
pub fn cross(a: V2, b: V2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
/// ω ẑ × a.
pub fn wcross(w: f64, a: V2) -> V2 {
    [-w * a[1], w * a[0]]
}
pub fn norm(a: V2) -> f64 {
    a[0].hypot(a[1])
}
/// a rotated by angle t about z.
pub fn rot(t: f64, a: V2) -> V2 {
    let (s, c) = t.sin_cos();
    [c * a[0] - s * a[1], s * a[0] + c * a[1]]
}
pub fn to3(a: V2) -> [f64; 3] {
    [a[0], a[1], 0.0]
}

/// sign with sign(0) = 0, where "0" is |v| ≤ 1e-9·`unit` (the samples where a relative velocity is
/// zero analytically carry round-off of the order of 1e-16·unit; a threshold far above round-off
/// and far below any genuine velocity of these trajectories).
pub fn sign0(v: f64, unit: f64) -> f64 {
    if v.abs() <= 1e-9 * unit {
        0.0
    } else {
        v.signum()
    }
}

// ------------------------------------------------------------------------------------------------
// The slider-crank: URDF, scenario and the independent Newton–Euler reference
// ------------------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrictionModel {
    /// r_f = R·μ/√(1+μ²)
    Circle,
    /// r_f = R·μ
    Linear,
}

impl FrictionModel {
    pub fn tag(self) -> &'static str {
        match self {
            FrictionModel::Circle => "friction_circle",
            FrictionModel::Linear => "linear",
        }
    }
    pub fn arm(self, radius: f64, mu: f64) -> f64 {
        match self {
            FrictionModel::Circle => radius * mu / (1.0 + mu * mu).sqrt(),
            FrictionModel::Linear => radius * mu,
        }
    }
}

/// The joints of the slider-crank, in the order used for μ and relative velocities.
pub const SC_JOINTS: [&str; 4] = ["crank_joint", "crank_pin", "piston_pin", "slider"];
/// The moving links, in the order crank (1), rod (2), piston (3).
pub const SC_LINKS: [&str; 3] = ["crank", "rod", "piston"];

/// A planar slider-crank (the paper's proportions by default): crank O–A of radius r about the
/// world origin, rod A–B of length l, piston B sliding along the line y = e.
#[derive(Clone, Debug)]
pub struct SliderCrank {
    pub r: f64,
    pub l: f64,
    /// Offset of the piston axis (the line y = e).
    pub e: f64,
    pub m: [f64; 3],
    /// Moments of inertia about z through the centre of mass.
    pub izz: [f64; 3],
    /// Bearing radius of the revolute joints.
    pub pin_radius: f64,
    /// μ of crank_joint, crank_pin, piston_pin, slider.
    pub mu: [f64; 4],
    pub model: FrictionModel,
}

/// A constant world-frame force on a link at a point given in the link frame.
#[derive(Clone, Debug)]
pub struct PointLoad {
    pub link: &'static str,
    pub point: [f64; 3],
    pub force: [f64; 3],
}

impl Default for SliderCrank {
    fn default() -> Self {
        SliderCrank {
            r: 0.0762,
            l: 0.286,
            e: 0.0,
            m: [2.26, 3.36, 2.72],
            izz: [0.00544, 0.048, 0.005],
            pin_radius: 0.025,
            mu: [0.0; 4],
            model: FrictionModel::Circle,
        }
    }
}

/// Closed-form kinematics of the slider-crank at one crank angle (constant crank speed).
#[derive(Clone, Debug)]
pub struct ScKin {
    pub theta: f64,
    pub omega: f64,
    /// Absolute rod angle, and its derivatives.
    pub beta: f64,
    pub beta_d: f64,
    pub beta_dd: f64,
    /// Piston position along x, and its derivatives.
    pub x: f64,
    pub x_d: f64,
    pub x_dd: f64,
    /// Crank pin A and piston pin B.
    pub pa: V2,
    pub pb: V2,
    /// Centres of mass, their velocities and accelerations (crank, rod, piston).
    pub g: [V2; 3],
    pub v: [V2; 3],
    pub a: [V2; 3],
    /// Angular velocities and accelerations (crank, rod, piston).
    pub w: [f64; 3],
    pub alpha: [f64; 3],
    /// Link frame angles (crank θ, rod β, piston 0).
    pub angle: [f64; 3],
    /// Relative velocities, child relative to parent, in SC_JOINTS order.
    pub rel: [f64; 4],
}

/// The reference solution at one sample.
#[derive(Clone, Debug)]
pub struct ScSolution {
    /// Ground on crank at O, crank on rod at A, rod on piston at B.
    pub f01: V2,
    pub f12: V2,
    pub f23: V2,
    /// Guide normal force (y) and guide moment (z) of the ground on the piston at B.
    pub n: f64,
    pub m: f64,
    /// Drive torque on the crank.
    pub t: f64,
    /// Friction on the child of each joint (SC_JOINTS order).
    pub friction: [f64; 4],
    /// Relative velocities (SC_JOINTS order).
    pub rel: [f64; 4],
    /// Friction sign actually used (sign(0) = 0).
    pub signs: [f64; 4],
    pub iterations: usize,
    /// Final max-norm residual of the 9 equations relative to the largest unknown.
    pub residual: f64,
}

impl SliderCrank {
    /// Piston frame origin x0 of the slider joint: the closed position at θ = 0 on the branch with
    /// the rod pointing along +x, so the URDF configuration closes the loop at θ = 0 (with e ≠ 0
    /// the rod must still rotate by asin(e/l), which the analyser's assembly has to find).
    pub fn x0(&self) -> f64 {
        self.r + (self.l * self.l - self.e * self.e).sqrt()
    }

    fn friction_tag(&self, j: usize) -> String {
        let mu = self.mu[j];
        if mu == 0.0 {
            return String::new();
        }
        if SC_JOINTS[j] == "slider" {
            format!("\n    <tribo:friction mu=\"{mu:e}\"/>")
        } else {
            format!(
                "\n    <tribo:friction mu=\"{mu:e}\" pin_radius=\"{:e}\" model=\"{}\"/>",
                self.pin_radius,
                self.model.tag()
            )
        }
    }

    /// The URDF text (planar in xy, axes along z).
    pub fn urdf(&self) -> String {
        let (r, l) = (self.r, self.l);
        let piston = format!(
            "<inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"{:e}\"/>\
             <inertia ixx=\"{i:e}\" ixy=\"0\" ixz=\"0\" iyy=\"{i:e}\" iyz=\"0\" izz=\"{i:e}\"/></inertial>",
            self.m[2],
            i = self.izz[2]
        );
        let inertial = |com: f64, m: f64, izz: f64, ixx: f64| {
            format!(
                "<inertial><origin xyz=\"{com:e} 0 0\" rpy=\"0 0 0\"/><mass value=\"{m:e}\"/>\
                 <inertia ixx=\"{ixx:e}\" ixy=\"0\" ixz=\"0\" iyy=\"{izz:e}\" iyz=\"0\" izz=\"{izz:e}\"/></inertial>"
            )
        };
        format!(
            r#"<?xml version="1.0"?>
<robot name="slider_crank_test" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank">{crank}</link>
  <link name="rod">{rod}</link>
  <link name="piston">{piston}</link>
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/><child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>{f0}
  </joint>
  <joint name="crank_pin" type="continuous">
    <parent link="crank"/><child link="rod"/>
    <origin xyz="{r:e} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>{f1}
  </joint>
  <joint name="slider" type="prismatic">
    <parent link="ground"/><child link="piston"/>
    <origin xyz="{x0:e} {e:e} 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1e6" velocity="1e3"/>{f3}
  </joint>
  <tribo:loop_joint name="piston_pin" type="revolute">
    <parent link="rod"/><child link="piston"/>
    <origin xyz="{l:e} 0 0" rpy="0 0 0"/>
    <tribo:child_origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>{f2}
  </tribo:loop_joint>
</robot>
"#,
            crank = inertial(r / 2.0, self.m[0], self.izz[0], 1e-4),
            rod = inertial(l / 2.0, self.m[1], self.izz[1], 1e-3),
            piston = piston,
            x0 = self.x0(),
            e = self.e,
            f0 = self.friction_tag(0),
            f1 = self.friction_tag(1),
            f2 = self.friction_tag(2),
            f3 = self.friction_tag(3),
        )
    }

    /// Closed-form position, velocity and acceleration at crank angle θ, crank speed ω (constant).
    ///
    /// Loop closure: r sinθ + l sinβ = e, x = r cosθ + l cosβ (branch cosβ > 0).
    /// Differentiating: l cosβ β̇ = −r cosθ ω; l cosβ β̈ − l sinβ β̇² = r sinθ ω²;
    /// ẋ = −r sinθ ω − l sinβ β̇; ẍ = −r cosθ ω² − l cosβ β̇² − l sinβ β̈.
    pub fn kinematics(&self, theta: f64, omega: f64) -> ScKin {
        let (r, l, e) = (self.r, self.l, self.e);
        let (st, ct) = theta.sin_cos();
        let sb = (e - r * st) / l;
        let cb = (1.0 - sb * sb).sqrt();
        let beta = sb.atan2(cb);
        let beta_d = -r * ct * omega / (l * cb);
        let beta_dd = (r * st * omega * omega + l * sb * beta_d * beta_d) / (l * cb);
        let x = r * ct + l * cb;
        let x_d = -r * st * omega - l * sb * beta_d;
        let x_dd = -r * ct * omega * omega - l * cb * beta_d * beta_d - l * sb * beta_dd;

        let ua = [ct, st]; // crank direction
        let ub = [cb, sb]; // rod direction
        let pa = scale(r, ua);
        let pb = [x, e];
        let va = wcross(omega, pa);
        let aa = scale(-omega * omega, pa); // θ̈ = 0
        let g1 = scale(r / 2.0, ua);
        let v1 = scale(0.5, va);
        let a1 = scale(0.5, aa);
        let g2 = add(pa, scale(l / 2.0, ub));
        let v2 = add(va, wcross(beta_d, scale(l / 2.0, ub)));
        let a2 = add(
            aa,
            add(
                wcross(beta_dd, scale(l / 2.0, ub)),
                scale(-beta_d * beta_d * l / 2.0, ub),
            ),
        );
        ScKin {
            theta,
            omega,
            beta,
            beta_d,
            beta_dd,
            x,
            x_d,
            x_dd,
            pa,
            pb,
            g: [g1, g2, pb],
            v: [v1, v2, [x_d, 0.0]],
            a: [a1, a2, [x_dd, 0.0]],
            w: [omega, beta_d, 0.0],
            alpha: [0.0, beta_dd, 0.0],
            angle: [theta, beta, 0.0],
            rel: [omega, beta_d - omega, -beta_d, x_d],
        }
    }

    /// The link-frame origin of moving link `i` (0 crank, 1 rod, 2 piston) and its angle.
    pub fn frame(&self, k: &ScKin, i: usize) -> (V2, f64) {
        match i {
            0 => ([0.0, 0.0], k.theta),
            1 => (k.pa, k.beta),
            _ => (k.pb, 0.0),
        }
    }

    /// World position and velocity of a point given in link `i`'s frame.
    pub fn point(&self, k: &ScKin, i: usize, local: [f64; 3]) -> (V2, V2) {
        let (o, ang) = self.frame(k, i);
        let p = add(o, rot(ang, [local[0], local[1]]));
        let v = add(k.v[i], wcross(k.w[i], sub(p, k.g[i])));
        (p, v)
    }

    fn link_index(link: &str) -> usize {
        SC_LINKS
            .iter()
            .position(|&n| n == link)
            .unwrap_or_else(|| panic!("no moving link {link}"))
    }

    /// The residual of the 9 Newton–Euler equations (force x, y and moment about the centre of
    /// mass for crank, rod, piston) for the unknowns
    /// x = [F01x, F01y, F12x, F12y, F23x, F23y, N, M, T].
    ///
    /// F01: ground on crank at O; F12: crank on rod at A (−F12 on the crank); F23: rod on piston at
    /// B (−F23 on the rod); the guide: (0, N) and moment M on the piston at B; T: drive torque on
    /// the crank. Friction torques T_k on the child (−T_k on the parent), the slider's friction
    /// force F_f along x on the piston, applied at B (the piston's frame origin).
    fn residual(
        &self,
        k: &ScKin,
        x: &SVector<f64, 9>,
        signs: &[f64; 4],
        gravity: V2,
        ext: &[(usize, V2, V2)],
    ) -> (SVector<f64, 9>, [f64; 4]) {
        let f01 = [x[0], x[1]];
        let f12 = [x[2], x[3]];
        let f23 = [x[4], x[5]];
        let (n, m, t) = (x[6], x[7], x[8]);
        let rfa = |j: usize| self.model.arm(self.pin_radius, self.mu[j]);
        let fr = [
            -signs[0] * rfa(0) * norm(f01),
            -signs[1] * rfa(1) * norm(f12),
            -signs[2] * rfa(2) * norm(f23),
            -signs[3] * self.mu[3] * n.abs(),
        ];
        let o = [0.0, 0.0];
        let (pa, pb) = (k.pa, k.pb);
        // Forces and moments about the centre of mass, per body, from the external loads.
        let mut fext = self.m.map(|m| scale(m, gravity));
        let mut mext = [0.0; 3];
        for &(i, p, f) in ext {
            fext[i] = add(fext[i], f);
            mext[i] += cross(sub(p, k.g[i]), f);
        }
        let [g1, g2, g3] = k.g;
        let mut r = SVector::<f64, 9>::zeros();
        // Crank.
        let f = add(sub(f01, f12), fext[0]);
        r[0] = f[0] - self.m[0] * k.a[0][0];
        r[1] = f[1] - self.m[0] * k.a[0][1];
        r[2] = t + fr[0] - fr[1]
            + cross(sub(o, g1), f01)
            + cross(sub(pa, g1), scale(-1.0, f12))
            + mext[0]
            - self.izz[0] * k.alpha[0];
        // Rod.
        let f = add(sub(f12, f23), fext[1]);
        r[3] = f[0] - self.m[1] * k.a[1][0];
        r[4] = f[1] - self.m[1] * k.a[1][1];
        r[5] = fr[1] - fr[2]
            + cross(sub(pa, g2), f12)
            + cross(sub(pb, g2), scale(-1.0, f23))
            + mext[1]
            - self.izz[1] * k.alpha[1];
        // Piston.
        let guide = [fr[3], n];
        let f = add(add(f23, guide), fext[2]);
        r[6] = f[0] - self.m[2] * k.a[2][0];
        r[7] = f[1] - self.m[2] * k.a[2][1];
        r[8] = m + fr[2] + cross(sub(pb, g3), f23) + cross(sub(pb, g3), guide) + mext[2]
            - self.izz[2] * k.alpha[2];
        (r, fr)
    }

    /// Solve the Newton–Euler equations at one sample with the friction laws, by Newton's method
    /// with a central-difference Jacobian, to a relative step of 1e-15 (at most 60 iterations).
    /// Starting from x = 0, where the central difference of |F| vanishes, the first step gives the
    /// frictionless solution.
    pub fn solve(&self, k: &ScKin, gravity: V2, loads: &[PointLoad]) -> ScSolution {
        let wunit = k.omega.abs();
        let vunit = self.r * k.omega.abs();
        let signs = [
            sign0(k.rel[0], wunit),
            sign0(k.rel[1], wunit),
            sign0(k.rel[2], wunit),
            sign0(k.rel[3], vunit),
        ];
        let ext: Vec<(usize, V2, V2)> = loads
            .iter()
            .map(|ld| {
                let i = Self::link_index(ld.link);
                let (p, _) = self.point(k, i, ld.point);
                (i, p, [ld.force[0], ld.force[1]])
            })
            .collect();
        let res = |x: &SVector<f64, 9>| self.residual(k, x, &signs, gravity, &ext).0;
        let mut x = SVector::<f64, 9>::zeros();
        let mut iterations = 0;
        for it in 1..=60 {
            iterations = it;
            let r0 = res(&x);
            let mut jac = SMatrix::<f64, 9, 9>::zeros();
            for j in 0..9 {
                let h = 1e-6 * x[j].abs().max(1.0);
                let mut xp = x;
                let mut xm = x;
                xp[j] += h;
                xm[j] -= h;
                let col = (res(&xp) - res(&xm)) / (2.0 * h);
                jac.set_column(j, &col);
            }
            let dx = jac
                .lu()
                .solve(&(-r0))
                .expect("the Newton–Euler equations are singular here");
            x += dx;
            if dx.amax() <= 1e-15 * x.amax() {
                break;
            }
        }
        let (r, friction) = self.residual(k, &x, &signs, gravity, &ext);
        let residual = r.amax() / x.amax().max(1.0);
        assert!(
            residual < 1e-13,
            "reference did not converge at θ = {}: residual {residual:e}",
            k.theta
        );
        ScSolution {
            f01: [x[0], x[1]],
            f12: [x[2], x[3]],
            f23: [x[4], x[5]],
            n: x[6],
            m: x[7],
            t: x[8],
            friction,
            rel: k.rel,
            signs,
            iterations,
            residual,
        }
    }

    /// Kinetic energy rate, power of gravity and loads, and friction power (Σ friction·relative
    /// velocity) for a solution: T·ω must equal dKE/dt − P_ext − P_friction.
    pub fn power_terms(
        &self,
        k: &ScKin,
        s: &ScSolution,
        gravity: V2,
        loads: &[PointLoad],
    ) -> (f64, f64, f64) {
        let mut dke = 0.0;
        let mut pext = 0.0;
        for i in 0..3 {
            dke += self.m[i] * dot(k.v[i], k.a[i]) + self.izz[i] * k.w[i] * k.alpha[i];
            pext += self.m[i] * dot(gravity, k.v[i]);
        }
        for ld in loads {
            let i = Self::link_index(ld.link);
            let (_, v) = self.point(k, i, ld.point);
            pext += dot([ld.force[0], ld.force[1]], v);
        }
        let pf = (0..4).map(|j| s.friction[j] * s.rel[j]).sum();
        (dke, pext, pf)
    }
}

/// A constant-speed drive scenario (crank angles start + k·step), with gravity and constant loads.
pub fn constant_speed_scenario(
    joint: &str,
    speed: &str,
    start: &str,
    step: &str,
    steps: usize,
    gravity: [f64; 3],
    loads: &[PointLoad],
) -> Value {
    let loads: Vec<Value> = loads
        .iter()
        .map(|l| json!({"link": l.link, "force": l.force, "point": l.point}))
        .collect();
    json!({
        "schema": "tribo.scenario/1",
        "gravity": gravity,
        "drive": {"joint": joint, "speed": speed, "start": start, "step": step, "steps": steps},
        "loads": loads,
    })
}

// ------------------------------------------------------------------------------------------------
// Mass properties from URDF text (for the power balance of any planar model)
// ------------------------------------------------------------------------------------------------

/// Mass, centre of mass (link frame) and the zz inertia about the centre of mass in the link frame,
/// of every link with an `<inertial>`.
#[derive(Clone, Debug)]
pub struct MassProps {
    pub link: String,
    pub mass: f64,
    pub com: [f64; 3],
    /// The full inertia tensor about the centre of mass, in the link frame (inertial rpy applied).
    pub inertia: [[f64; 3]; 3],
}

fn parse_triple(s: Option<&str>) -> [f64; 3] {
    match s {
        None => [0.0; 3],
        Some(s) => {
            let v: Vec<f64> = s
                .split_whitespace()
                .map(|t| t.parse().expect("a number"))
                .collect();
            assert_eq!(v.len(), 3, "expected three numbers in `{s}`");
            [v[0], v[1], v[2]]
        }
    }
}

/// URDF rpy (fixed axes x, y, z: R = Rz(y)·Ry(p)·Rx(r)) as a rotation matrix.
pub fn rpy_matrix(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Mass properties of every link with an `<inertial>` in a URDF text.
pub fn mass_props(urdf: &str) -> Vec<MassProps> {
    let doc = roxmltree::Document::parse(urdf).expect("URDF is XML");
    let mut out = Vec::new();
    for link in doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("link"))
    {
        let Some(inertial) = link.children().find(|n| n.has_tag_name("inertial")) else {
            continue;
        };
        let origin = inertial.children().find(|n| n.has_tag_name("origin"));
        let xyz = parse_triple(origin.and_then(|o| o.attribute("xyz")));
        let rpy = parse_triple(origin.and_then(|o| o.attribute("rpy")));
        let mass: f64 = inertial
            .children()
            .find(|n| n.has_tag_name("mass"))
            .and_then(|m| m.attribute("value"))
            .expect("mass value")
            .parse()
            .expect("mass is a number");
        let it = inertial
            .children()
            .find(|n| n.has_tag_name("inertia"))
            .expect("inertia");
        let g = |a: &str| -> f64 { it.attribute(a).map_or(0.0, |v| v.parse().expect("number")) };
        let i = [
            [g("ixx"), g("ixy"), g("ixz")],
            [g("ixy"), g("iyy"), g("iyz")],
            [g("ixz"), g("iyz"), g("izz")],
        ];
        // Rotate the tensor from the inertial frame to the link frame: R I Rᵀ.
        let rm = rpy_matrix(rpy);
        let mut il = [[0.0; 3]; 3];
        for (a, row) in il.iter_mut().enumerate() {
            for (b, v) in row.iter_mut().enumerate() {
                let mut s = 0.0;
                for c in 0..3 {
                    for d in 0..3 {
                        s += rm[a][c] * i[c][d] * rm[b][d];
                    }
                }
                *v = s;
            }
        }
        out.push(MassProps {
            link: link.attribute("name").expect("link name").to_string(),
            mass,
            com: xyz,
            inertia: il,
        });
    }
    out
}

// ------------------------------------------------------------------------------------------------
// The four-bar (for the power balance)
// ------------------------------------------------------------------------------------------------

/// A planar crank-rocker four-bar: ground pivots O (crank) and Q = (d, 0) (rocker), crank a,
/// coupler b, rocker c. The joint origins carry yaw angles so that the URDF configuration is the
/// closed configuration at crank angle 0 (elbow up).
#[derive(Clone, Debug)]
pub struct FourBar {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
    pub mu: f64,
    pub pin_radius: f64,
}

impl Default for FourBar {
    fn default() -> Self {
        FourBar {
            a: 0.1,
            b: 0.35,
            c: 0.3,
            d: 0.3,
            mu: 0.2,
            pin_radius: 0.01,
        }
    }
}

impl FourBar {
    /// The yaw of the coupler relative to the crank and of the rocker relative to the ground at
    /// crank angle 0.
    pub fn closed_angles(&self) -> (f64, f64) {
        let p = [self.a, 0.0];
        let q = [self.d, 0.0];
        // Intersection of the circles |C − P| = b and |C − Q| = c, upper one.
        let dpq = norm(sub(q, p));
        let along = (self.b * self.b - self.c * self.c + dpq * dpq) / (2.0 * dpq);
        let h = (self.b * self.b - along * along).sqrt();
        let u = scale(1.0 / dpq, sub(q, p));
        let cpt = add(add(p, scale(along, u)), wcross(h, u));
        let gamma = sub(cpt, p);
        let delta = sub(cpt, q);
        (gamma[1].atan2(gamma[0]), delta[1].atan2(delta[0]))
    }

    pub fn urdf(&self) -> String {
        let (gamma, delta) = self.closed_angles();
        let fric = if self.mu > 0.0 {
            format!(
                "<tribo:friction mu=\"{:e}\" pin_radius=\"{:e}\"/>",
                self.mu, self.pin_radius
            )
        } else {
            String::new()
        };
        format!(
            r#"<?xml version="1.0"?>
<robot name="four_bar_test" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank"><inertial><origin xyz="{ca:e} 0.01 0" rpy="0 0 0"/><mass value="1.2"/>
    <inertia ixx="2e-4" ixy="0" ixz="0" iyy="1.5e-3" iyz="0" izz="1.6e-3"/></inertial></link>
  <link name="coupler"><inertial><origin xyz="{cb:e} 0.03 0" rpy="0 0 0.4"/><mass value="2.5"/>
    <inertia ixx="1e-3" ixy="2e-4" ixz="0" iyy="2.6e-2" iyz="0" izz="2.65e-2"/></inertial></link>
  <link name="rocker"><inertial><origin xyz="{cc:e} -0.02 0" rpy="0 0 0"/><mass value="1.8"/>
    <inertia ixx="5e-4" ixy="0" ixz="0" iyy="1.4e-2" iyz="0" izz="1.45e-2"/></inertial></link>
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/><child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>{fric}
  </joint>
  <joint name="coupler_joint" type="continuous">
    <parent link="crank"/><child link="coupler"/>
    <origin xyz="{a:e} 0 0" rpy="0 0 {gamma:.17e}"/><axis xyz="0 0 1"/>{fric}
  </joint>
  <joint name="rocker_joint" type="continuous">
    <parent link="ground"/><child link="rocker"/>
    <origin xyz="{d:e} 0 0" rpy="0 0 {delta:.17e}"/><axis xyz="0 0 1"/>{fric}
  </joint>
  <tribo:loop_joint name="coupler_rocker" type="revolute">
    <parent link="coupler"/><child link="rocker"/>
    <origin xyz="{b:e} 0 0" rpy="0 0 0"/>
    <tribo:child_origin xyz="{c:e} 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>{fric}
  </tribo:loop_joint>
</robot>
"#,
            ca = self.a / 2.0,
            cb = self.b / 2.0,
            cc = self.c / 2.0,
            a = self.a,
            b = self.b,
            c = self.c,
            d = self.d,
        )
    }
}

// ------------------------------------------------------------------------------------------------
// Power balance from a report with link states
// ------------------------------------------------------------------------------------------------

/// The state of a link's centre of mass from a `--link-states` report step.
#[derive(Clone, Debug)]
pub struct LinkState {
    pub com: [f64; 3],
    pub v: [f64; 3],
    pub a: [f64; 3],
    pub w: [f64; 3],
    pub alpha: [f64; 3],
}

pub fn link_state(step: &Value, link: &str) -> LinkState {
    let l = &step["links"][link];
    assert!(
        l.is_object(),
        "step {} has no link state for `{link}` (run with --link-states)",
        step["index"]
    );
    LinkState {
        com: vec3(l, &["com"]),
        v: vec3(l, &["velocity"]),
        a: vec3(l, &["acceleration"]),
        w: vec3(l, &["angular_velocity"]),
        alpha: vec3(l, &["angular_acceleration"]),
    }
}

pub fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// dKE/dt of one link in planar motion about z: m v·a + I_zz ω α, where I_zz about the centre of
/// mass is invariant under the link's rotation about z. Asserts that the motion is planar.
pub fn kinetic_energy_rate(mp: &MassProps, s: &LinkState) -> f64 {
    let wscale = s.w[2].abs().max(s.alpha[2].abs() * 1e-3).max(1e-12);
    assert!(
        s.w[0].abs() <= 1e-9 * wscale && s.w[1].abs() <= 1e-9 * wscale,
        "link {} does not rotate about z only: ω = {:?}",
        mp.link,
        s.w
    );
    mp.mass * dot3(s.v, s.a) + mp.inertia[2][2] * s.w[2] * s.alpha[2]
}

/// Σ friction·relative_velocity over every joint of a report step.
pub fn friction_power(step: &Value) -> f64 {
    step["joints"]
        .as_object()
        .expect("joints object")
        .values()
        .map(|j| num(j, &["friction"]) * num(j, &["relative_velocity"]))
        .sum()
}

// ------------------------------------------------------------------------------------------------
// Points on links, springs, tabulated loads
// ------------------------------------------------------------------------------------------------

/// The tree joints of a URDF text: (type, parent, child, origin xyz, origin rpy).
pub struct TreeJoint {
    pub kind: String,
    pub parent: String,
    pub child: String,
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
}

pub fn tree_joints(urdf: &str) -> Vec<TreeJoint> {
    let doc = roxmltree::Document::parse(urdf).expect("URDF is XML");
    doc.root_element()
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .map(|j| {
            let link_of = |tag: &str| -> String {
                j.children()
                    .find(|c| c.has_tag_name(tag))
                    .and_then(|c| c.attribute("link"))
                    .unwrap_or_else(|| panic!("joint without <{tag} link>"))
                    .to_string()
            };
            let origin = j.children().find(|c| c.has_tag_name("origin"));
            TreeJoint {
                kind: j.attribute("type").expect("joint type").to_string(),
                parent: link_of("parent"),
                child: link_of("child"),
                xyz: parse_triple(origin.and_then(|o| o.attribute("xyz"))),
                rpy: parse_triple(origin.and_then(|o| o.attribute("rpy"))),
            }
        })
        .collect()
}

/// Links that are never the child of a joint (tree or loop): fixed to the world.
pub fn root_links(urdf: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(urdf).expect("URDF is XML");
    let children: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("joint") || n.tag_name().name() == "loop_joint")
        .flat_map(|j| j.children().filter(|c| c.has_tag_name("child")))
        .filter_map(|c| c.attribute("link"))
        .collect();
    doc.root_element()
        .children()
        .filter(|n| n.has_tag_name("link"))
        .filter_map(|n| n.attribute("name"))
        .filter(|n| !children.contains(n))
        .map(str::to_string)
        .collect()
}

/// What the power balance needs to know about a planar URDF model to place points on links from
/// the centre-of-mass states of `--link-states` (which carry no orientation).
pub struct PlanarModel {
    pub props: Vec<MassProps>,
    pub joints: Vec<TreeJoint>,
    pub roots: Vec<String>,
}

impl PlanarModel {
    pub fn new(urdf: &str) -> Self {
        PlanarModel {
            props: mass_props(urdf),
            joints: tree_joints(urdf),
            roots: root_links(urdf),
        }
    }

    pub fn props(&self, link: &str) -> &MassProps {
        self.props
            .iter()
            .find(|m| m.link == link)
            .unwrap_or_else(|| panic!("no <inertial> for link {link}"))
    }

    /// World position and velocity of a point given in `link`'s frame (`world`: a fixed point).
    ///
    /// At the centre of mass this is the link state itself. Elsewhere the link's orientation is
    /// recovered where it follows from the centre of mass alone: a link hinged to the fixed root
    /// about z (its frame origin is the hinge, fixed; the angle of the centre of mass about it gives
    /// the rotation), or a link sliding on the root (constant orientation, the joint origin's).
    pub fn point(&self, step: &Value, link: &str, local: [f64; 3]) -> (V2, V2) {
        if link == "world" || self.roots.iter().any(|r| r == link) {
            return ([local[0], local[1]], [0.0, 0.0]);
        }
        let mp = self.props(link);
        let st = link_state(step, link);
        let com = [st.com[0], st.com[1]];
        let vcom = [st.v[0], st.v[1]];
        let d_local = [local[0] - mp.com[0], local[1] - mp.com[1]];
        if d_local[0].abs() < 1e-15 && d_local[1].abs() < 1e-15 {
            return (com, vcom);
        }
        let j = self
            .joints
            .iter()
            .find(|j| j.child == link)
            .unwrap_or_else(|| panic!("no tree joint has child {link}"));
        assert!(
            self.roots.contains(&j.parent),
            "a point away from the centre of mass of {link}, which is not jointed to the root: \
             its orientation is not known from the link states"
        );
        let angle = match j.kind.as_str() {
            "revolute" | "continuous" => {
                let c = [mp.com[0], mp.com[1]];
                assert!(norm(c) > 1e-9, "{link}: centre of mass on the hinge");
                let r = sub(com, [j.xyz[0], j.xyz[1]]);
                r[1].atan2(r[0]) - c[1].atan2(c[0])
            }
            "prismatic" | "fixed" => j.rpy[2],
            k => panic!("{link}: joint type {k} not handled"),
        };
        let p = add(com, rot(angle, d_local));
        let v = add(vcom, wcross(st.w[2], sub(p, com)));
        (p, v)
    }
}

/// A spring-damper of a scenario: tension f = k (L − L0) + c L̇ pulls its ends together, so its
/// power on the mechanism is −f L̇.
#[derive(Clone, Debug)]
pub struct Spring {
    pub a: (String, [f64; 3]),
    pub b: (String, [f64; 3]),
    pub stiffness: f64,
    pub rest_length: f64,
    pub damping: f64,
}

impl Spring {
    pub fn from_json(v: &Value) -> Spring {
        let end = |e: &Value| -> (String, [f64; 3]) {
            (
                e["link"].as_str().expect("spring end link").to_string(),
                if e["point"].is_array() {
                    vec3(e, &["point"])
                } else {
                    [0.0; 3]
                },
            )
        };
        Spring {
            a: end(&v["a"]),
            b: end(&v["b"]),
            stiffness: num(v, &["stiffness"]),
            rest_length: num(v, &["rest_length"]),
            damping: v["damping"].as_f64().unwrap_or(0.0),
        }
    }

    pub fn power(&self, model: &PlanarModel, step: &Value) -> f64 {
        let (pa, va) = model.point(step, &self.a.0, self.a.1);
        let (pb, vb) = model.point(step, &self.b.0, self.b.1);
        let d = sub(pb, pa);
        let len = norm(d);
        let ldot = dot(d, sub(vb, va)) / len;
        -(self.stiffness * (len - self.rest_length) + self.damping * ldot) * ldot
    }
}

/// A periodic table y(x), x in radians, linear between the points.
pub struct Table {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub period: f64,
}

impl Table {
    pub fn eval(&self, x: f64) -> f64 {
        let mut xs = self.x.clone();
        let mut ys = self.y.clone();
        let x = xs[0] + (x - xs[0]).rem_euclid(self.period);
        if xs[xs.len() - 1] < xs[0] + self.period {
            xs.push(xs[0] + self.period);
            ys.push(ys[0]);
        }
        let i = xs.partition_point(|&xi| xi <= x).clamp(1, xs.len() - 1);
        let (xa, xb, ya, yb) = (xs[i - 1], xs[i], ys[i - 1], ys[i]);
        ya + (yb - ya) * (x - xa) / (xb - xa)
    }
}

/// Read `crank_angle_deg,pressure_Pa` (first column in degrees when the header says so), periodic
/// over one revolution.
pub fn read_angle_table(path: &Path) -> Table {
    let text = std::fs::read_to_string(path).expect("read the table");
    let mut lines = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header = lines.next().expect("a header");
    let degrees = header.to_lowercase().contains("deg");
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for l in lines {
        let f: Vec<f64> = l
            .split(',')
            .map(|t| t.trim().parse().expect("a number"))
            .collect();
        x.push(if degrees { f[0].to_radians() } else { f[0] });
        y.push(f[1]);
    }
    Table {
        x,
        y,
        period: 2.0 * PI,
    }
}

/// The shipped models' directory.
pub fn robots() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/robots"))
}

/// Every file exists in robots/, else print why the case is skipped.
pub fn shipped(names: &[&str]) -> bool {
    let missing: Vec<&&str> = names
        .iter()
        .filter(|n| !robots().join(n).exists())
        .collect();
    if missing.is_empty() {
        true
    } else {
        eprintln!("SKIPPED: robots/{missing:?} not shipped yet");
        false
    }
}
