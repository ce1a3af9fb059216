//! SVG plots (plotters' SVG backend): panels of line series stacked vertically.
//!
//! [`render_svg`] draws any list of [`Panel`]s (other commands may plot their own figures with it);
//! [`report_panels`] makes the three panels of `tribo analyse --plot`: the drive effort with the
//! frictionless effort overlaid, the reaction force magnitude per joint, and the friction power
//! loss per joint, all against the drive angle in degrees (a constant-speed revolute drive), the
//! drive position in metres (a prismatic one) or the time (a trajectory).
//!
//! Each series is one `<polyline>` with one point per sample, in the order of the panels and of
//! the series within a panel; the legend's sample lines are two-point polylines.
//!
//! ```
//! use tribo::report::plot::{render_svg, Panel, Series};
//! let panel = Panel {
//!     title: "a parabola".into(),
//!     x_label: "x [m]".into(),
//!     y_label: "y [m]".into(),
//!     series: vec![Series {
//!         label: "y = x²".into(),
//!         points: (0..=10).map(|i| (i as f64, (i * i) as f64)).collect(),
//!     }],
//! };
//! let svg = render_svg(&[panel], 800).unwrap();
//! assert!(svg.contains("<polyline") && svg.contains("y = x²"));
//! ```

use super::metrics::{force_magnitude, friction_power};
use super::Report;
use plotters::prelude::*;

/// One line: a label for the legend and its points (x, y).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend text.
    pub label: String,
    /// Points in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// One chart: a title, axis labels (with units) and its series.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The panel's title.
    pub title: String,
    /// The x axis label, with its unit.
    pub x_label: String,
    /// The y axis label, with its unit.
    pub y_label: String,
    /// The lines, drawn in order.
    pub series: Vec<Series>,
}

/// Height of one panel, px.
pub const PANEL_HEIGHT: u32 = 380;

/// Series colours, in order (the legend uses the same).
pub const COLORS: [RGBColor; 10] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x7f, 0x7f, 0x7f),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// The range to show for `values`: their span with 5 % margins (a unit span around a constant).
fn range(values: impl Iterator<Item = f64>, margin: bool) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    if margin {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        (lo, hi)
    }
}

