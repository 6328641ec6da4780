//! Heat maps over a 2-D location grid (paper 000 Fig. 5 acuity maps).

use std::path::Path;

use plotters::prelude::*;

use crate::{ExperimentError, Result};

/// A value per cell of an `nx x ny` grid, `values[ix * ny + iy]`.
#[derive(Debug, Clone)]
pub struct HeatMap {
    /// Panel title.
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// Cell centres along x (physical).
    pub xs: Vec<f64>,
    /// Cell centres along y (physical).
    pub ys: Vec<f64>,
    /// Cell values, x-major.
    pub values: Vec<f64>,
}

fn shade(t: f64) -> RGBColor {
    // Light = small error, dark = large error (as in Fig. 5).
    let t = t.clamp(0.0, 1.0);
    RGBColor(
        (255.0 * (1.0 - 0.85 * t)) as u8,
        (250.0 * (1.0 - 0.9 * t)) as u8,
        (230.0 * (1.0 - 0.6 * t)) as u8,
    )
}

/// Draws heat maps side by side into the SVG file `path`.
pub fn draw_heatmaps(path: &Path, maps: &[HeatMap], panel_px: (u32, u32)) -> Result<()> {
    let err = |e: String| ExperimentError::Plot {
        path: path.to_path_buf(),
        reason: e,
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (panel_px.0 * maps.len() as u32, panel_px.1))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        for (area, map) in root.split_evenly((1, maps.len())).iter().zip(maps) {
            let dx = if map.xs.len() > 1 {
                map.xs[1] - map.xs[0]
            } else {
                1.0
            };
            let dy = if map.ys.len() > 1 {
                map.ys[1] - map.ys[0]
            } else {
                1.0
            };
            let x0 = map.xs.first().copied().unwrap_or(0.0) - dx / 2.0;
            let x1 = map.xs.last().copied().unwrap_or(0.0) + dx / 2.0;
            let y0 = map.ys.first().copied().unwrap_or(0.0) - dy / 2.0;
            let y1 = map.ys.last().copied().unwrap_or(0.0) + dy / 2.0;
            let hi = map
                .values
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max)
                .max(1e-12);
            let title = format!("{} (0 to {:.2})", map.title, hi);
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(34)
                .y_label_area_size(44)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(&map.x_label)
                .y_desc(&map.y_label)
                .draw()
                .map_err(|e| err(e.to_string()))?;
            let ny = map.ys.len();
            chart
                .draw_series(map.values.iter().enumerate().map(|(k, &v)| {
                    let (ix, iy) = (k / ny, k % ny);
                    let (cx, cy) = (map.xs[ix], map.ys[iy]);
                    Rectangle::new(
                        [
                            (cx - dx / 2.0, cy - dy / 2.0),
                            (cx + dx / 2.0, cy + dy / 2.0),
                        ],
                        shade(v / hi).filled(),
                    )
                }))
                .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    crate::output::write_atomic(path, svg.as_bytes())
}
