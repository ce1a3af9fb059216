//! A URDF that `parse_urdf` accepts, driven at constant speed at its first revolute, continuous or
//! prismatic joint (gravity along −y, 2 samples), must give a scene or an input error, and the
//! scene an analysis or a `NoSolution` (exit code 3) with a message; no panic, no NaN in a report.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tribo::analysis::{Analysis, Options};
use tribo::model::JointKind;
use tribo::scenario::{Drive, Named, Scenario};
use tribo::scene::{ModelChoice, Scene};
use tribo::units::{Dim, Quantity};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(mech) = tribo::urdf::parse_urdf(&text, Path::new("fuzz.urdf")) else {
        return;
    };
    // Large models make slow units, not bugs.
    if mech.joints.len() > 24 {
        return;
    }
    let Some(joint) = mech.joints.iter().find(|j| {
        !j.is_loop
            && matches!(
                j.kind,
                JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
            )
    }) else {
        return;
    };
    let prismatic = joint.kind == JointKind::Prismatic;
    let (speed, step) = if prismatic {
        ((0.1, Dim::LinearSpeed), (1e-3, Dim::Length))
    } else {
        ((10.0, Dim::AngularSpeed), (0.05, Dim::Angle))
    };
    let scenario = Scenario {
        gravity: nalgebra::Vector3::new(0.0, -9.80665, 0.0),
        drive: Drive::Constant {
            joint: Named {
                name: joint.name.clone(),
                pos: None,
            },
            speed: Quantity {
                value: speed.0,
                dim: Some(speed.1),
            },
            start: Quantity::si(0.0),
            step: Quantity {
                value: step.0,
                dim: Some(step.1),
            },
            steps: 2,
            pos: None,
            value_pos: Default::default(),
        },
        loads: Vec::new(),
        source: None,
    };
    let scene = match Scene::new(mech, &scenario, ModelChoice::Auto) {
        Ok(s) => s,
        Err(e) => {
            assert_eq!(e.exit_code(), 2, "{e}");
            return;
        }
    };
    match Analysis::new(&scene).run(&Options::default()) {
        Ok(report) => {
            let json = report.to_json().to_string();
            assert!(!json.contains("null"), "a NaN or infinity in the report");
        }
        Err(e) => {
            assert!(matches!(e.exit_code(), 2 | 3), "{e}");
            let _ = e.to_string();
        }
    }
});
