//! The per-sample shortcuts of the equations' assembly (issue 4) against the plain computations
//! they replace, bit for bit: the joint coordinates, point forces and friction geometry from the
//! rotations the kinematics cached (`Model::*_at`), the friction geometry written over storage
//! of another joint, the geometries the model declares fixed (`Model::friction_geometry_is_fixed`,
//! kept from the first sample) the same at every sample, the cheap speed bounds above the speed
//! scales, and a periodic load table within and beyond its first period.
//!
//! The shortcuts must not change a report: the comparisons are exact (`to_bits`), at every
//! sample of the shipped slider-crank and four-bar, planar models whose prismatic and revolute
//! joints carry friction.

use nalgebra::{Unit, Vector3};
use std::path::Path;
use tribo::analysis::{Analysis, Options, SampleResult};
use tribo::constraints::FrictionGeometry;
use tribo::friction::LoadLaw;
use tribo::scenario::{ForceTable, TableAxis};
use tribo::scene::{ModelChoice, Scene};

fn scene(robot: &str) -> Scene {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    let mech = tribo::urdf::read_urdf(&dir.join(format!("{robot}.urdf"))).unwrap();
    let scenario =
        tribo::scenario::read::read_scenario(&dir.join(format!("{robot}.json"))).unwrap();
    Scene::new(mech, &scenario, ModelChoice::Auto).unwrap()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A sparse row's entries with their values' bits.
type RowBits = Vec<(usize, u64)>;

fn geometry_bits(g: &FrictionGeometry) -> (RowBits, Vec<RowBits>) {
    let row =
        |r: &[(usize, f64)]| -> RowBits { r.iter().map(|&(i, v)| (i, v.to_bits())).collect() };
    (row(&g.dir), g.load.iter().map(|r| row(r)).collect())
}

/// At every sample of `robot`, with the kinematic state the analysis left: each `_at` shortcut
/// equals the plain method, and a geometry written over another joint's storage equals a fresh one.
fn check_shortcuts(robot: &str) {
    let scene = scene(robot);
    let model = scene.model.as_ref();
    assert_eq!(
        model.name(),
        "planar",
        "{robot}: the shortcuts under test are the planar model's"
    );
    let mut analysis = Analysis::new(&scene);
    let mut r = SampleResult::empty();
    let joints = scene.mechanism.joints.len();
    let links: Vec<_> = (0..scene.mechanism.links.len())
        .map(Some)
        .chain([None])
        .collect();
    let mut reused = FrictionGeometry::default();
    // The geometry of each joint the model declares fixed, at the first sample.
    let mut fixed: Vec<Option<_>> = vec![None; joints];
    let mut checked = 0;
    for k in 0..scene.schedule.samples.len() {
        analysis
            .sample_into(k, &Options::default(), &mut r)
            .unwrap();
        let kin = &analysis.kin;
        let (q, v) = (kin.q.as_slice(), kin.v.as_slice());
        let mut all = vec![None; joints];
        model.joint_coordinates_at(q, v, &kin.eval, &mut all);
        for (j, fixed) in fixed.iter_mut().enumerate() {
            let plain = model.joint_coordinate(j, q, v);
            let cached = model.joint_coordinate_at(j, q, v, &kin.eval);
            assert_eq!(
                plain.map(|(p, r)| (p.to_bits(), r.to_bits())),
                cached.map(|(p, r)| (p.to_bits(), r.to_bits())),
                "{robot} sample {k} joint {j}: coordinate"
            );
            assert_eq!(
                plain.map(|(p, r)| (p.to_bits(), r.to_bits())),
                all[j].map(|(p, r)| (p.to_bits(), r.to_bits())),
                "{robot} sample {k} joint {j}: coordinates of all joints at once"
            );
            for law in [
                LoadLaw::Journal { arm: 0.01 },
                LoadLaw::Guide {
                    mu: 0.3,
                    reaction_arm: Some(0.05),
                },
            ] {
                let mut fresh = FrictionGeometry::default();
                model.friction_geometry(j, &law, q, &kin.eval, &mut fresh);
                // `reused` holds the last joint's geometry (another pattern, often).
                model.friction_geometry_at(j, &law, q, v, &kin.eval, &mut reused);
                assert_eq!(
                    geometry_bits(&fresh),
                    geometry_bits(&reused),
                    "{robot} sample {k} joint {j}: geometry over reused storage"
                );
                assert!(!fresh.dir.is_empty() && fresh.load.len() == 2);
                if model.friction_geometry_is_fixed(j, &law) {
                    let first = fixed.get_or_insert_with(|| geometry_bits(&fresh));
                    assert_eq!(
                        *first,
                        geometry_bits(&fresh),
                        "{robot} sample {k} joint {j}: a fixed geometry changed"
                    );
                }
            }
        }
        let f = Vector3::new(120.0, -35.5, 7.25);
        let point = Vector3::new(0.031, -0.017, 0.004);
        for &link in &links {
            let (mut plain, mut cached) = (vec![0.5; model.nv()], vec![0.5; model.nv()]);
            model.add_point_force(link, &point, &f, q, &mut plain);
            model.add_point_force_at(link, &point, &f, q, &kin.eval, &mut cached);
            assert_eq!(
                bits(&plain),
                bits(&cached),
                "{robot} sample {k}: point force"
            );
        }
        // The cheap bounds of the speed scales bound them (the at-rest test relies on it).
        let (bounds, scales) = (model.speed_bounds(q, v), model.speed_scales(q, v));
        assert!(
            bounds.0 >= scales.0 && bounds.1 >= scales.1,
            "{robot} sample {k}: {bounds:?} {scales:?}"
        );
        checked += 1;
    }
    assert!(checked > 10, "{robot}: {checked} samples");
    // The revolute joints' journals are fixed (the shortcut is taken), the guide never is.
    assert!(
        fixed.iter().any(Option::is_some),
        "{robot}: no fixed geometry"
    );
    for j in 0..joints {
        let guide = LoadLaw::Guide {
            mu: 0.3,
            reaction_arm: Some(0.05),
        };
        assert!(!model.friction_geometry_is_fixed(j, &guide));
    }
}

#[test]
fn slider_crank_shortcuts_are_bit_identical() {
    check_shortcuts("slider_crank");
}

#[test]
fn four_bar_shortcuts_are_bit_identical() {
    check_shortcuts("four_bar");
}

/// A periodic table takes its abscissa within the first period as it is (no remainder): the same
/// values as a direct interpolation there, and one period on the same values again.
#[test]
fn periodic_table_within_and_beyond_the_first_period() {
    let table = ForceTable {
        direction: Unit::new_normalize(Vector3::new(1.0, 0.0, 0.0)),
        axis: TableAxis::DriveAngle,
        x: vec![0.5, 1.0, 2.0, 4.0],
        y: vec![10.0, 20.0, -5.0, 7.0],
        period: Some(6.0),
        unit: None,
        against_pos: None,
    };
    let lerp =
        |x: f64, (xa, ya): (f64, f64), (xb, yb): (f64, f64)| ya + (yb - ya) * (x - xa) / (xb - xa);
    assert_eq!(table.eval(0.5), 10.0);
    assert_eq!(
        table.eval(1.5).to_bits(),
        lerp(1.5, (1.0, 20.0), (2.0, -5.0)).to_bits()
    );
    assert_eq!(
        table.eval(3.0).to_bits(),
        lerp(3.0, (2.0, -5.0), (4.0, 7.0)).to_bits()
    );
    // Past the last point: towards the first one period on.
    assert_eq!(
        table.eval(5.0).to_bits(),
        lerp(5.0, (4.0, 7.0), (6.5, 10.0)).to_bits()
    );
    // One and two periods on, and before the first point: the same values (up to the rounding
    // of the shifted abscissa).
    for x in [0.75, 1.5, 3.0, 5.0] {
        for shift in [-6.0, 6.0, 12.0] {
            let (a, b) = (table.eval(x), table.eval(x + shift));
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                "{x} + {shift}: {a} vs {b}"
            );
        }
    }
}
