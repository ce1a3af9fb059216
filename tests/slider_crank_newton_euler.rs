//! Independent verification of the analyser on the planar slider-crank.
//!
//! The reference (tests/common) is written out from first principles and shares nothing with the
//! analyser: closed-form loop-closure kinematics (rod angle from r sinθ + l sinβ = e, derivatives
//! by hand), then the Newton–Euler equations of crank, rod and piston (9 equations for the pin
//! forces F01, F12, F23, the guide normal force N and moment M, and the drive torque T) with the
//! friction laws of the contract, solved by Newton's method with a finite-difference Jacobian to a
//! relative 1e-15. The analyser's JSON report is compared at every sample to 1e-9 of the scale of
//! each quantity (its largest magnitude over the revolution).
//!
//! The first tests check the reference itself: its kinematics against finite differences of its
//! positions, and its dynamics against the energy balance T·ω = dKE/dt − P_ext − Σ T_f·ω_rel.

mod common;

use common::*;
use std::f64::consts::PI;

const STEPS: usize = 72;
const STEP_DEG: f64 = 5.0;
const RTOL: f64 = 1e-9;

fn theta(k: usize) -> f64 {
    k as f64 * (STEP_DEG * PI / 180.0)
}

fn gravity() -> [f64; 3] {
    [0.0, -G0, 0.0]
}

fn piston_load() -> Vec<PointLoad> {
    vec![PointLoad {
        link: "piston",
        point: [0.0, 0.0, 0.0],
        force: [-5000.0, 0.0, 0.0],
    }]
}

/// The piston load plus a force on the rod away from its centre of mass and off its axis, so that
/// the point of application matters.
fn piston_and_rod_loads() -> Vec<PointLoad> {
    let mut l = piston_load();
    l.push(PointLoad {
        link: "rod",
        point: [0.1, 0.01, 0.0],
        force: [150.0, 400.0, 0.0],
    });
    l
}

fn with_mu(mu: [f64; 4]) -> SliderCrank {
    SliderCrank {
        mu,
        ..SliderCrank::default()
    }
}

// ------------------------------------------------------------------------------------------------
// The reference on its own
// ------------------------------------------------------------------------------------------------

#[test]
fn reference_kinematics_match_finite_differences() {
    let omega = rpm(2000.0);
    for e in [0.0, 0.02, -0.03] {
        let sc = SliderCrank {
            e,
            ..SliderCrank::default()
        };
        for k in 0..STEPS {
            let t = theta(k) + 0.01; // away from the grid, where nothing is special
            let h = 1e-4;
            let (km, k0, kp) = (
                sc.kinematics(t - h, omega),
                sc.kinematics(t, omega),
                sc.kinematics(t + h, omega),
            );
            // Closure.
            let pin = [
                k0.pa[0] + sc.l * k0.beta.cos(),
                k0.pa[1] + sc.l * k0.beta.sin(),
            ];
            assert!((pin[0] - k0.x).abs() < 1e-15 && (pin[1] - e).abs() < 1e-15);
            // d/dt = ω d/dθ.
            let d1 = |a: f64, b: f64| omega * (b - a) / (2.0 * h);
            let d2 = |a: f64, m: f64, b: f64| omega * omega * (b - 2.0 * m + a) / (h * h);
            let close = |name: &str, want: f64, got: f64, sc: f64, tol: f64| {
                assert!(
                    (want - got).abs() <= tol * sc,
                    "{name} at θ={t}, e={e}: closed form {got}, finite difference {want}"
                );
            };
            close("β̇", d1(km.beta, kp.beta), k0.beta_d, omega, 1e-7);
            close(
                "β̈",
                d2(km.beta, k0.beta, kp.beta),
                k0.beta_dd,
                omega * omega,
                1e-6,
            );
            close("ẋ", d1(km.x, kp.x), k0.x_d, sc.r * omega, 1e-7);
            close(
                "ẍ",
                d2(km.x, k0.x, kp.x),
                k0.x_dd,
                sc.r * omega * omega,
                1e-6,
            );
            for i in 0..3 {
                for c in 0..2 {
                    let s = sc.r * omega;
                    close("v_G", d1(km.g[i][c], kp.g[i][c]), k0.v[i][c], s, 1e-7);
                    let fd = d1(km.v[i][c], kp.v[i][c]);
                    close("a_G", fd, k0.a[i][c], s * omega, 1e-7);
                }
            }
        }
    }
}

