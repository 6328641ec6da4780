//! Line panels: several series of (x, y, +/- error) on shared axes, drawn as one SVG grid.

use std::path::Path;

use plotters::prelude::*;

use crate::{ExperimentError, Result};

/// One line of a panel, with an optional symmetric error band.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label (empty for no legend entry).
    pub label: String,
    /// Line colour.
    pub colour: RGBColor,
    /// Points `(x, y, error)`; the band is `y +/- error`.
    pub points: Vec<(f64, f64, f64)>,
    /// Stroke width in pixels.
    pub width: u32,
    /// Line opacity in `[0, 1]`.
    pub alpha: f64,
}

/// One panel of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Panel title, e.g. `"A  horizontal error"`.
    pub title: String,
    /// Abscissa label.
    pub x_label: String,
    /// Ordinate label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Whether to draw the legend.
    pub legend: bool,
}

/// The largest magnitude an axis shows: beyond it, `hi - lo` and the padding
/// could overflow to infinity (and the tick search would never end).
const AXIS_LIMIT: f64 = f64::MAX / 8.0;

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let (lo, hi) = (
        lo.clamp(-AXIS_LIMIT, AXIS_LIMIT),
        hi.clamp(-AXIS_LIMIT, AXIS_LIMIT),
    );
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

fn plot_err(path: &Path) -> impl Fn(String) -> ExperimentError + '_ {
    move |reason| ExperimentError::Plot {
        path: path.to_path_buf(),
        reason,
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> std::result::Result<(), String> {
    let xs = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0));
    let (x0, x1) = range(xs);
    let ys = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2]));
    let (y0, y1) = range(ys);
    let y0 = if y0 > 0.0 && y0 < 0.25 * y1 { 0.0 } else { y0 };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| e.to_string())?;
    for s in &panel.series {
        let band: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| (p.0, p.1 + p.2))
            .chain(s.points.iter().rev().map(|p| (p.0, p.1 - p.2)))
            .collect();
        if s.points.iter().any(|p| p.2 > 0.0) {
            chart
                .draw_series(std::iter::once(Polygon::new(band, s.colour.mix(0.18))))
                .map_err(|e| e.to_string())?;
        }
        let style = ShapeStyle {
            color: s.colour.mix(s.alpha),
            filled: false,
            stroke_width: s.width,
        };
        let line = chart
            .draw_series(LineSeries::new(s.points.iter().map(|p| (p.0, p.1)), style))
            .map_err(|e| e.to_string())?;
        if !s.label.is_empty() {
            let c = s.colour;
            line.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
            });
        }
        chart
            .draw_series(
                s.points
                    .iter()
                    .filter(|_| s.alpha >= 1.0)
                    .map(|p| Circle::new((p.0, p.1), 2, s.colour.filled())),
            )
            .map_err(|e| e.to_string())?;
    }
    if panel.legend {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 11))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Draws `panels` on a `rows x cols` grid into the SVG file `path` (atomically).
pub fn draw_panels(
    path: &Path,
    panels: &[Panel],
    rows: usize,
    cols: usize,
    panel_px: (u32, u32),
) -> Result<()> {
    let size = (panel_px.0 * cols as u32, panel_px.1 * rows as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| plot_err(path)(e.to_string()))?;
        let areas = root.split_evenly((rows, cols));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel).map_err(plot_err(path))?;
        }
        root.present().map_err(|e| plot_err(path)(e.to_string()))?;
    }
    crate::output::write_atomic(path, svg.as_bytes())
}
