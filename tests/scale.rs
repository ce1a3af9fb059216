//! Scale invariance (issue 5, item 4): the shipped slider-crank and four-bar, with friction, with
//! their lengths scaled by 1e-3 and 1e3, their masses by 1e-3 and 1e3 and their speeds by 1e-2 and
//! 1e2 (one at a time, and all three at once), give results that scale exactly as physics says,
//! to 1e-9 relative, with the same friction iteration counts and the same flags.
//!
//! # The scaling
//!
//! Scale lengths by α, masses by β and the drive speed by γ (angles are dimensionless and stay as
//! they are; times scale as 1/γ, since the samples are at the same crank angles). The equations of
//! motion with Coulomb friction, M q̈ + … = Q + φ_qᵀλ + friction, stay the same equations in
//! the units (α m, β kg, 1/γ s) if every input with a dimension is converted to those units:
//!
//! | input                          | dimension     | factor  |
//! |--------------------------------|---------------|---------|
//! | `xyz` of every origin, `pin_radius`, shape sizes, load and spring points, rest length | L | α |
//! | mass                           | M             | β       |
//! | inertia                        | M L²          | β α²    |
//! | drive speed (rad/s)            | 1/T           | γ       |
//! | gravity                        | L/T²          | α γ²    |
//! | load forces, the pressure table's `scale` | M L/T² | β α γ² |
//! | spring stiffness               | M/T²          | β γ²    |
//! | spring damping                 | M/T           | β γ     |
//! | μ, `model`, axes, rpy, drive start and step (angles) | 1 | 1 |
//!
//! Friction stays similar because μ is dimensionless and the friction-circle arm
//! r_f = R·μ/√(1+μ²) is a length: a revolute joint's friction torque r_f·|F| scales as
//! α·(β α γ²), a prismatic joint's μ·|N| as a force. So every output scales as its dimension:
//! forces (reactions, prismatic friction) by β α γ², moments (reaction moments, drive torques,
//! revolute friction, frictionless drive torques) by β α² γ², relative velocities by γ (revolute)
//! or α γ (prismatic), `time` by 1/γ, drive positions (angles) by 1; link states: centre of mass
//! by α, its velocity by α γ, acceleration by α γ², angular velocity by γ, angular acceleration
//! by γ². The relative residual and the iteration counts are dimensionless: the same problem is
//! solved, so a scale-free solver takes the same steps (up to round-off) and stops at the same
//! iteration.
//!
//! Every number of the report is checked against the unscaled one: |x_scaled/factor − x| ≤
//! 1e-9·S, where S is the largest magnitude of that quantity over the trajectory (a vector's
//! largest norm), or, for a quantity that is zero throughout (an out-of-plane component), the
//! largest value of the same dimension anywhere in the report.
//!
//! Each of the three methods is checked (with the relative criterion `--tol`; the paper's
//! absolute criterion |Δλ| < tol in SI units is not scale-free by definition), in the planar model
//! that `--model auto` picks for these mechanisms, and in the spatial model, which sees them with
//! redundant constraints: values and iteration counts alike.
//!
//! Absolute lengths elsewhere, not exercised here (the shipped models give their pin radii in the
//! tags): `src/urdf/geometry.rs` `MIN_SIZE = 1e-3` m floors the link size used for the
//! "cylinder axis through the joint origin" tolerance (1e-6 of the size), and
//! `src/geometry/mod.rs` floors the contact search size at 1e-3 m likewise; below millimetre
//! scale both tolerances become relatively looser.
//!
//! The scaled URDF is written from the shipped text by scaling the attributes listed above, and the
//! test refuses (panics on) any numeric attribute or scenario key it does not know how to scale, so
//! that a change of the shipped files cannot make it pass by leaving something unscaled.

use serde_json::Value;
use std::path::{Path, PathBuf};
use tribo::analysis::{Analysis, Options};
use tribo::report::Report;
use tribo::scene::{ModelChoice, Scene};
use tribo::solve::{Criterion, Method};

const RTOL: f64 = 1e-9;

/// Length, mass and speed factors.
#[derive(Clone, Copy, Debug)]
struct Factors {
    length: f64,
    mass: f64,
    speed: f64,
}

