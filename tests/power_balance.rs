//! Power balance: at every sample of a prescribed motion, any correct solution satisfies
//!
//!   Σ drive_effort·drive_speed = dKE/dt − P(gravity, loads, springs) − Σ_joints friction·relative_velocity
//!
//! whatever the formulation (constraint reactions do no work). dKE/dt = Σ m v·a + I_zz ω α for
//! planar motion, with v, a, ω, α of each centre of mass from the analyser's `--link-states` and
//! the masses and inertias read from the URDF with roxmltree. Checked to 1e-9 of the largest drive
//! power over the trajectory.

mod common;

use common::*;
use serde_json::Value;
use std::path::Path;

const RTOL: f64 = 1e-9;

/// Links that are never the child of a joint (tree or loop): fixed to the world.
fn root_links(urdf: &str) -> Vec<String> {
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

/// External power on the mechanism at one step, other than gravity (which is added from the mass
/// properties), computed from the step's link states.
type LoadPower<'a> = dyn Fn(usize, &Value) -> f64 + 'a;

/// Check the balance at every step; `drives` lists each driven joint with its speed.
fn check_power_balance(
    label: &str,
    urdf: &str,
    report: &Value,
    gravity: [f64; 3],
    drives: &[(&str, f64)],
    load_power: &LoadPower,
) {
    let props = mass_props(urdf);
    let roots = root_links(urdf);
    let steps = steps(report);
    assert!(!steps.is_empty(), "{label}: no steps");
    let mut drive = Vec::new();
    let mut rhs = Vec::new();
    let mut parts = Vec::new();
    for (k, s) in steps.iter().enumerate() {
        let mut dke = 0.0;
        let mut pg = 0.0;
        for mp in &props {
            if s["links"].get(&mp.link).is_none() && roots.contains(&mp.link) {
                continue; // the fixed root link
            }
            let st = link_state(s, &mp.link);
            dke += kinetic_energy_rate(mp, &st);
            pg += mp.mass * dot3(gravity, st.v);
        }
        let pl = load_power(k, s);
        let pf = friction_power(s);
        let pd: f64 = drives
            .iter()
            .map(|(j, speed)| num(s, &["drive_efforts", j]) * speed)
            .sum();
        drive.push(pd);
        rhs.push(dke - pg - pl - pf);
        parts.push((dke, pg, pl, pf));
    }
    let mut ck = Checker::new();
    let scale = drive.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    ck.series(
        "Σ effort·speed − (dKE/dt − P_ext − P_friction)",
        &rhs,
        &drive,
        scale,
        RTOL,
    );
    if let Some((k, _)) = drive
        .iter()
        .zip(&rhs)
        .enumerate()
        .max_by(|a, b| (a.1 .0 - a.1 .1).abs().total_cmp(&(b.1 .0 - b.1 .1).abs()))
    {
        let (dke, pg, pl, pf) = parts[k];
        eprintln!(
            "{label}: worst step {k}: drive {:.9e}, dKE/dt {dke:.9e}, P_gravity {pg:.9e}, \
             P_loads {pl:.9e}, P_friction {pf:.9e}, imbalance {:.3e} (scale {scale:.3e})",
            drive[k],
            drive[k] - rhs[k]
        );
    }
    // Friction dissipates.
    for (k, (_, _, _, pf)) in parts.iter().enumerate() {
        if *pf > RTOL * scale {
            ck.fail(format!("step {k}: friction power {pf:e} > 0"));
        }
    }
    ck.finish(label);
}

/// Power of constant point loads applied at the centre of mass of their link, or anywhere on a
/// link that does not rotate (there the point's velocity is the centre of mass's).
fn constant_load_power(props: &[MassProps], loads: &[PointLoad], step: &Value) -> f64 {
    loads
        .iter()
        .map(|ld| {
            let mp = props
                .iter()
                .find(|m| m.link == ld.link)
                .unwrap_or_else(|| panic!("load on unknown link {}", ld.link));
            let st = link_state(step, ld.link);
            let at_com = (0..3).all(|c| (ld.point[c] - mp.com[c]).abs() < 1e-15);
            let still = st.w.iter().all(|w| w.abs() < 1e-12);
            assert!(
                at_com || still,
                "load on {} at {:?} is neither at the centre of mass nor on a link that does not \
                 rotate: its velocity needs the link's orientation",
                ld.link,
                ld.point
            );
            dot3(ld.force, st.v)
        })
        .sum()
}

#[test]
fn slider_crank_with_friction_and_constant_loads() {
    let omega = rpm(2000.0);
    for (e, mu, model) in [
        (0.0, [0.3; 4], FrictionModel::Circle),
        (0.02, [0.1, 0.3, 0.2, 0.25], FrictionModel::Linear),
    ] {
        let sc = SliderCrank {
            e,
            mu,
            model,
            ..SliderCrank::default()
        };
        let loads = vec![
            PointLoad {
                link: "piston",
                point: [0.0; 3],
                force: [-5000.0, 300.0, 0.0],
            },
            PointLoad {
                link: "rod",
                point: [sc.l / 2.0, 0.0, 0.0],
                force: [120.0, -800.0, 0.0],
            },
        ];
        let gravity = [0.0, -G0, 0.0];
        let scen = constant_speed_scenario(
            "crank_joint",
            "2000rpm",
            "2.5deg",
            "5deg",
            72,
            gravity,
            &loads,
        );
        let urdf = sc.urdf();
        let files = write_case(&urdf, &scen);
        let report = analyse(
            &files.urdf,
            &files.scenario,
            &["--tol", "1e-12", "--link-states"],
        );
        let props = mass_props(&urdf);
        check_power_balance(
            &format!("slider-crank e = {e}, μ = {mu:?}, {model:?}"),
            &urdf,
            &report,
            gravity,
            &[("crank_joint", omega)],
            &|_, s| constant_load_power(&props, &loads, s),
        );
    }
}

fn own_four_bar_loads(fb: &FourBar) -> Vec<PointLoad> {
    vec![
        PointLoad {
            link: "coupler",
            point: [fb.b / 2.0, 0.03, 0.0],
            force: [200.0, -300.0, 0.0],
        },
        PointLoad {
            link: "rocker",
            point: [fb.c / 2.0, -0.02, 0.0],
            force: [0.0, 150.0, 0.0],
        },
    ]
}

#[test]
fn own_four_bar_with_gravity_and_constant_loads() {
    let fb = FourBar::default();
    let urdf = fb.urdf();
    let loads = own_four_bar_loads(&fb);
    let gravity = [0.0, -G0, 0.0];
    let scen = constant_speed_scenario(
        "crank_joint",
        "600rpm",
        "2.5deg",
        "5deg",
        72,
        gravity,
        &loads,
    );
    let files = write_case(&urdf, &scen);
    let props = mass_props(&urdf);
    for method in ["newton", "paper", "fixed-point"] {
        let report = analyse(
            &files.urdf,
            &files.scenario,
            &["--tol", "1e-12", "--link-states", "--method", method],
        );
        check_power_balance(
            &format!("own four-bar, μ = {}, --method {method}", fb.mu),
            &urdf,
            &report,
            gravity,
            &[("crank_joint", rpm(600.0))],
            &|_, s| constant_load_power(&props, &loads, s),
        );
    }
}

/// Power of a spring-damper between a fixed world point and a link's centre of mass:
/// tension f = k(L − L0) + c L̇ pulls the ends together, so its power on the link is −f L̇.
fn spring_power_world_to_com(world: [f64; 3], st: &LinkState, k: f64, l0: f64, c: f64) -> f64 {
    let d = [
        st.com[0] - world[0],
        st.com[1] - world[1],
        st.com[2] - world[2],
    ];
    let len = dot3(d, d).sqrt();
    let ld = dot3(d, st.v) / len;
    -(k * (len - l0) + c * ld) * ld
}

#[test]
fn own_four_bar_with_a_spring_damper() {
    let fb = FourBar::default();
    let urdf = fb.urdf();
    let loads = own_four_bar_loads(&fb);
    let gravity = [0.0, -G0, 0.0];
    let mut scen =
        constant_speed_scenario("crank_joint", "600rpm", "0deg", "5deg", 72, gravity, &loads);
    let anchor = [0.25, 0.45, 0.0];
    let (k, l0, c) = (4000.0, 0.2, 15.0);
    let rocker_com = [fb.c / 2.0, -0.02, 0.0];
    scen["loads"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({
            "spring": {
                "a": {"link": "world", "point": anchor},
                "b": {"link": "rocker", "point": rocker_com},
                "stiffness": k, "rest_length": l0, "damping": c
            }
        }));
    let files = write_case(&urdf, &scen);
    let props = mass_props(&urdf);
    let report = analyse(
        &files.urdf,
        &files.scenario,
        &["--tol", "1e-12", "--link-states"],
    );
    check_power_balance(
        "own four-bar with a spring-damper",
        &urdf,
        &report,
        gravity,
        &[("crank_joint", rpm(600.0))],
        &|_, s| {
            constant_load_power(&props, &loads, s)
                + spring_power_world_to_com(anchor, &link_state(s, "rocker"), k, l0, c)
        },
    );
}

// ------------------------------------------------------------------------------------------------
// The shipped models
// ------------------------------------------------------------------------------------------------

fn robots() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/robots"))
}

