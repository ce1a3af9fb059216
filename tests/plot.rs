//! `tribo analyse --plot FILE.svg`: the SVG is parsed back (roxmltree) and its series are checked
//! against the JSON report of the same run: one polyline per series with one point per sample, x
//! increasing with the abscissa, y an affine, decreasing image of the value (SVG y grows
//! downwards), the extremes at the right sample; axis labels with units and a legend.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};
use tribo::report::plot::{render_svg, Panel, Series, COLORS};

fn robot(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(name)
}

/// Runs `tribo analyse ... --format json --output report.json --plot plot.svg` and returns the
/// report and the SVG text. Standard error must stay empty (no progress bar off a terminal).
fn analyse(dir: &Path, args: &[&str]) -> (Value, String) {
    let report = dir.join("report.json");
    let plot = dir.join("plot.svg");
    let out = Command::cargo_bin("tribo")
        .unwrap()
        .arg("analyse")
        .args(args)
        .arg("--format")
        .arg("json")
        .arg("--output")
        .arg(&report)
        .arg("--plot")
        .arg(&plot)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.is_empty(),
        "nothing on stderr off a terminal: {stderr:?}"
    );
    assert!(out.stdout.is_empty());
    let report: Value = serde_json::from_str(&std::fs::read_to_string(report).unwrap()).unwrap();
    (report, std::fs::read_to_string(plot).unwrap())
}

/// A polyline's stroke colour and points.
struct Line {
    stroke: String,
    points: Vec<(f64, f64)>,
}

fn lines(svg: &str) -> Vec<Line> {
    let doc = roxmltree::Document::parse(svg).expect("the plot is well-formed XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| Line {
            stroke: n.attribute("stroke").unwrap_or("").to_ascii_lowercase(),
            points: n
                .attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect(),
        })
        .collect()
}

fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