impl Factors {
    fn force(&self) -> f64 {
        self.mass * self.length * self.speed * self.speed
    }
    fn torque(&self) -> f64 {
        self.mass * self.length * self.length * self.speed * self.speed
    }
    fn acceleration(&self) -> f64 {
        self.length * self.speed * self.speed
    }
    fn inertia(&self) -> f64 {
        self.mass * self.length * self.length
    }
    fn stiffness(&self) -> f64 {
        self.mass * self.speed * self.speed
    }
    fn damping(&self) -> f64 {
        self.mass * self.speed
    }
}

/// The seven cases: each factor alone at both ends, and all three together.
const CASES: &[Factors] = &[
    Factors {
        length: 1e-3,
        mass: 1.0,
        speed: 1.0,
    },
    Factors {
        length: 1e3,
        mass: 1.0,
        speed: 1.0,
    },
    Factors {
        length: 1.0,
        mass: 1e-3,
        speed: 1.0,
    },
    Factors {
        length: 1.0,
        mass: 1e3,
        speed: 1.0,
    },
    Factors {
        length: 1.0,
        mass: 1.0,
        speed: 1e-2,
    },
    Factors {
        length: 1.0,
        mass: 1.0,
        speed: 1e2,
    },
    Factors {
        length: 1e3,
        mass: 1e-3,
        speed: 1e2,
    },
];

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("robots")
}

// ------------------------------------------------------------------------------------------------
// Scaling the inputs
// ------------------------------------------------------------------------------------------------

