//! `tribo::scenario::read::parse_scenario` must return `Ok` or an input error for any text, and a
//! scenario that reads must give a scene with the shipped slider-crank, or an input error: never a
//! panic, a hang or an abort. The scenario is read as if it were `seeds/parse_scenario/fuzz.json`,
//! so that the CSV files of the seeds (`slider_crank_pressure.csv`, …) are found next to it.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use tribo::model::Mechanism;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("seeds/parse_scenario")
}

fn slider_crank() -> &'static Mechanism {
    static MECH: OnceLock<Mechanism> = OnceLock::new();
    MECH.get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/slider_crank.urdf");
        tribo::urdf::read_urdf(&path).expect("the shipped slider-crank reads")
    })
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let scenario = match tribo::scenario::read::parse_scenario(&text, &dir().join("fuzz.json")) {
        Ok(s) => s,
        Err(e) => {
            assert_eq!(e.exit_code(), 2, "{e}");
            // The position indexer's safeguard: serde_json accepted the text, so must it.
            assert!(!e.to_string().ends_with(": malformed JSON"), "{e}");
            return;
        }
    };
    // The reader refuses more than `scenario::MAX_STEPS` samples (a huge count used to abort on
    // allocation: `tests/fuzz_regressions.rs`, `huge_steps_count_is_refused_not_aborted`); up to
    // that limit a large count only makes a slow unit, so the scene is not built for it.
    if let tribo::scenario::Drive::Constant { steps, .. } = &scenario.drive {
        if *steps > 100_000 {
            return;
        }
    }
    match tribo::scene::Scene::new(
        slider_crank().clone(),
        &scenario,
        tribo::scene::ModelChoice::Auto,
    ) {
        Ok(scene) => assert!(!scene.schedule.samples.is_empty()),
        Err(e) => {
            assert_eq!(e.exit_code(), 2, "{e}");
            let _ = e.to_string();
        }
    }
});