fn hex(k: usize) -> String {
    let c = COLORS[k % COLORS.len()];
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// The pixels follow the data: x strictly increasing with the abscissa, y = a + b·value with
/// b < 0 to within the rounding of the coordinates, and the largest value at the topmost point.
/// Returns the map (a, b), which the other series of the same panel must share.
fn follows(line: &Line, xs: &[f64], values: &[f64], what: &str) -> (f64, f64) {
    assert_eq!(
        line.points.len(),
        values.len(),
        "{what}: one point a sample"
    );
    for w in line.points.windows(2).zip(xs.windows(2)) {
        assert!(w.1[1] > w.1[0]);
        assert!(w.0[1].0 >= w.0[0].0, "{what}: x follows the abscissa");
    }
    assert!(
        line.points.last().unwrap().0 - line.points[0].0 > 300.0,
        "{what}: the series spans the panel"
    );
    // Least squares y_px = a + b·v.
    let n = values.len() as f64;
    let (mv, my) = (
        values.iter().sum::<f64>() / n,
        line.points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let (mut svy, mut svv) = (0.0, 0.0);
    for (v, p) in values.iter().zip(&line.points) {
        svy += (v - mv) * (p.1 - my);
        svv += (v - mv) * (v - mv);
    }
    let b = svy / svv;
    assert!(b < 0.0, "{what}: larger values are drawn higher");
    let a = my - b * mv;
    let span = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - values.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        -b * span > 100.0,
        "{what}: the series fills the panel's height"
    );
    same_map(line, values, (a, b), what);
    (a, b)
}

/// The series is drawn with the map `(a, b)` (to within a pixel), its peak topmost.
fn same_map(line: &Line, values: &[f64], (a, b): (f64, f64), what: &str) {
    assert_eq!(
        line.points.len(),
        values.len(),
        "{what}: one point a sample"
    );
    for (k, (v, p)) in values.iter().zip(&line.points).enumerate() {
        let r = p.1 - (a + b * v);
        assert!(r.abs() <= 1.0, "{what}: sample {k} is {r} px off the line");
    }
    let top = line
        .points
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let kmax = (0..values.len())
        .max_by(|&i, &j| values[i].total_cmp(&values[j]))
        .unwrap();
    assert!(
        line.points[kmax].1 <= top + 1.0,
        "{what}: the peak (sample {kmax}) is the topmost point"
    );
}

fn numbers(report: &Value, f: impl Fn(&Value) -> f64) -> Vec<f64> {
    report["steps"].as_array().unwrap().iter().map(f).collect()
}

#[test]
fn slider_crank_plot_has_the_three_panels_and_follows_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = robot("slider_crank.urdf");
    let scenario = robot("slider_crank.json");
    let (report, svg) = analyse(
        dir.path(),
        &[
            urdf.to_str().unwrap(),
            "--scenario",
            scenario.to_str().unwrap(),
        ],
    );
    let n = report["steps"].as_array().unwrap().len();
    assert_eq!(n, 72);
    let series: Vec<Line> = lines(&svg)
        .into_iter()
        .filter(|l| l.points.len() == n)
        .collect();
    let joints = ["crank_joint", "crank_pin", "slider", "piston_pin"];
    // Drive effort and frictionless effort; |F| of the four joints; friction power of the four.
    assert_eq!(series.len(), 2 + 4 + 4);
    let colours: Vec<&str> = series.iter().map(|l| l.stroke.as_str()).collect();
    let expected: Vec<String> = [0, 1, 0, 1, 2, 3, 0, 1, 2, 3].map(hex).to_vec();
    assert_eq!(colours, expected);
    let angle = numbers(&report, |s| {
        s["drive_positions"]["crank_joint"]
            .as_f64()
            .unwrap()
            .to_degrees()
    });
    let effort = numbers(&report, |s| {
        s["drive_efforts"]["crank_joint"].as_f64().unwrap()
    });
    let frictionless = numbers(&report, |s| {
        s["frictionless_drive_efforts"]["crank_joint"]
            .as_f64()
            .unwrap()
    });
    let map = follows(&series[0], &angle, &effort, "drive effort");
    // Both effort series share the panel's scale.
    assert_ne!(effort, frictionless);
    same_map(&series[1], &frictionless, map, "frictionless effort");
    let force = |j: &str| {
        numbers(&report, |s| {
            let f = &s["joints"][j]["force"];
            (0..3)
                .map(|i| f[i].as_f64().unwrap().powi(2))
                .sum::<f64>()
                .sqrt()
        })
    };
    let power = |j: &str| {
        numbers(&report, |s| {
            let r = &s["joints"][j];
            -r["friction"].as_f64().unwrap() * r["relative_velocity"].as_f64().unwrap()
        })
    };
    // The main bearing carries the largest force and loss: its series fills its panel.
    let force_map = follows(&series[2], &angle, &force(joints[0]), "|F| crank_joint");
    let power_map = follows(&series[6], &angle, &power(joints[0]), "power crank_joint");
    for (k, j) in joints.iter().enumerate() {
        same_map(&series[2 + k], &force(j), force_map, &format!("|F| {j}"));
        same_map(
            &series[6 + k],
            &power(j),
            power_map,
            &format!("friction power {j}"),
        );
    }
    // All three panels share the abscissa: the first and last points line up.
    for l in &series[1..] {
        assert_eq!(l.points[0].0, series[0].points[0].0);
        assert_eq!(l.points[n - 1].0, series[0].points[n - 1].0);
    }
    let t = texts(&svg);
    for label in [
        "crank_joint angle [deg]",
        "drive effort [N·m]",
        "|F| [N]",
        "power loss [W]",
        "crank_joint (with friction)",
        "crank_joint (frictionless)",
    ] {
        assert!(t.iter().any(|x| x == label), "missing text `{label}`");
    }
    for j in joints {
        // In the legends of the force and power panels.
        assert_eq!(
            t.iter().filter(|x| *x == j).count(),
            2,
            "legend entries of {j}"
        );
    }
    // Legend sample lines: two-point polylines in the series' colours.
    let legend: Vec<Line> = lines(&svg)
        .into_iter()
        .filter(|l| l.points.len() == 2 && l.stroke != "#000000")
        .collect();
    assert_eq!(legend.len(), 10);
}