#[test]
fn reference_satisfies_the_energy_balance() {
    let omega = rpm(2000.0);
    let g = [0.0, -G0];
    for (e, mu, model) in [
        (0.0, [0.0; 4], FrictionModel::Circle),
        (0.02, [0.0; 4], FrictionModel::Circle),
        (0.0, [0.3; 4], FrictionModel::Circle),
        (0.02, [0.1, 0.3, 0.2, 0.25], FrictionModel::Linear),
    ] {
        let sc = SliderCrank {
            e,
            mu,
            model,
            ..SliderCrank::default()
        };
        let loads = piston_and_rod_loads();
        let mut sols = Vec::new();
        let mut terms = Vec::new();
        for k in 0..STEPS {
            let kin = sc.kinematics(theta(k), omega);
            let s = sc.solve(&kin, g, &loads);
            terms.push(sc.power_terms(&kin, &s, g, &loads));
            sols.push(s);
        }
        let pmax = sols.iter().fold(0.0f64, |m, s| m.max((s.t * omega).abs()));
        for (k, (s, (dke, pext, pf))) in sols.iter().zip(&terms).enumerate() {
            let lhs = s.t * omega;
            let rhs = dke - pext - pf;
            assert!(
                (lhs - rhs).abs() <= 1e-12 * pmax,
                "e={e} μ={mu:?}: step {k}: T·ω = {lhs}, dKE/dt − P_ext − P_f = {rhs}"
            );
            // Friction dissipates, and each law holds with the converged reaction.
            assert!(*pf <= 1e-12 * pmax, "friction power {pf} > 0 at step {k}");
        }
        // Friction raises the mean drive power over a revolution.
        if mu.iter().any(|&m| m > 0.0) {
            let free = SliderCrank {
                mu: [0.0; 4],
                ..sc.clone()
            };
            let mean = |s: &SliderCrank| {
                (0..STEPS)
                    .map(|k| s.solve(&s.kinematics(theta(k), omega), g, &loads).t)
                    .sum::<f64>()
                    / STEPS as f64
            };
            assert!(mean(&sc) > mean(&free) + 1.0);
        }
    }
}

// ------------------------------------------------------------------------------------------------
// The analyser against the reference
// ------------------------------------------------------------------------------------------------

/// Run the analyser on `sc` with `loads` and compare every reported quantity with the reference.
fn check_against_reference(sc: &SliderCrank, loads: &[PointLoad], extra: &[&str], label: &str) {
    let scenario = constant_speed_scenario(
        "crank_joint",
        "2000rpm",
        "0deg",
        "5deg",
        STEPS,
        gravity(),
        loads,
    );
    let files = write_case(&sc.urdf(), &scenario);
    let mut args = vec!["--tol", "1e-12"];
    args.extend_from_slice(extra);
    let report = analyse(&files.urdf, &files.scenario, &args);
    compare_with_reference(sc, &report, &|_| loads.to_vec(), label);
}