/// Every file exists, else print why the case is skipped.
fn shipped(names: &[&str]) -> bool {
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

/// Speed of a constant-speed drive in SI from a scenario's unit string.
fn speed_si(v: &Value) -> f64 {
    match v {
        Value::Number(n) => n.as_f64().unwrap(),
        Value::String(s) => {
            let s = s.trim();
            let split = s
                .find(|c: char| c.is_ascii_alphabetic() || c == '/')
                .unwrap_or(s.len());
            let x: f64 = s[..split].trim().parse().expect("a number");
            match s[split..].trim() {
                "" | "rad/s" | "m/s" => x,
                "rpm" => rpm(x),
                "deg/s" => x.to_radians(),
                "rev/s" => x * 2.0 * std::f64::consts::PI,
                u => panic!("unit {u} not handled by the test"),
            }
        }
        _ => panic!("speed {v} is not a number or a string"),
    }
}

/// The constant loads of a scenario (constant `force` entries); every other entry is returned by
/// name so that the caller handles it or documents why it cannot.
fn scenario_constant_loads(scen: &Value) -> (Vec<PointLoad>, Vec<Value>) {
    let mut constant = Vec::new();
    let mut other = Vec::new();
    for l in scen["loads"].as_array().into_iter().flatten() {
        match (l["link"].as_str(), l["force"].as_array()) {
            (Some(link), Some(_)) => constant.push(PointLoad {
                link: Box::leak(link.to_string().into_boxed_str()),
                force: vec3(l, &["force"]),
                point: if l["point"].is_array() {
                    vec3(l, &["point"])
                } else {
                    [0.0; 3]
                },
            }),
            _ => other.push(l.clone()),
        }
    }
    (constant, other)
}

fn gravity_of(scen: &Value) -> [f64; 3] {
    if scen["gravity"].is_array() {
        vec3(scen, &["gravity"])
    } else {
        [0.0, 0.0, -G0]
    }
}

#[test]
fn shipped_slider_crank_with_pressure_load() {
    if !shipped(&[
        "slider_crank.urdf",
        "slider_crank.json",
        "slider_crank_pressure.csv",
    ]) {
        return;
    }
    let urdf_path = robots().join("slider_crank.urdf");
    let scen_path = robots().join("slider_crank.json");
    let urdf = std::fs::read_to_string(&urdf_path).unwrap();
    let scen: Value = serde_json::from_str(&std::fs::read_to_string(&scen_path).unwrap()).unwrap();
    let report = analyse(&urdf_path, &scen_path, &["--tol", "1e-12", "--link-states"]);
    let drive = &scen["drive"];
    let joint = drive["joint"].as_str().expect("a constant-speed drive");
    let omega = speed_si(&drive["speed"]);
    let (constant, other) = scenario_constant_loads(&scen);
    let props = mass_props(&urdf);

    // The pressure table, read and interpolated here: crank angle (first column) against pressure
    // (second column); force on the piston 0.003·p along −x at the piston frame origin.
    let table = read_pressure_table(&robots().join("slider_crank_pressure.csv"));
    assert_eq!(
        other.len(),
        1,
        "expected one tabulated load besides the constant ones: {other:?}"
    );
    let pressure_link = other[0]["link"].as_str().unwrap_or("piston").to_string();
    check_power_balance(
        "shipped slider-crank with the pressure load",
        &urdf,
        &report,
        gravity_of(&scen),
        &[(joint, omega)],
        &|_, s| {
            let angle = num(s, &["drive_positions", joint]);
            let f = -0.003 * table.eval(angle);
            let st = link_state(s, &pressure_link);
            assert!(st.w.iter().all(|w| w.abs() < 1e-12), "the piston rotates");
            constant_load_power(&props, &constant, s) + f * st.v[0]
        },
    );
}

/// A periodic table of pressure against crank angle (radians), linear between the points.
struct Table {
    x: Vec<f64>,
    y: Vec<f64>,
    period: f64,
}

impl Table {
    fn eval(&self, x: f64) -> f64 {
        let n = self.x.len();
        let x = self.x[0] + (x - self.x[0]).rem_euclid(self.period);
        let mut xs = self.x.clone();
        let mut ys = self.y.clone();
        if xs[n - 1] < self.x[0] + self.period {
            xs.push(self.x[0] + self.period);
            ys.push(self.y[0]);
        }
        let i = xs.partition_point(|&xi| xi <= x).clamp(1, xs.len() - 1);
        let (xa, xb, ya, yb) = (xs[i - 1], xs[i], ys[i - 1], ys[i]);
        ya + (yb - ya) * (x - xa) / (xb - xa)
    }
}

fn read_pressure_table(path: &Path) -> Table {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header = lines.next().expect("a header");
    let degrees = header.to_lowercase().contains("deg");
    let mut x = Vec::new();
    let mut y = Vec::new();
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
        period: 2.0 * std::f64::consts::PI,
    }
}

#[test]
fn shipped_four_bar() {
    if !shipped(&["four_bar.urdf", "four_bar.json"]) {
        return;
    }
    let urdf_path = robots().join("four_bar.urdf");
    let scen_path = robots().join("four_bar.json");
    let urdf = std::fs::read_to_string(&urdf_path).unwrap();
    let scen: Value = serde_json::from_str(&std::fs::read_to_string(&scen_path).unwrap()).unwrap();
    let report = analyse(&urdf_path, &scen_path, &["--tol", "1e-12", "--link-states"]);
    let drive = &scen["drive"];
    let joint = drive["joint"].as_str().expect("a constant-speed drive");
    let omega = speed_si(&drive["speed"]);
    let (constant, other) = scenario_constant_loads(&scen);
    assert!(
        other.is_empty(),
        "loads the test cannot evaluate: {other:?}"
    );
    let props = mass_props(&urdf);
    check_power_balance(
        "shipped four-bar",
        &urdf,
        &report,
        gravity_of(&scen),
        &[(joint, omega)],
        &|_, s| constant_load_power(&props, &constant, s),
    );
}