#[test]
fn a_trajectory_is_plotted_against_time() {
    let dir = tempfile::tempdir().unwrap();
    // The crank accelerating: positions only, differentiated by tribo.
    let mut csv = String::from("time,crank_joint\n");
    let times: Vec<f64> = (0..40).map(|k| 0.002 * k as f64).collect();
    for t in &times {
        csv.push_str(&format!("{t},{}\n", 60.0 * t + 4000.0 * t * t));
    }
    std::fs::write(dir.path().join("t.csv"), csv).unwrap();
    std::fs::write(
        dir.path().join("s.json"),
        r#"{"schema": "tribo.scenario/1", "gravity": [0, -9.81, 0], "trajectory": {"csv": "t.csv"}}"#,
    )
    .unwrap();
    let urdf = robot("slider_crank.urdf");
    let s = dir.path().join("s.json");
    let (report, svg) = analyse(
        dir.path(),
        &[urdf.to_str().unwrap(), "--scenario", s.to_str().unwrap()],
    );
    let time = numbers(&report, |s| s["time"].as_f64().unwrap());
    let effort = numbers(&report, |s| {
        s["drive_efforts"]["crank_joint"].as_f64().unwrap()
    });
    let series: Vec<Line> = lines(&svg)
        .into_iter()
        .filter(|l| l.points.len() == 40)
        .collect();
    assert_eq!(series.len(), 10);
    follows(&series[0], &time, &effort, "drive effort against time");
    // x is proportional to time.
    let (x0, x1) = (series[0].points[0].0, series[0].points[39].0);
    let mid = series[0].points[20].0;
    let expect = x0 + (x1 - x0) * time[20] / time[39];
    assert!((mid - expect).abs() <= 1.0);
    assert!(texts(&svg).iter().any(|t| t == "time [s]"));
}

#[test]
fn render_svg_maps_each_series_into_its_panel() {
    let xs: Vec<f64> = (0..=20).map(|i| i as f64 * 0.5).collect();
    let panels = vec![
        Panel {
            title: "up".into(),
            x_label: "x [s]".into(),
            y_label: "y [m]".into(),
            series: vec![Series {
                label: "line".into(),
                points: xs.iter().map(|&x| (x, 2.0 * x)).collect(),
            }],
        },
        Panel {
            title: "two".into(),
            x_label: "x [s]".into(),
            y_label: "y [N]".into(),
            series: vec![
                Series {
                    label: "sine".into(),
                    points: xs.iter().map(|&x| (x, x.sin())).collect(),
                },
                Series {
                    label: "flat".into(),
                    points: xs.iter().map(|&x| (x, 0.0 * x)).collect(),
                },
            ],
        },
    ];
    let svg = render_svg(&panels, 800).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let root = doc.root_element();
    assert_eq!(root.attribute("width"), Some("800"));
    assert_eq!(
        root.attribute("height"),
        Some((2 * tribo::report::plot::PANEL_HEIGHT).to_string().as_str())
    );
    let series: Vec<Line> = lines(&svg)
        .into_iter()
        .filter(|l| l.points.len() == 21)
        .collect();
    assert_eq!(series.len(), 3);
    follows(
        &series[0],
        &xs,
        &xs.iter().map(|x| 2.0 * x).collect::<Vec<_>>(),
        "line",
    );
    let map = follows(
        &series[1],
        &xs,
        &xs.iter().map(|x| x.sin()).collect::<Vec<_>>(),
        "sine",
    );
    same_map(&series[2], &[0.0; 21], map, "flat");
    // The second panel lies below the first; the flat line is horizontal.
    let top_of = |l: &Line| l.points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert!(top_of(&series[1]) > series[0].points.iter().map(|p| p.1).fold(0.0, f64::max));
    assert!(series[2]
        .points
        .iter()
        .all(|p| p.1 == series[2].points[0].1));
    let t = texts(&svg);
    for s in [
        "up", "two", "x [s]", "y [m]", "y [N]", "line", "sine", "flat",
    ] {
        assert!(t.iter().any(|x| x == s), "missing `{s}`");
    }
}