/// Compare a report of the slider-crank `sc` at 2000 rpm, 72 samples of 5° from 0°, gravity −y,
/// with the reference; `loads_at(k)` are the loads at sample k.
fn compare_with_reference(
    sc: &SliderCrank,
    report: &serde_json::Value,
    loads_at: &dyn Fn(usize) -> Vec<PointLoad>,
    label: &str,
) {
    let omega = rpm(2000.0);
    let steps = steps(report);
    assert_eq!(steps.len(), STEPS, "{label}: number of steps");

    let g = [gravity()[0], gravity()[1]];
    let kins: Vec<ScKin> = (0..STEPS).map(|k| sc.kinematics(theta(k), omega)).collect();
    let sols: Vec<ScSolution> = kins
        .iter()
        .enumerate()
        .map(|(k, kin)| sc.solve(kin, g, &loads_at(k)))
        .collect();

    let mut ck = Checker::new();
    let col = |f: &dyn Fn(&serde_json::Value) -> f64| -> Vec<f64> { steps.iter().map(f).collect() };
    let colv = |f: &dyn Fn(&serde_json::Value) -> [f64; 3]| -> Vec<[f64; 3]> {
        steps.iter().map(f).collect()
    };

    // Sample bookkeeping.
    for (k, s) in steps.iter().enumerate() {
        if s["index"].as_u64() != Some(k as u64) {
            ck.fail(format!("step {k}: index is {}", s["index"]));
        }
    }
    let th: Vec<f64> = kins.iter().map(|k| k.theta).collect();
    ck.series(
        "drive_positions.crank_joint",
        &th,
        &col(&|s| num(s, &["drive_positions", "crank_joint"])),
        2.0 * PI,
        1e-12,
    );
    let time: Vec<f64> = th.iter().map(|t| t / omega).collect();
    ck.series("time", &time, &col(&|s| num(s, &["time"])), 0.0, 1e-12);

    // Scales for quantities that vanish along the whole trajectory.
    let fmax = sols.iter().fold(0.0f64, |m, s| {
        m.max(norm(s.f01))
            .max(norm(s.f12))
            .max(norm(s.f23))
            .max(s.n.abs())
    });
    let tmax = sols.iter().fold(0.0f64, |m, s| m.max(s.t.abs()));

    // Drive effort.
    let t_ref: Vec<f64> = sols.iter().map(|s| s.t).collect();
    ck.series(
        "drive_efforts.crank_joint",
        &t_ref,
        &col(&|s| num(s, &["drive_efforts", "crank_joint"])),
        0.0,
        RTOL,
    );

    // Reactions.
    let zero3 = vec![[0.0; 3]; STEPS];
    let forces: [(&str, Vec<[f64; 3]>); 4] = [
        ("crank_joint", sols.iter().map(|s| to3(s.f01)).collect()),
        ("crank_pin", sols.iter().map(|s| to3(s.f12)).collect()),
        ("piston_pin", sols.iter().map(|s| to3(s.f23)).collect()),
        ("slider", sols.iter().map(|s| [0.0, s.n, 0.0]).collect()),
    ];
    for (name, want) in &forces {
        let got = colv(&|s| vec3(s, &["joints", name, "force"]));
        ck.vectors(&format!("{name}.force"), want, &got, fmax * 1e-3, RTOL);
        let got_m = colv(&|s| vec3(s, &["joints", name, "moment"]));
        if *name == "slider" {
            let want_m: Vec<[f64; 3]> = sols.iter().map(|s| [0.0, 0.0, s.m]).collect();
            ck.vectors("slider.moment", &want_m, &got_m, tmax * 1e-3, RTOL);
        } else {
            // A revolute joint about z in a planar load case transmits no moment.
            ck.vectors(&format!("{name}.moment"), &zero3, &got_m, tmax, RTOL);
        }
    }

    // Friction and relative velocities.
    for (j, name) in SC_JOINTS.iter().enumerate() {
        let (ffloor, vunit) = if *name == "slider" {
            (fmax, sc.r * omega)
        } else {
            (tmax, omega)
        };
        let want: Vec<f64> = sols.iter().map(|s| s.friction[j]).collect();
        let got = col(&|s| num(s, &["joints", name, "friction"]));
        ck.series(
            &format!("{name}.friction"),
            &want,
            &got,
            ffloor * 1e-3,
            RTOL,
        );
        let want: Vec<f64> = kins.iter().map(|k| k.rel[j]).collect();
        let got = col(&|s| num(s, &["joints", name, "relative_velocity"]));
        ck.series(
            &format!("{name}.relative_velocity"),
            &want,
            &got,
            vunit,
            RTOL,
        );
    }

    // Samples where a joint with friction has zero relative velocity: sign(0) = 0 (checked above
    // through the friction values) and the step must say so.
    for (k, s) in sols.iter().enumerate() {
        for (j, name) in SC_JOINTS.iter().enumerate() {
            if sc.mu[j] > 0.0 && s.signs[j] == 0.0 {
                let flags = steps[k]["flags"].as_array();
                if flags.is_none_or(|f| f.is_empty()) {
                    ck.fail(format!(
                        "step {k} (θ = {:.1}°): {name} has zero relative velocity with μ = {} but \
                         flags = {}",
                        theta(k).to_degrees(),
                        sc.mu[j],
                        steps[k]["flags"]
                    ));
                }
            }
        }
    }

    // No friction: no iterations.
    if sc.mu.iter().all(|&m| m == 0.0) {
        for (k, s) in steps.iter().enumerate() {
            if s["iterations"].as_u64() != Some(0) {
                ck.fail(format!(
                    "step {k}: μ = 0 but iterations = {}",
                    s["iterations"]
                ));
            }
        }
    }
    // The residual the analyser reports should honour --tol 1e-12 (loosely: 1e-10).
    for (k, s) in steps.iter().enumerate() {
        match s["residual"].as_f64() {
            Some(r) if r <= 1e-10 => {}
            other => ck.fail(format!("step {k}: residual {other:?} with --tol 1e-12")),
        }
    }
    ck.finish(label);
}

