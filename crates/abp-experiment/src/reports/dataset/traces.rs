//! Dense line figures for the sweep plots: many lines without point markers, vertical
//! tick lines, rows of panels of different heights, and min/max decimation so a
//! panel of many thousand taps stays a small SVG.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{ExperimentError, Result};

/// One line of a trace panel.
#[derive(Debug, Clone)]
pub(super) struct Line {
    /// Legend label.
    pub(super) label: String,
    /// Colour.
    pub(super) colour: RGBColor,
    /// Points, in increasing `x`.
    pub(super) points: Vec<(f64, f64)>,
}

/// One panel of lines.
#[derive(Debug, Clone)]
pub(super) struct TracePanel {
    /// Title.
    pub(super) title: String,
    /// Abscissa label.
    pub(super) x_label: String,
    /// Ordinate label.
    pub(super) y_label: String,
    /// The lines.
    pub(super) lines: Vec<Line>,
    /// Abscissae of vertical tick lines.
    pub(super) ticks: Vec<f64>,
    /// Whether to draw the legend.
    pub(super) legend: bool,
}

/// Most legend entries drawn; more channels than this get no legend.
pub(super) const MAX_LEGEND: usize = 16;

/// The colour of channel `k` of `n`: the Tableau 10 palette for up to 10 channels,
/// evenly spaced hues beyond.
pub(super) fn channel_colour(k: usize, n: usize) -> RGBColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    if n <= TAB10.len() {
        let (r, g, b) = TAB10[k % TAB10.len()];
        return RGBColor(r, g, b);
    }
    let (r, g, b) = HSLColor(k as f64 / n as f64 * 0.9, 0.7, 0.45)
        .to_rgba()
        .rgb();
    RGBColor(r, g, b)
}

/// Keeps at most about `2 * buckets` points of `points` (sorted by `x`): the first and
/// last point and, per bucket of consecutive points, its minimum and maximum in order,
/// so the drawn envelope is the same as that of every point.
pub(super) fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    if buckets == 0 || points.len() <= 2 * buckets {
        return points.to_vec();
    }
    let size = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for chunk in points.chunks(size) {
        let lo = chunk
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
            .map_or(0, |(j, _)| j);
        let hi = chunk
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
            .map_or(0, |(j, _)| j);
        let (a, b) = (lo.min(hi), lo.max(hi));
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    if out.last() != points.last() {
        out.extend(points.last());
    }
    if out.first() != points.first() {
        out.insert(0, points[0]);
    }
    out
}

/// The largest magnitude an axis shows: values near `f64::MAX` would make
/// `hi - lo` infinite, and the tick search then never ends (issue 15).
const AXIS_LIMIT: f64 = f64::MAX / 8.0;

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let (lo, hi) = (
        lo.clamp(-AXIS_LIMIT, AXIS_LIMIT),
        hi.clamp(-AXIS_LIMIT, AXIS_LIMIT),
    );
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo - 0.04 * (hi - lo), hi + 0.04 * (hi - lo))
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &TracePanel,
) -> std::result::Result<(), String> {
    let (x0, x1) = range(
        panel
            .lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.0)),
    );
    let (y0, y1) = range(
        panel
            .lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.1)),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .draw()
        .map_err(|e| e.to_string())?;
    let tick_style = BLACK.mix(0.3).stroke_width(1);
    chart
        .draw_series(
            panel
                .ticks
                .iter()
                .map(|&x| PathElement::new(vec![(x, y0), (x, y1)], tick_style)),
        )
        .map_err(|e| e.to_string())?;
    let buckets = area.dim_in_pixel().0 as usize;
    for line in &panel.lines {
        let series = chart
            .draw_series(LineSeries::new(
                decimate(&line.points, buckets),
                line.colour.stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
        if panel.legend {
            let c = line.colour;
            series.label(line.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 14, y)], c.stroke_width(2))
            });
        }
    }
    if panel.legend && !panel.lines.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 10))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Draws rows of panels into the SVG file `path` (atomically): each row is
/// `(height_px, panels)`, its panels side by side over `width_px`.
pub(super) fn draw_rows(path: &Path, rows: &[(u32, Vec<TracePanel>)], width_px: u32) -> Result<()> {
    let err = |reason: String| ExperimentError::Plot {
        path: path.to_path_buf(),
        reason,
    };
    let height: u32 = rows.iter().map(|r| r.0).sum();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width_px, height.max(1))).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let mut rest = root.clone();
        for (h, panels) in rows {
            let (row, below) = rest.split_vertically(*h);
            for (area, panel) in row
                .split_evenly((1, panels.len().max(1)))
                .iter()
                .zip(panels)
            {
                draw_panel(area, panel).map_err(err)?;
            }
            rest = below;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    crate::output::write_atomic(path, svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_envelope_and_the_ends() {
        let points: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64, ((i * 7919) % 1000) as f64))
            .collect();
        let d = decimate(&points, 100);
        assert!(d.len() <= 202, "{}", d.len());
        assert_eq!(d.first(), points.first());
        assert_eq!(d.last(), points.last());
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        let max = |p: &[(f64, f64)]| p.iter().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max);
        let min = |p: &[(f64, f64)]| p.iter().map(|q| q.1).fold(f64::INFINITY, f64::min);
        assert_eq!(max(&d), max(&points));
        assert_eq!(min(&d), min(&points));
        let short = &points[..150];
        assert_eq!(decimate(short, 100), short.to_vec());
    }

    #[test]
    fn channel_colours_are_distinct() {
        for n in [1, 4, 10, 12, 40] {
            let cs: Vec<RGBColor> = (0..n).map(|k| channel_colour(k, n)).collect();
            for i in 0..n {
                for j in 0..i {
                    assert_ne!(cs[i], cs[j], "n={n} {i} {j}");
                }
            }
        }
    }

    #[test]
    fn rows_draw_and_an_unwritable_path_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let line = Line {
            label: "ch 0".into(),
            colour: channel_colour(0, 1),
            points: vec![(0.0, 1.0), (1.0, 2.0)],
        };
        let panel = TracePanel {
            title: "A".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            lines: vec![line],
            ticks: vec![0.5],
            legend: true,
        };
        let path = dir.path().join("f.svg");
        draw_rows(
            &path,
            &[
                (200, vec![panel.clone()]),
                (150, vec![panel.clone(), panel.clone()]),
            ],
            600,
        )
        .unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("ch 0"), "{svg}");
        let bad = path.join("g.svg");
        let err = draw_rows(&bad, &[(200, vec![panel])], 600).unwrap_err();
        assert!(err.to_string().contains("f.svg"), "{err}");
    }
}