/// Multiply every number of a whitespace-separated list.
fn scale_list(value: &str, s: f64) -> String {
    value
        .split_whitespace()
        .map(|t| {
            let x: f64 = t
                .parse()
                .unwrap_or_else(|_| panic!("`{t}` is not a number"));
            format!("{:e}", x * s)
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The joint type of the joint element enclosing `node` (or `node` itself).
fn joint_type<'a>(node: roxmltree::Node<'a, '_>) -> Option<&'a str> {
    node.ancestors()
        .find(|a| matches!(a.tag_name().name(), "joint" | "loop_joint"))
        .and_then(|j| j.attribute("type"))
}

/// The URDF text with lengths, masses and inertias scaled (speeds do not appear in a URDF that
/// has no damping, preload or stiction velocity, and the test refuses one that has).
fn scale_urdf(text: &str, f: Factors) -> String {
    let doc = roxmltree::Document::parse(text).expect("the shipped URDF is XML");
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for node in doc.descendants().filter(|n| n.is_element()) {
        let element = node.tag_name().name();
        for attr in node.attributes() {
            let factor = match (element, attr.name()) {
                ("origin" | "child_origin", "xyz") => Some(f.length),
                ("origin" | "child_origin", "rpy") | ("axis", "xyz") => None,
                ("mass", "value") => Some(f.mass),
                ("inertia", _) => Some(f.inertia()),
                ("friction", "pin_radius" | "reaction_arm" | "thrust_radius" | "bending_arm") => {
                    Some(f.length)
                }
                ("friction", "mu" | "model") => None,
                ("box", "size") | ("cylinder" | "capsule", "radius" | "length") => Some(f.length),
                ("sphere", "radius") => Some(f.length),
                // Limits are not used by the analysis; a prismatic joint's are lengths.
                ("limit", "lower" | "upper") if joint_type(node) == Some("prismatic") => {
                    Some(f.length)
                }
                ("limit", "lower" | "upper" | "effort" | "velocity") => None,
                (_, "name" | "link" | "type" | "version") => None,
                (e, a) => panic!(
                    "the scale test does not know how to scale <{e} {a}=\"{}\">: extend it",
                    attr.value()
                ),
            };
            if let Some(s) = factor {
                edits.push((attr.range_value(), scale_list(attr.value(), s)));
            }
        }
    }
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = text.to_string();
    for (range, value) in edits {
        out.replace_range(range, &value);
    }
    out
}

fn scale_vec(v: &mut Value, s: f64) {
    for x in v.as_array_mut().expect("a vector") {
        *x = (x.as_f64().expect("a plain number (SI)") * s).into();
    }
}

fn scale_num(v: &mut Value, s: f64) {
    *v = (v.as_f64().expect("a plain number (SI)") * s).into();
}

/// The scenario with gravity, drive speed, loads and springs scaled (see the table above).
fn scale_scenario(scen: &Value, f: Factors) -> Value {
    let mut s = scen.clone();
    let o = s.as_object_mut().expect("a scenario object");
    for (key, v) in o.iter_mut() {
        match key.as_str() {
            "schema" | "description" => {}
            "gravity" => scale_vec(v, f.acceleration()),
            "drive" => {
                for (k, d) in v
                    .as_object_mut()
                    .expect("a constant-speed drive")
                    .iter_mut()
                {
                    match k.as_str() {
                        "joint" | "steps" => {}
                        // Angles (the shipped drives turn cranks): dimensionless.
                        "start" | "step" => {
                            if let Some(t) = d.as_str() {
                                let q = tribo::units::parse_quantity(t).unwrap();
                                assert!(
                                    matches!(q.dim, None | Some(tribo::units::Dim::Angle)),
                                    "drive.{k} = {t}: the test scales angle drives only"
                                );
                            }
                        }
                        "speed" => {
                            let q = match d {
                                Value::String(t) => tribo::units::parse_quantity(t).unwrap(),
                                Value::Number(n) => tribo::units::Quantity::si(n.as_f64().unwrap()),
                                _ => panic!("drive.speed {d}"),
                            };
                            assert!(
                                matches!(q.dim, None | Some(tribo::units::Dim::AngularSpeed)),
                                "drive.speed: the test scales angular speeds only"
                            );
                            *d = (q.value * f.speed).into();
                        }
                        other => panic!("drive.{other}: not handled by the scale test"),
                    }
                }
            }
            "loads" => {
                for load in v.as_array_mut().expect("loads array") {
                    scale_load(load, f);
                }
            }
            other => panic!("scenario key `{other}` not handled by the scale test"),
        }
    }
    s
}

fn scale_load(load: &mut Value, f: Factors) {
    for (k, v) in load.as_object_mut().expect("a load object").iter_mut() {
        match k.as_str() {
            "link" | "direction" => {}
            "point" => scale_vec(v, f.length),
            "force" => scale_vec(v, f.force()),
            "magnitude" => {
                let m = v.as_object_mut().expect("a magnitude table");
                assert_eq!(
                    m.get("against").and_then(Value::as_str),
                    Some("angle"),
                    "a table against time would need its abscissae scaled by 1/γ"
                );
                let old = m.get("scale").and_then(Value::as_f64).unwrap_or(1.0);
                m.insert("scale".into(), (old * f.force()).into());
            }
            "spring" => {
                for (sk, sv) in v.as_object_mut().expect("a spring").iter_mut() {
                    match sk.as_str() {
                        "a" | "b" => {
                            if let Some(p) = sv.get_mut("point") {
                                scale_vec(p, f.length);
                            }
                        }
                        "stiffness" => scale_num(sv, f.stiffness()),
                        "damping" => scale_num(sv, f.damping()),
                        "rest_length" => scale_num(sv, f.length),
                        other => panic!("spring.{other}: not handled by the scale test"),
                    }
                }
            }
            other => panic!("load key `{other}`: not handled by the scale test"),
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Running and comparing
// ------------------------------------------------------------------------------------------------

/// Analyse URDF and scenario texts; the scenario is parsed as if it were the shipped file, so
/// that its CSV table is found.
fn analyse(
    urdf: &str,
    urdf_path: &Path,
    scen: &Value,
    scen_path: &Path,
    how: (Method, ModelChoice),
) -> Report {
    let mech = tribo::urdf::parse_urdf(urdf, urdf_path).unwrap_or_else(|e| panic!("{e}"));
    let text = serde_json::to_string_pretty(scen).unwrap();
    let scenario =
        tribo::scenario::read::parse_scenario(&text, scen_path).unwrap_or_else(|e| panic!("{e}"));
    let scene = Scene::new(mech, &scenario, how.1).unwrap_or_else(|e| panic!("{e}"));
    Analysis::new(&scene)
        .run(&Options {
            method: how.0,
            criterion: Criterion::Relative(1e-12),
            link_states: true,
        })
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The dimensions the comparison knows.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Dim {
    Force,
    Torque,
    Time,
    Angle,
    AngularSpeed,
    LinearSpeed,
    Length,
    Acceleration,
    AngularAcceleration,
}

impl Dim {
    fn factor(self, f: Factors) -> f64 {
        match self {
            Dim::Force => f.force(),
            Dim::Torque => f.torque(),
            Dim::Time => 1.0 / f.speed,
            Dim::Angle => 1.0,
            Dim::AngularSpeed => f.speed,
            Dim::LinearSpeed => f.length * f.speed,
            Dim::Length => f.length,
            Dim::Acceleration => f.acceleration(),
            Dim::AngularAcceleration => f.speed * f.speed,
        }
    }
}

/// One quantity along the trajectory: its components per step.
struct Series {
    name: String,
    dim: Dim,
    base: Vec<Vec<f64>>,
    scaled: Vec<Vec<f64>>,
}

/// Every number of a report, grouped by quantity, with its dimension.
fn quantities(base: &Report, scaled: &Report, prismatic: &[&str]) -> Vec<Series> {
    let mut out: Vec<Series> = Vec::new();
    let mut push = |name: String, dim: Dim, b: Vec<f64>, s: Vec<f64>| match out
        .iter_mut()
        .find(|q| q.name == name)
    {
        Some(q) => {
            q.base.push(b);
            q.scaled.push(s);
        }
        None => out.push(Series {
            name,
            dim,
            base: vec![b],
            scaled: vec![s],
        }),
    };
    assert_eq!(base.steps.len(), scaled.steps.len());
    for (b, s) in base.steps.iter().zip(&scaled.steps) {
        push("time".into(), Dim::Time, vec![b.time], vec![s.time]);
        let pairs = |x: &tribo::report::Ordered<f64>, y: &tribo::report::Ordered<f64>| {
            assert_eq!(
                x.0.iter().map(|p| &p.0).collect::<Vec<_>>(),
                y.0.iter().map(|p| &p.0).collect::<Vec<_>>()
            );
            x.0.iter()
                .zip(&y.0)
                .map(|((n, a), (_, c))| (n.clone(), *a, *c))
                .collect::<Vec<_>>()
        };
        for (n, x, y) in pairs(&b.drive_positions, &s.drive_positions) {
            push(format!("drive_positions.{n}"), Dim::Angle, vec![x], vec![y]);
        }
        for (n, x, y) in pairs(&b.drive_efforts, &s.drive_efforts) {
            push(format!("drive_efforts.{n}"), Dim::Torque, vec![x], vec![y]);
        }
        for (n, x, y) in pairs(&b.frictionless_drive_efforts, &s.frictionless_drive_efforts) {
            push(
                format!("frictionless_drive_efforts.{n}"),
                Dim::Torque,
                vec![x],
                vec![y],
            );
        }
        for ((n, jb), (n2, js)) in b.joints.0.iter().zip(&s.joints.0) {
            assert_eq!(n, n2);
            let slides = prismatic.contains(&n.as_str());
            push(
                format!("joints.{n}.force"),
                Dim::Force,
                jb.force.to_vec(),
                js.force.to_vec(),
            );
            push(
                format!("joints.{n}.moment"),
                Dim::Torque,
                jb.moment.to_vec(),
                js.moment.to_vec(),
            );
            push(
                format!("joints.{n}.friction"),
                if slides { Dim::Force } else { Dim::Torque },
                vec![jb.friction],
                vec![js.friction],
            );
            push(
                format!("joints.{n}.relative_velocity"),
                if slides {
                    Dim::LinearSpeed
                } else {
                    Dim::AngularSpeed
                },
                vec![jb.relative_velocity],
                vec![js.relative_velocity],
            );
        }
        let (lb, ls) = (b.links.as_ref().unwrap(), s.links.as_ref().unwrap());
        for ((n, mb), (n2, ms)) in lb.0.iter().zip(&ls.0) {
            assert_eq!(n, n2);
            for (what, dim, x, y) in [
                ("com", Dim::Length, mb.com, ms.com),
                ("velocity", Dim::LinearSpeed, mb.velocity, ms.velocity),
                (
                    "acceleration",
                    Dim::Acceleration,
                    mb.acceleration,
                    ms.acceleration,
                ),
                (
                    "angular_velocity",
                    Dim::AngularSpeed,
                    mb.angular_velocity,
                    ms.angular_velocity,
                ),
                (
                    "angular_acceleration",
                    Dim::AngularAcceleration,
                    mb.angular_acceleration,
                    ms.angular_acceleration,
                ),
            ] {
                push(format!("links.{n}.{what}"), dim, x.to_vec(), y.to_vec());
            }
        }
    }
    out
}

/// What to compare (flags and warnings always).
#[derive(Clone, Copy)]
struct Check {
    values: bool,
    iterations: bool,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Compare a scaled report with the base one; every failure as a line.
fn compare(
    label: &str,
    base: &Report,
    scaled: &Report,
    f: Factors,
    prismatic: &[&str],
    what: Check,
) -> Vec<String> {
    let mut failures = Vec::new();
    let series = quantities(base, scaled, prismatic);
    // The largest magnitude of each dimension anywhere: the floor for quantities that are zero.
    let mut dim_scale: Vec<(Dim, f64)> = Vec::new();
    for q in &series {
        let m = q.base.iter().map(|v| norm(v)).fold(0.0, f64::max);
        match dim_scale.iter_mut().find(|(d, _)| *d == q.dim) {
            Some((_, s)) => *s = s.max(m),
            None => dim_scale.push((q.dim, m)),
        }
    }
    let mut worst = (0.0f64, String::new());
    for q in &series {
        let factor = q.dim.factor(f);
        let own = q.base.iter().map(|v| norm(v)).fold(0.0, f64::max);
        let floor = dim_scale.iter().find(|(d, _)| *d == q.dim).unwrap().1;
        // A quantity that is zero but for round-off (an out-of-plane component, the moment of a
        // revolute joint in the plane) is compared against its dimension's scale.
        let scale = if own > 1e-12 * floor { own } else { floor };
        for (k, (b, s)) in q.base.iter().zip(&q.scaled).enumerate() {
            for (c, (x, y)) in b.iter().zip(s).enumerate() {
                let back = y / factor;
                let rel = if scale > 0.0 {
                    (back - x).abs() / scale
                } else {
                    (back - x).abs()
                };
                if what.values && (rel > RTOL || rel.is_nan()) {
                    failures.push(format!(
                        "{label}: {}[{c}] at step {k}: base {x:.15e}, scaled/factor {back:.15e} \
                         (factor {factor:e}), error {rel:.3e} of the scale {scale:.6e}",
                        q.name
                    ));
                }
                if rel > worst.0 || rel.is_nan() {
                    worst = (rel, format!("{}[{c}] at step {k}", q.name));
                }
            }
        }
    }
    for (k, (b, s)) in base.steps.iter().zip(&scaled.steps).enumerate() {
        if what.iterations && b.iterations != s.iterations {
            failures.push(format!(
                "{label}: step {k}: {} friction iterations unscaled, {} scaled",
                b.iterations, s.iterations
            ));
        }
        if b.flags != s.flags {
            failures.push(format!(
                "{label}: step {k}: flags {:?} unscaled, {:?} scaled",
                b.flags, s.flags
            ));
        }
    }
    if what.iterations && base.summary.total_iterations != scaled.summary.total_iterations {
        failures.push(format!(
            "{label}: {} friction iterations in all unscaled, {} scaled",
            base.summary.total_iterations, scaled.summary.total_iterations
        ));
    }
    let warn = |r: &Report| {
        r.summary
            .warnings
            .iter()
            .map(|w| w.code.clone())
            .collect::<Vec<_>>()
    };
    if warn(base) != warn(scaled) {
        failures.push(format!(
            "{label}: warnings {:?} unscaled, {:?} scaled",
            warn(base),
            warn(scaled)
        ));
    }
    eprintln!(
        "{label}: {} quantities, largest relative difference {:.3e} ({}), {} iterations",
        series.len(),
        worst.0,
        worst.1,
        scaled.summary.total_iterations
    );
    failures
}

/// The shipped robot `name` against each of [`CASES`], with every method, in `model`.
fn check_robot(name: &str, model: ModelChoice, what: Check) {
    let urdf_path = robots().join(format!("{name}.urdf"));
    let scen_path = robots().join(format!("{name}.json"));
    let urdf = std::fs::read_to_string(&urdf_path).unwrap();
    let scen: Value = serde_json::from_str(&std::fs::read_to_string(&scen_path).unwrap()).unwrap();
    let mech = tribo::urdf::parse_urdf(&urdf, &urdf_path).unwrap();
    assert!(
        mech.joints
            .iter()
            .any(|j| j.friction.as_ref().is_some_and(|f| f.mu > 0.0)),
        "{name}: the test needs friction on"
    );
    let prismatic: Vec<&str> = mech
        .joints
        .iter()
        .filter(|j| j.kind == tribo::model::JointKind::Prismatic)
        .map(|j| j.name.as_str())
        .collect();
    let mut failures = Vec::new();
    for method in [Method::Newton, Method::Paper, Method::FixedPoint] {
        let how = (method, model);
        let base = analyse(&urdf, &urdf_path, &scen, &scen_path, how);
        assert!(
            base.summary.total_iterations > 0,
            "{name}: friction iterates"
        );
        for &f in CASES {
            let label = format!(
                "{name} {} model, {} ×(L {:e}, m {:e}, ω {:e})",
                base.model,
                method.name(),
                f.length,
                f.mass,
                f.speed
            );
            let scaled_urdf = scale_urdf(&urdf, f);
            let scaled_scen = scale_scenario(&scen, f);
            let scaled = analyse(&scaled_urdf, &urdf_path, &scaled_scen, &scen_path, how);
            let mut more = compare(&label, &base, &scaled, f, &prismatic, what);
            more.truncate(20);
            failures.extend(more);
        }
    }
    assert!(
        failures.is_empty(),
        "{} differences:\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
}

#[test]
fn identity_scaling_reproduces_the_report() {
    let f = Factors {
        length: 1.0,
        mass: 1.0,
        speed: 1.0,
    };
    let urdf_path = robots().join("four_bar.urdf");
    let urdf = std::fs::read_to_string(&urdf_path).unwrap();
    let scen_path = robots().join("four_bar.json");
    let scen: Value = serde_json::from_str(&std::fs::read_to_string(&scen_path).unwrap()).unwrap();
    let how = (Method::Newton, ModelChoice::Auto);
    let a = analyse(&urdf, &urdf_path, &scen, &scen_path, how);
    let b = analyse(
        &scale_urdf(&urdf, f),
        &urdf_path,
        &scale_scenario(&scen, f),
        &scen_path,
        how,
    );
    assert_eq!(
        serde_json::to_value(&a.steps).unwrap(),
        serde_json::to_value(&b.steps).unwrap(),
        "rewriting the inputs unscaled changes nothing"
    );
}

const ALL: Check = Check {
    values: true,
    iterations: true,
};

/// The planar model (which `--model auto` picks for these mechanisms): values, iteration counts,
/// flags and warnings.
#[test]
fn slider_crank_scales() {
    check_robot("slider_crank", ModelChoice::Auto, ALL);
}

#[test]
fn four_bar_scales() {
    check_robot("four_bar", ModelChoice::Auto, ALL);
}

/// The spatial model on the same (planar) mechanisms, which it sees with redundant constraints:
/// the values scale to 1e-9 (they agree to about 4e-11 at `--tol 1e-12`)…
#[test]
fn spatial_model_values_scale() {
    let what = Check {
        values: true,
        iterations: false,
    };
    check_robot("slider_crank", ModelChoice::Spatial, what);
    check_robot("four_bar", ModelChoice::Spatial, what);
}

/// …and so do the iteration counts. With redundant constraints the unknowns are μ = Qᵀλ of the QR
/// of φ_q (`kinematics::Reduction`), which mixes forces (N) and moments (N·m): a residual scale
/// summed over Rᵀ's terms in μ changed with the length unit (four-bar, Newton at 1e-10: sample 13
/// converged in 1 iteration at residual 4.9e-11 unscaled, needed 2 with lengths ×1e3), as did a
/// warm start extrapolated in μ. The scale is now summed over φ_qᵀ's terms in λ = Qμ
/// (`solve::Problem::unreduced`), and the warm start extrapolates the joints' loads.
#[test]
fn spatial_model_iteration_counts_scale() {
    let what = Check {
        values: false,
        iterations: true,
    };
    check_robot("slider_crank", ModelChoice::Spatial, what);
    check_robot("four_bar", ModelChoice::Spatial, what);
}
