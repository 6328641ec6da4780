//! Figures of the hand sweep: paper 002 Figs. 6 and 8 (error and contacts
//! against the threshold), Figs. 7 and 9 (confusion matrices at 0, 0.5 and
//! 0.999), and error against mean contacts (the policies at equal cost).

use std::path::Path;

use abp_core::Identity;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::experiments::hand::HandPolicy;
use crate::experiments::hand::HandResults;
use crate::experiments::hand::{HandBlock, HandEnvironmentKind, HandStats};
use crate::output::OutputDir;
use crate::reports::figures::{Panel, Series, draw_panels};
use crate::{ExperimentError, Result};

/// Thresholds of the confusion-matrix figures (paper 002 Figs. 7 and 9).
pub const CONFUSION_THETA: [f64; 3] = [0.0, 0.5, 0.999];

/// Index of the entry of `list` nearest `target` (`None` for an empty list).
pub(super) fn nearest(list: &[f64], target: f64) -> Option<usize> {
    (0..list.len()).min_by(|&a, &b| {
        (list[a] - target)
            .abs()
            .total_cmp(&(list[b] - target).abs())
    })
}

/// Colour of a policy, as paper 002 Fig. 6: passive (random) red, active
/// (intrinsic) green; information gain blue.
pub fn policy_colour(policy: HandPolicy) -> RGBColor {
    match policy {
        HandPolicy::Random => RGBColor(214, 39, 40),
        HandPolicy::Intrinsic => RGBColor(44, 160, 44),
        HandPolicy::InfoGain => RGBColor(31, 119, 180),
    }
}

fn series(b: &HandBlock, point: impl Fn(f64, &HandStats) -> (f64, f64, f64)) -> Series {
    Series {
        label: b.policy.label().into(),
        colour: policy_colour(b.policy),
        points: b
            .theta
            .iter()
            .zip(&b.stats)
            .map(|(&t, s)| point(t, s))
            .collect(),
        width: 2,
        alpha: 1.0,
    }
}

fn against_threshold(blocks: &[HandBlock], env: &str) -> Vec<Panel> {
    vec![
        Panel {
            title: format!("A  perception error ({env})"),
            x_label: "belief threshold".into(),
            y_label: "error (%)".into(),
            series: blocks
                .iter()
                .map(|b| series(b, |t, s| (t, 100.0 * s.error.mean(), 100.0 * s.error.se())))
                .collect(),
            legend: true,
        },
        Panel {
            title: format!("B  reaction time ({env})"),
            x_label: "belief threshold".into(),
            y_label: "contacts".into(),
            series: blocks
                .iter()
                .map(|b| series(b, |t, s| (t, s.contacts.mean(), s.contacts.se())))
                .collect(),
            legend: true,
        },
    ]
}

fn tradeoff(blocks: &[HandBlock], env: &str) -> Panel {
    Panel {
        title: format!("error against mean contacts ({env})"),
        x_label: "mean contacts".into(),
        y_label: "error (%)".into(),
        series: blocks
            .iter()
            .map(|b| {
                let mut s = series(b, |_, s| {
                    (
                        s.contacts.mean(),
                        100.0 * s.error.mean(),
                        100.0 * s.error.se(),
                    )
                });
                s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
                s
            })
            .collect(),
        legend: true,
    }
}

fn plot_err(path: &Path) -> impl Fn(String) -> ExperimentError + '_ {
    move |reason| ExperimentError::Plot {
        path: path.to_path_buf(),
        reason,
    }
}

/// Shade of a confusion cell holding fraction `v` of its row.
fn cell_colour(v: f64) -> RGBColor {
    let t = v.clamp(0.0, 1.0);
    RGBColor(
        (255.0 - 225.0 * t) as u8,
        (255.0 - 160.0 * t) as u8,
        (255.0 - 90.0 * t) as u8,
    )
}