#[test]
fn frictionless_all_methods() {
    let sc = with_mu([0.0; 4]);
    for method in ["newton", "paper", "fixed-point"] {
        check_against_reference(
            &sc,
            &piston_load(),
            &["--method", method],
            &format!("μ = 0, --method {method}"),
        );
    }
}

#[test]
fn mu_0_1_everywhere() {
    check_against_reference(
        &with_mu([0.1; 4]),
        &piston_load(),
        &[],
        "μ = 0.1 in every joint",
    );
}

#[test]
fn mu_0_3_everywhere_newton() {
    check_against_reference(
        &with_mu([0.3; 4]),
        &piston_load(),
        &["--method", "newton"],
        "μ = 0.3 in every joint, newton",
    );
}

#[test]
fn mu_0_3_everywhere_paper() {
    check_against_reference(
        &with_mu([0.3; 4]),
        &piston_load(),
        &["--method", "paper"],
        "μ = 0.3 in every joint, paper",
    );
}

#[test]
fn mu_0_3_everywhere_fixed_point() {
    check_against_reference(
        &with_mu([0.3; 4]),
        &piston_load(),
        &["--method", "fixed-point"],
        "μ = 0.3 in every joint, fixed-point",
    );
}

#[test]
fn offset_piston_axis_with_friction() {
    let sc = SliderCrank {
        e: 0.02,
        ..with_mu([0.3; 4])
    };
    check_against_reference(
        &sc,
        &piston_and_rod_loads(),
        &[],
        "e = 0.02, μ = 0.3, loads on piston and rod",
    );
}

#[test]
fn linear_friction_model() {
    let sc = SliderCrank {
        model: FrictionModel::Linear,
        ..with_mu([0.3; 4])
    };
    check_against_reference(&sc, &piston_load(), &[], "linear model, μ = 0.3");
}

#[test]
fn friction_in_the_slider_only() {
    check_against_reference(
        &with_mu([0.0, 0.0, 0.0, 0.3]),
        &piston_load(),
        &[],
        "μ = 0.3 in the slider only",
    );
}

#[test]
fn friction_in_the_revolutes_only() {
    check_against_reference(
        &with_mu([0.3, 0.3, 0.3, 0.0]),
        &piston_load(),
        &[],
        "μ = 0.3 in the revolutes only",
    );
}

#[test]
fn mixed_coefficients_offset_linear_paper_method() {
    let sc = SliderCrank {
        e: -0.015,
        model: FrictionModel::Linear,
        ..with_mu([0.05, 0.2, 0.15, 0.25])
    };
    check_against_reference(
        &sc,
        &piston_and_rod_loads(),
        &["--method", "paper"],
        "e = −0.015, linear, mixed μ, paper",
    );
}

/// The `--link-states` extension: centre-of-mass states against the closed-form kinematics.
#[test]
fn link_states_match_closed_form_kinematics() {
    let omega = rpm(2000.0);
    let sc = SliderCrank {
        e: 0.02,
        ..with_mu([0.3; 4])
    };
    let scenario = constant_speed_scenario(
        "crank_joint",
        "2000rpm",
        "0deg",
        "5deg",
        STEPS,
        gravity(),
        &piston_load(),
    );
    let files = write_case(&sc.urdf(), &scenario);
    let report = analyse(
        &files.urdf,
        &files.scenario,
        &["--tol", "1e-12", "--link-states"],
    );
    let steps = steps(&report);
    assert_eq!(steps.len(), STEPS);
    let kins: Vec<ScKin> = (0..STEPS).map(|k| sc.kinematics(theta(k), omega)).collect();
    let mut ck = Checker::new();
    for (i, link) in SC_LINKS.iter().enumerate() {
        let states: Vec<LinkState> = steps.iter().map(|s| link_state(s, link)).collect();
        let pick = |f: &dyn Fn(&LinkState) -> [f64; 3]| -> Vec<[f64; 3]> {
            states.iter().map(f).collect()
        };
        let want =
            |f: &dyn Fn(&ScKin) -> [f64; 3]| -> Vec<[f64; 3]> { kins.iter().map(f).collect() };
        let (r, w) = (sc.r, omega);
        ck.vectors(
            &format!("{link}.com"),
            &want(&|k| to3(k.g[i])),
            &pick(&|s| s.com),
            r,
            RTOL,
        );
        ck.vectors(
            &format!("{link}.velocity"),
            &want(&|k| to3(k.v[i])),
            &pick(&|s| s.v),
            r * w,
            RTOL,
        );
        ck.vectors(
            &format!("{link}.acceleration"),
            &want(&|k| to3(k.a[i])),
            &pick(&|s| s.a),
            r * w * w,
            RTOL,
        );
        ck.vectors(
            &format!("{link}.angular_velocity"),
            &want(&|k| [0.0, 0.0, k.w[i]]),
            &pick(&|s| s.w),
            w,
            RTOL,
        );
        ck.vectors(
            &format!("{link}.angular_acceleration"),
            &want(&|k| [0.0, 0.0, k.alpha[i]]),
            &pick(&|s| s.alpha),
            w * w,
            RTOL,
        );
    }
    ck.finish("link states, e = 0.02");
}

