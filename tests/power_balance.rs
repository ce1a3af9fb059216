//! Power balance: at every sample of a prescribed motion, any correct solution satisfies
//!
//!   Σ drive_effort·drive_speed = dKE/dt − P(gravity, loads, springs) − Σ_joints friction·relative_velocity
//!
//! whatever the formulation (ideal constraint reactions do no work; friction torque T_f on the
//! child and −T_f on the parent dissipate T_f·ω_rel). dKE/dt = Σ m v·a + I_zz ω α for planar
//! motion, with v, a, ω, α of each centre of mass from the analyser's `--link-states` and the
//! masses and inertias read from the URDF with roxmltree. Checked to 1e-9 of the largest drive
//! power over the trajectory.

mod common;

use common::*;
use serde_json::Value;

const RTOL: f64 = 1e-9;

/// External power on the mechanism at one step, other than gravity (added from the mass
/// properties), computed from the step's link states.
type LoadPower<'a> = dyn Fn(usize, &Value) -> f64 + 'a;

/// Check the balance at every step; `drives` lists each driven joint with its speed.
fn check_power_balance(
    label: &str,
    model: &PlanarModel,
    report: &Value,
    gravity: [f64; 3],
    drives: &[(&str, f64)],
    load_power: &LoadPower,
) {
    let steps = steps(report);
    assert!(!steps.is_empty(), "{label}: no steps");
    let mut drive = Vec::new();
    let mut rhs = Vec::new();
    let mut parts = Vec::new();
    for (k, s) in steps.iter().enumerate() {
        let mut dke = 0.0;
        let mut pg = 0.0;
        for mp in &model.props {
            if model.roots.contains(&mp.link) {
                continue; // fixed to the world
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
        "Σ effort·speed against dKE/dt − P_ext − P_friction",
        &rhs,
        &drive,
        scale,
        RTOL,
    );
    if let Some(k) = (0..drive.len()).max_by(|&a, &b| {
        (drive[a] - rhs[a])
            .abs()
            .total_cmp(&(drive[b] - rhs[b]).abs())
    }) {
        let (dke, pg, pl, pf) = parts[k];
        eprintln!(
            "{label}: worst step {k}: drive {:.9e}, dKE/dt {dke:.9e}, P_gravity {pg:.9e}, \
             P_loads {pl:.9e}, P_friction {pf:.9e}, imbalance {:.3e} (scale {scale:.3e})",
            drive[k],
            drive[k] - rhs[k]
        );
    }
    // Friction dissipates, and it is there at all where the model has friction.
    for (k, (_, _, _, pf)) in parts.iter().enumerate() {
        if *pf > RTOL * scale {
            ck.fail(format!("step {k}: friction power {pf:e} > 0"));
        }
    }
    ck.finish(label);
}

/// Power of constant point loads.
fn constant_load_power(model: &PlanarModel, loads: &[PointLoad], step: &Value) -> f64 {
    loads
        .iter()
        .map(|ld| {
            let (_, v) = model.point(step, ld.link, ld.point);
            ld.force[0] * v[0] + ld.force[1] * v[1]
        })
        .sum()
}

#[test]
fn slider_crank_with_friction_and_constant_loads() {
    let omega = rpm(2000.0);
    for (e, mu, fm) in [
        (0.0, [0.3; 4], FrictionModel::Circle),
        (0.02, [0.1, 0.3, 0.2, 0.25], FrictionModel::Linear),
    ] {
        let sc = SliderCrank {
            e,
            mu,
            model: fm,
            ..SliderCrank::default()
        };
        let loads = vec![
            PointLoad {
                link: "piston",
                point: [0.0; 3],
                force: [-5000.0, 300.0, 0.0],
            },
            // On the rod at its centre of mass, and at a point of the crank off its axis.
            PointLoad {
                link: "rod",
                point: [sc.l / 2.0, 0.0, 0.0],
                force: [120.0, -800.0, 0.0],
            },
            PointLoad {
                link: "crank",
                point: [0.05, 0.02, 0.0],
                force: [-300.0, 200.0, 0.0],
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
        let model = PlanarModel::new(&urdf);
        check_power_balance(
            &format!("slider-crank e = {e}, μ = {mu:?}, {fm:?}"),
            &model,
            &report,
            gravity,
            &[("crank_joint", omega)],
            &|_, s| constant_load_power(&model, &loads, s),
        );
    }
}

fn own_four_bar_loads(fb: &FourBar) -> Vec<PointLoad> {
    vec![
        // At the coupler's centre of mass, and at the rocker's tip (away from its centre of mass).
        PointLoad {
            link: "coupler",
            point: [fb.b / 2.0, 0.03, 0.0],
            force: [200.0, -300.0, 0.0],
        },
        PointLoad {
            link: "rocker",
            point: [fb.c, 0.0, 0.0],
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
    let model = PlanarModel::new(&urdf);
    for method in ["newton", "paper", "fixed-point"] {
        let report = analyse(
            &files.urdf,
            &files.scenario,
            &["--tol", "1e-12", "--link-states", "--method", method],
        );
        check_power_balance(
            &format!("own four-bar, μ = {}, --method {method}", fb.mu),
            &model,
            &report,
            gravity,
            &[("crank_joint", rpm(600.0))],
            &|_, s| constant_load_power(&model, &loads, s),
        );
    }
}

#[test]
fn own_four_bar_with_a_spring_damper() {
    let fb = FourBar::default();
    let urdf = fb.urdf();
    let loads = own_four_bar_loads(&fb);
    let gravity = [0.0, -G0, 0.0];
    let mut scen =
        constant_speed_scenario("crank_joint", "600rpm", "0deg", "5deg", 72, gravity, &loads);
    // From a fixed point to the rocker, at a point that is not its centre of mass.
    let spring = serde_json::json!({
        "spring": {
            "a": {"link": "world", "point": [0.25, 0.45, 0.0]},
            "b": {"link": "rocker", "point": [0.8 * fb.c, 0.01, 0.0]},
            "stiffness": 4000.0, "rest_length": 0.2, "damping": 15.0
        }
    });
    scen["loads"].as_array_mut().unwrap().push(spring.clone());
    let spring = Spring::from_json(&spring["spring"]);
    let files = write_case(&urdf, &scen);
    let model = PlanarModel::new(&urdf);
    let report = analyse(
        &files.urdf,
        &files.scenario,
        &["--tol", "1e-12", "--link-states"],
    );
    check_power_balance(
        "own four-bar with a spring-damper",
        &model,
        &report,
        gravity,
        &[("crank_joint", rpm(600.0))],
        &|_, s| constant_load_power(&model, &loads, s) + spring.power(&model, s),
    );
}

// ------------------------------------------------------------------------------------------------
// The shipped models
// ------------------------------------------------------------------------------------------------

/// Speed of a constant-speed drive in SI from a scenario's value.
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

/// A scenario's loads: constant point forces, springs, and whatever else (returned as is, for the
/// caller to handle or to refuse).
fn scenario_loads(scen: &Value) -> (Vec<PointLoad>, Vec<Spring>, Vec<Value>) {
    let (mut constant, mut springs, mut other) = (Vec::new(), Vec::new(), Vec::new());
    for l in scen["loads"].as_array().into_iter().flatten() {
        if l["spring"].is_object() {
            springs.push(Spring::from_json(&l["spring"]));
        } else if let (Some(link), true) = (l["link"].as_str(), l["force"].is_array()) {
            constant.push(PointLoad {
                link: Box::leak(link.to_string().into_boxed_str()),
                force: vec3(l, &["force"]),
                point: if l["point"].is_array() {
                    vec3(l, &["point"])
                } else {
                    [0.0; 3]
                },
            });
        } else {
            other.push(l.clone());
        }
    }
    (constant, springs, other)
}

fn gravity_of(scen: &Value) -> [f64; 3] {
    if scen["gravity"].is_array() {
        vec3(scen, &["gravity"])
    } else {
        [0.0, 0.0, -G0]
    }
}

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// robots/slider_crank.urdf with robots/slider_crank.json. The pressure load is evaluated here
/// from robots/slider_crank_pressure.csv (crank angle in degrees against gauge pressure in Pa),
/// interpolated linearly in the crank angle, periodic over a revolution: force on the piston
/// 0.003·p along −x at the piston frame origin (the scenario's `scale` and `direction`).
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
    let scen = read_json(&scen_path);
    let report = analyse(&urdf_path, &scen_path, &["--tol", "1e-12", "--link-states"]);
    let drive = &scen["drive"];
    let joint = drive["joint"].as_str().expect("a constant-speed drive");
    let omega = speed_si(&drive["speed"]);
    let (constant, springs, other) = scenario_loads(&scen);
    assert!(
        springs.is_empty(),
        "the shipped slider-crank changed: springs"
    );
    assert_eq!(
        other.len(),
        1,
        "the shipped slider-crank changed: expected one tabulated load, found {other:?}"
    );
    let tab = &other[0];
    assert_eq!(tab["link"], "piston");
    assert_eq!(vec3(tab, &["direction"]), [-1.0, 0.0, 0.0]);
    assert_eq!(vec3(tab, &["point"]), [0.0, 0.0, 0.0]);
    assert_eq!(tab["magnitude"]["scale"].as_f64(), Some(0.003));
    let table = read_angle_table(&robots().join("slider_crank_pressure.csv"));
    let model = PlanarModel::new(&urdf);
    check_power_balance(
        "shipped slider-crank with the pressure load",
        &model,
        &report,
        gravity_of(&scen),
        &[(joint, omega)],
        &|_, s| {
            let angle = num(s, &["drive_positions", joint]);
            let force = -0.003 * table.eval(angle);
            let (_, v) = model.point(s, "piston", [0.0; 3]);
            constant_load_power(&model, &constant, s) + force * v[0]
        },
    );
}

/// robots/four_bar.urdf with robots/four_bar.json: constant loads (the one at the rocker's tip is
/// placed from the rocker's angle about its fixed hinge) and springs are evaluated; any other kind
/// of load fails the test rather than being left out of the balance.
#[test]
fn shipped_four_bar() {
    if !shipped(&["four_bar.urdf", "four_bar.json"]) {
        return;
    }
    let urdf_path = robots().join("four_bar.urdf");
    let scen_path = robots().join("four_bar.json");
    let urdf = std::fs::read_to_string(&urdf_path).unwrap();
    let scen = read_json(&scen_path);
    let report = analyse(&urdf_path, &scen_path, &["--tol", "1e-12", "--link-states"]);
    let drive = &scen["drive"];
    let joint = drive["joint"].as_str().expect("a constant-speed drive");
    let omega = speed_si(&drive["speed"]);
    let (constant, springs, other) = scenario_loads(&scen);
    assert!(
        other.is_empty(),
        "loads the test cannot evaluate: {other:?}"
    );
    let model = PlanarModel::new(&urdf);
    check_power_balance(
        "shipped four-bar",
        &model,
        &report,
        gravity_of(&scen),
        &[(joint, omega)],
        &|_, s| {
            constant_load_power(&model, &constant, s)
                + springs.iter().map(|sp| sp.power(&model, s)).sum::<f64>()
        },
    );
}