/// A tick label: no trailing zeros, no more digits than the axis needs.
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if v.abs() >= 1e6 || v.abs() < 1e-3 {
        return format!("{v:.2e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Draws the panels one above the other, `width` px wide, into an SVG document.
pub fn render_svg(panels: &[Panel], width: u32) -> Result<String, String> {
    let mut svg = String::new();
    {
        let height = PANEL_HEIGHT * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel).map_err(|e| format!("cannot draw `{}`: {e}", panel.title))?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn draw_panel(
    area: &Area<'_>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<<SVGBackend<'static> as DrawingBackend>::ErrorType>> {
    let points = || panel.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = range(points().map(|p| p.0), false);
    let (y0, mut y1) = range(points().map(|p| p.1), true);
    // Headroom above the data for the legend (about 16 px a series in a plot ~280 px high).
    let legend = ((16 * panel.series.len() + 16) as f64 / 280.0).min(0.6);
    if !panel.series.is_empty() {
        y1 += (y1 - y0) * legend / (1.0 - legend);
    }
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    if panel.series.is_empty() {
        return Ok(());
    }
    for (k, s) in panel.series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(2),
            ))?
            .label(&s.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()?;
    Ok(())
}

/// What the plots of a report use as abscissa.
#[derive(Debug, Clone, PartialEq)]
pub enum Abscissa {
    /// The position of this revolute drive, shown in degrees.
    DriveAngle(String),
    /// The position of this prismatic drive, m.
    DrivePosition(String),
    /// The time, s (a trajectory drive).
    Time,
}

/// How to plot a report: the abscissa, and which joints are prismatic (efforts in N rather than
/// N·m).
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// What the x axis shows.
    pub abscissa: Abscissa,
    /// Names of the prismatic drives.
    pub prismatic: Vec<String>,
}

/// The three panels of `tribo analyse --plot`.
///
/// 1. drive effort against the abscissa, per drive, with friction and frictionless;
/// 2. reaction force magnitude per joint, N;
/// 3. friction power loss per joint, −friction·relative_velocity, W (joints with friction only).
pub fn report_panels(report: &Report, spec: &PlotSpec) -> Vec<Panel> {
    let steps = &report.steps;
    let (x_label, xs): (String, Vec<f64>) = match &spec.abscissa {
        Abscissa::DriveAngle(j) => (
            format!("{j} angle [deg]"),
            steps
                .iter()
                .map(|s| {
                    s.drive_positions
                        .get(j)
                        .copied()
                        .unwrap_or(0.0)
                        .to_degrees()
                })
                .collect(),
        ),
        Abscissa::DrivePosition(j) => (
            format!("{j} position [m]"),
            steps
                .iter()
                .map(|s| s.drive_positions.get(j).copied().unwrap_or(0.0))
                .collect(),
        ),
        Abscissa::Time => ("time [s]".into(), steps.iter().map(|s| s.time).collect()),
    };
    let drives: Vec<&str> = steps.first().map_or(vec![], |s| {
        s.drive_efforts.0.iter().map(|(n, _)| n.as_str()).collect()
    });
    let prismatic = |n: &str| spec.prismatic.iter().any(|p| p == n);
    let effort_unit = match (
        drives.iter().any(|d| prismatic(d)),
        drives.iter().any(|d| !prismatic(d)),
    ) {
        (true, false) => "N",
        (true, true) => "N·m or N",
        _ => "N·m",
    };
    let mut effort = Vec::new();
    for d in &drives {
        for (label, frictionless) in [("with friction", false), ("frictionless", true)] {
            effort.push(Series {
                label: format!("{d} ({label})"),
                points: xs
                    .iter()
                    .zip(steps)
                    .map(|(&x, s)| {
                        let e = if frictionless {
                            s.frictionless_drive_efforts.get(d)
                        } else {
                            s.drive_efforts.get(d)
                        };
                        (x, e.copied().unwrap_or(0.0))
                    })
                    .collect(),
            });
        }
    }
    let joints: Vec<&str> = steps.first().map_or(vec![], |s| {
        s.joints.0.iter().map(|(n, _)| n.as_str()).collect()
    });
    let per_joint = |f: &dyn Fn(&super::JointResult) -> f64, keep: &dyn Fn(&str) -> bool| {
        joints
            .iter()
            .filter(|j| keep(j))
            .map(|j| Series {
                label: j.to_string(),
                points: xs
                    .iter()
                    .zip(steps)
                    .map(|(&x, s)| (x, s.joints.get(j).map_or(0.0, f)))
                    .collect(),
            })
            .collect::<Vec<_>>()
    };
    let with_friction = |j: &str| {
        steps
            .iter()
            .any(|s| s.joints.get(j).is_some_and(|r| r.friction != 0.0))
    };
    vec![
        Panel {
            title: "Drive effort, with friction and frictionless".into(),
            x_label: x_label.clone(),
            y_label: format!("drive effort [{effort_unit}]"),
            series: effort,
        },
        Panel {
            title: "Reaction force magnitude per joint".into(),
            x_label: x_label.clone(),
            y_label: "|F| [N]".into(),
            series: per_joint(&force_magnitude, &|_| true),
        },
        Panel {
            title: "Friction power loss per joint (−friction × relative velocity)".into(),
            x_label,
            y_label: "power loss [W]".into(),
            series: per_joint(&friction_power, &with_friction),
        },
    ]
}

/// The SVG of `tribo analyse --plot`.
pub fn report_svg(report: &Report, spec: &PlotSpec) -> Result<String, String> {
    render_svg(&report_panels(report, spec), 960)
}