fn draw_confusion<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    stats: &HandStats,
) -> std::result::Result<(), String> {
    let n = stats.n_objects();
    let hi = n as f64 + 0.5;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 14))
        .margin(6)
        .x_label_area_size(34)
        .y_label_area_size(34)
        .build_cartesian_2d(0.5..hi, 0.5..hi)
        .map_err(|e| e.to_string())?;
    // True object 1 on top, decided object 1 on the left (paper 002 Figs. 7, 9).
    let flip = move |v: f64| n as f64 + 1.0 - v;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(n)
        .y_labels(n)
        .x_label_formatter(&|v| format!("{:.0}", v))
        .y_label_formatter(&|v| format!("{:.0}", flip(*v)))
        .x_desc("decided object")
        .y_desc("true object")
        .draw()
        .map_err(|e| e.to_string())?;
    let mut cells = Vec::with_capacity(n * n);
    let mut labels = Vec::with_capacity(n * n);
    for truth in 0..n {
        for decided in 0..n {
            let v = stats.confusion_rate(truth, decided);
            let (x, y) = ((decided + 1) as f64, flip((truth + 1) as f64));
            cells.push(Rectangle::new(
                [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                cell_colour(v).filled(),
            ));
            let colour = if v > 0.55 { WHITE } else { BLACK };
            labels.push(Text::new(
                format!("{:.0}", 100.0 * v),
                (x, y),
                ("sans-serif", 11)
                    .into_font()
                    .color(&colour)
                    .pos(Pos::new(HPos::Center, VPos::Center)),
            ));
        }
    }
    chart.draw_series(cells).map_err(|e| e.to_string())?;
    chart.draw_series(labels).map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws confusion matrices (percent of each true object's trials), one row per
/// policy, one column per threshold of [`CONFUSION_THETA`] (nearest available).
pub(super) fn draw_confusions(path: &Path, blocks: &[HandBlock], env: &str) -> Result<()> {
    let cols = CONFUSION_THETA.len();
    let rows = blocks.len().max(1);
    let size = (300 * cols as u32, 300 * rows as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        let areas = root.split_evenly((rows, cols));
        for (r, b) in blocks.iter().enumerate() {
            for (c, &t) in CONFUSION_THETA.iter().enumerate() {
                let Some(j) = nearest(&b.theta, t) else {
                    continue;
                };
                let s = &b.stats[j];
                let title = format!(
                    "{} ({env}), theta {}: {:.1} %",
                    b.policy.name(),
                    b.theta[j],
                    100.0 * (1.0 - s.error.mean())
                );
                draw_confusion(&areas[r * cols + c], &title, s).map_err(plot_err(path))?;
            }
        }
        root.present().map_err(|e| plot_err(path)(e.to_string()))?;
    }
    crate::output::write_atomic(path, svg.as_bytes())
}

fn object_key(identity: &Identity) -> String {
    identity
        .labels
        .iter()
        .enumerate()
        .map(|(k, l)| format!("{}) {l}", k + 1))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Draws every figure; returns `(file name, caption)` pairs for the report.
pub(super) fn draw_all(
    out: &OutputDir,
    results: &HandResults,
    identity: &Identity,
) -> Result<Vec<(String, String)>> {
    let mut figures = Vec::new();
    let key = object_key(identity);
    for (env, blocks, line_fig, conf_fig, paper) in [
        (
            HandEnvironmentKind::Simulated,
            &results.simulated,
            "fig6.svg",
            "fig7.svg",
            "paper 002 Figs. 6-7, simulated environment (replay of the test split)",
        ),
        (
            HandEnvironmentKind::Live,
            &results.live,
            "fig8.svg",
            "fig9.svg",
            "paper 002 Figs. 8-9, closed loop on the live hand simulator (the paper's real environment)",
        ),
    ] {
        if blocks.is_empty() {
            continue;
        }
        let name = env.name();
        draw_panels(
            &out.file(line_fig),
            &against_threshold(blocks, name),
            1,
            2,
            (560, 400),
        )?;
        figures.push((
            line_fig.to_string(),
            format!(
                "{paper}: (A) mean error (misclassification) and (B) mean contacts against the belief threshold, +/- 1 SE"
            ),
        ));
        draw_confusions(&out.file(conf_fig), blocks, name)?;
        figures.push((
            conf_fig.to_string(),
            format!(
                "{paper}: confusion matrices (percent of each true object's trials) at thresholds 0, 0.5 and 0.999; objects {key}"
            ),
        ));
    }
    let panels: Vec<Panel> = [("simulated", &results.simulated), ("live", &results.live)]
        .iter()
        .filter(|(_, b)| !b.is_empty())
        .map(|(env, b)| tradeoff(b, env))
        .collect();
    if !panels.is_empty() {
        let n = panels.len();
        draw_panels(&out.file("tradeoff.svg"), &panels, 1, n, (560, 400))?;
        figures.push((
            "tradeoff.svg".into(),
            "Error against mean contacts (each point one threshold): the policies compared at equal cost".into(),
        ));
    }
    Ok(figures)
}
