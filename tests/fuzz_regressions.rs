//! Crashes found by the fuzz targets in `fuzz/` (see fuzz/README.md), one test per bug, named after
//! it, with the input inline. A test is ignored while its bug is open; un-ignore it with the fix.

use assert_cmd::Command;
use std::path::Path;

fn slider_crank() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/slider_crank.urdf")
        .to_string_lossy()
        .into_owned()
}

/// `tribo ARGS` in `dir`: exit code (None: killed by a signal, e.g. an abort) and stderr.
fn tribo(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let out = Command::cargo_bin("tribo")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Found by `parse_scenario` (artifact crash-dc623362ab2597b30f15043dcba058a443eb790f, shrunk):
/// a constant drive with a huge `steps` count passes the reader (it is a positive integer), and
/// `Schedule::new` (src/scene/drive.rs:115) then collects every sample up front, asking for
/// 58 PB: "memory allocation of 58133333333333280 bytes failed" and an abort (SIGABRT, exit code
/// 134) in `tribo analyse`, `tribo analyse --steps N` and `tribo check --scenario`. Expected: a
/// bad-input error (exit code 2) at `drive.steps` (or at the flag), naming a limit; any count
/// whose samples do not fit in memory is refused before allocating them.
#[test]
fn huge_steps_count_is_refused_not_aborted() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = r#"{
  "drive": {"joint": "crank_joint", "speed": "2000rpm", "step": "5deg", "steps": 726666666666666}
}
"#;
    std::fs::write(dir.path().join("huge.json"), scenario).unwrap();
    let sc = slider_crank();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/slider_crank.json")
        .to_string_lossy()
        .into_owned();
    for (args, prefix) in [
        (
            vec![
                "analyse",
                &sc,
                "--scenario",
                "huge.json",
                "--format",
                "json",
            ],
            "huge.json:2:",
        ),
        (
            vec!["check", &sc, "--scenario", "huge.json"],
            "huge.json:2:",
        ),
        (
            vec![
                "analyse",
                &sc,
                "--scenario",
                &shipped,
                "--steps",
                "726666666666666",
                "--format",
                "json",
            ],
            "error: ",
        ),
    ] {
        let (code, stderr) = tribo(dir.path(), &args);
        assert_eq!(
            code,
            Some(2),
            "tribo {args:?}: expected a bad-input error, got {code:?}:\n{}",
            stderr.lines().take(3).collect::<Vec<_>>().join("\n")
        );
        assert!(stderr.starts_with(prefix), "tribo {args:?}: {stderr}");
        assert!(stderr.contains("steps"), "tribo {args:?}: {stderr}");
    }
}