/// robots/slider_crank.urdf with robots/slider_crank.json (the paper's slider-crank, μ = 0.3
/// everywhere, under the gas pressure) against the reference. The model's parameters are read
/// from the shipped URDF and must be the paper's; the pressure is read here from
/// robots/slider_crank_pressure.csv and interpolated linearly in the crank angle: 0.003·p along
/// −x at the piston frame origin.
#[test]
fn shipped_slider_crank_with_pressure_matches_reference() {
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
    let scen: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&scen_path).unwrap()).unwrap();
    let sc = with_mu([0.3; 4]);

    // The shipped model is the one the reference describes.
    let model = PlanarModel::new(&urdf);
    let com_x = [sc.r / 2.0, sc.l / 2.0, 0.0];
    for (i, link) in SC_LINKS.iter().enumerate() {
        let mp = model.props(link);
        assert_eq!(mp.mass, sc.m[i], "{link} mass");
        assert_eq!(mp.inertia[2][2], sc.izz[i], "{link} izz");
        assert_eq!(mp.com, [com_x[i], 0.0, 0.0], "{link} centre of mass");
    }
    let origin = |child: &str| {
        model
            .joints
            .iter()
            .find(|j| j.child == child)
            .map(|j| (j.xyz, j.rpy))
            .unwrap()
    };
    assert_eq!(origin("crank"), ([0.0; 3], [0.0; 3]));
    assert_eq!(origin("rod"), ([sc.r, 0.0, 0.0], [0.0; 3]));
    let (xyz, rpy) = origin("piston");
    assert!((xyz[0] - (sc.r + sc.l)).abs() < 1e-12 && xyz[1] == 0.0 && rpy == [0.0; 3]);
    let doc = roxmltree::Document::parse(&urdf).unwrap();
    for name in SC_JOINTS {
        let j = doc
            .descendants()
            .find(|n| n.attribute("name") == Some(name) && n.tag_name().name().ends_with("joint"))
            .unwrap_or_else(|| panic!("no joint {name}"));
        let f = j
            .children()
            .find(|c| c.tag_name().name() == "friction")
            .unwrap_or_else(|| panic!("{name} has no friction tag"));
        assert_eq!(f.attribute("mu"), Some("0.3"), "{name} mu");
        if name != "slider" {
            assert_eq!(
                f.attribute("pin_radius").map(|r| r.parse::<f64>().unwrap()),
                Some(0.025)
            );
            assert!(matches!(
                f.attribute("model"),
                None | Some("friction_circle")
            ));
        }
    }
    if let Some(l) = doc
        .descendants()
        .find(|n| n.attribute("name") == Some("piston_pin"))
    {
        let o = l.children().find(|c| c.has_tag_name("origin")).unwrap();
        assert_eq!(o.attribute("xyz").map(str::trim), Some("0.286 0 0"));
    }
    assert_eq!(
        scen["drive"],
        serde_json::json!({"joint": "crank_joint", "speed": "2000rpm", "start": "0deg",
                           "step": "5deg", "steps": 72})
    );
    assert_eq!(vec3(&scen, &["gravity"]), gravity());
    assert_eq!(scen["loads"].as_array().map(Vec::len), Some(1));

    let table = read_angle_table(&robots().join("slider_crank_pressure.csv"));
    let report = analyse(&urdf_path, &scen_path, &["--tol", "1e-12"]);
    compare_with_reference(
        &sc,
        &report,
        &|k| {
            vec![PointLoad {
                link: "piston",
                point: [0.0; 3],
                force: [-0.003 * table.eval(theta(k)), 0.0, 0.0],
            }]
        },
        "shipped slider-crank with the pressure load",
    );
}
