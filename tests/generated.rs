//! The generated benchmark mechanisms (N-cylinder engine, chain of N four-bars) are physically
//! consistent: power balance at every sample, drive power = dKE/dt − power of gravity and loads −
//! Σ friction·relative velocity, from the report's link motions (an energy argument the solver does
//! not use); and the sparse path (large N) agrees with the dense one.

use tribo::analysis::{Analysis, Options};
use tribo::bench::generate::{four_bar_chain, inline_engine, Generated};
use tribo::report::Report;
use tribo::scenario::{ForceValue, Load};

fn report(g: &Generated) -> Report {
    let scene = g.scene().unwrap();
    Analysis::new(&scene)
        .run(&Options {
            link_states: true,
            ..Default::default()
        })
        .unwrap()
}

fn power_balance(g: &Generated) {
    let mech = g.mechanism().unwrap();
    let r = report(g);
    let speed = match &g.scenario.drive {
        tribo::scenario::Drive::Constant { speed, .. } => speed.value,
        _ => unreachable!(),
    };
    let gravity = g.scenario.gravity;
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for s in &r.steps {
        let drive = s.drive_efforts.0[0].1 * speed;
        let links = s.links.as_ref().unwrap();
        let (mut ke_rate, mut external) = (0.0, 0.0);
        for (name, m) in &links.0 {
            let link = &mech.links[mech.link_id(name).unwrap()];
            let (v, a) = (
                nalgebra::Vector3::from(m.velocity),
                nalgebra::Vector3::from(m.acceleration),
            );
            let (w, al) = (m.angular_velocity[2], m.angular_acceleration[2]);
            ke_rate += link.mass * v.dot(&a) + link.inertia[(2, 2)] * w * al;
            external += link.mass * gravity.dot(&v);
        }
        for load in &g.scenario.loads {
            let Load::Force {
                link,
                force: ForceValue::Constant(f),
                point,
            } = load
            else {
                unreachable!()
            };
            let m = links.get(&link.name).unwrap();
            // The generated loads act at the centre of mass of a piston (point 0), or at the tip of
            // the last rocker: a bar hinged to the ground with its centre of mass at mid-length, so
            // the tip moves twice as fast as the centre.
            let com_v = nalgebra::Vector3::from(m.velocity);
            let v = if point.norm() == 0.0 {
                com_v
            } else {
                com_v * 2.0
            };
            external += f.dot(&v);
        }
        let dissipation: f64 = s
            .joints
            .0
            .iter()
            .map(|(_, j)| j.friction * j.relative_velocity)
            .sum();
        let balance = drive - (ke_rate - external - dissipation);
        worst = worst.max(balance.abs());
        scale = scale.max(drive.abs());
    }
    assert!(
        worst < 1e-8 * scale,
        "{}: power imbalance {worst:e} of {scale:e}",
        g.name
    );
}

#[test]
fn engine_power_balance() {
    power_balance(&inline_engine(3, 0.2));
}

#[test]
fn chain_power_balance() {
    power_balance(&four_bar_chain(3, 0.2));
}

#[test]
fn sparse_engine_power_balance() {
    // 16 cylinders: 99 coordinates, solved by the sparse LU and the full friction matrix.
    let g = inline_engine(16, 0.2);
    assert!(g.scene().unwrap().model.nv() > tribo::linalg::DENSE_MAX);
    power_balance(&g);
}

#[test]
fn sparse_engine_torque_is_the_sum_of_phase_shifted_cylinders() {
    // Without friction, cylinder i of an engine with evenly spread throws contributes what the
    // single-cylinder engine needs at the crank angle shifted by its throw, 2πi/N (the crankshaft's
    // centre of mass is on its axis and the speed is constant, so the shaft itself adds nothing).
    // The 16-cylinder engine takes the sparse path, each single cylinder the dense one.
    let n = 16;
    let big = inline_engine(n, 0.0);
    let r_big = report(&big);
    let one = inline_engine(1, 0.0);
    let mech = one.mechanism().unwrap();
    let tribo::scenario::Drive::Constant { start, step, .. } = &big.scenario.drive else {
        unreachable!()
    };
    for k in [0usize, 5, 11] {
        let theta = start.value + step.value * k as f64;
        let mut sum = 0.0;
        for i in 0..n {
            let mut s = one.scenario.clone();
            let tribo::scenario::Drive::Constant { start, steps, .. } = &mut s.drive else {
                unreachable!()
            };
            start.value = theta + std::f64::consts::TAU * i as f64 / n as f64;
            *steps = 1;
            let scene = tribo::scene::Scene::new(mech.clone(), &s, tribo::scene::ModelChoice::Auto)
                .unwrap();
            sum += Analysis::new(&scene)
                .run(&Options::default())
                .unwrap()
                .steps[0]
                .drive_efforts
                .0[0]
                .1;
        }
        let got = r_big.steps[k].drive_efforts.0[0].1;
        assert!(
            (got - sum).abs() < 1e-9 * 5000.0 * 0.0762 * n as f64,
            "sample {k}: {got} vs {sum}"
        );
    }
}

/// A warm start on the wrong side of a kink of a friction law (a load near zero) can hold Newton's
/// line search without progress; with 2400 friction terms some sample always has one. The
/// iteration gives such a start up at once and restarts from the frictionless solution (before,
/// these samples spent 50 iterations first): no sample of the 600-loop chain takes more than 4.
#[test]
fn large_chain_warm_start_does_not_stall() {
    let g = four_bar_chain(600, 0.1);
    let r = report(&g);
    let worst = r.steps.iter().map(|s| s.iterations).max().unwrap();
    assert!(worst <= 4, "a sample took {worst} iterations");
    assert!(r.summary.total_iterations > 0, "friction iterates");
}
