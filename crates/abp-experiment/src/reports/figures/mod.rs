//! SVG figures (plotters, SVG back end only): line panels, heat maps, trajectories.

mod heatmap;
mod panel;

pub use heatmap::{HeatMap, draw_heatmaps};
pub use panel::{Panel, Series, draw_panels};

use plotters::style::RGBColor;

/// Colour of a steering configuration as in paper 000 Fig. 6: passive red, weakly
/// active grey (darker as `theta_loc` falls), fully active black, noise green
/// (darker as `sigma` grows), information gain blue.
pub fn steering_colour(policy: &str, theta_loc: f64, sigma: f64) -> RGBColor {
    match policy {
        "passive" => RGBColor(214, 39, 40),
        "active" => RGBColor(0, 0, 0),
        "active-noise" => {
            let t = (sigma / 4.0).clamp(0.0, 1.0);
            RGBColor(
                (120.0 * (1.0 - t)) as u8,
                (210.0 - 110.0 * t) as u8,
                (120.0 * (1.0 - t)) as u8,
            )
        }
        "info-gain" => RGBColor(31, 119, 180),
        _ => {
            let g = (60.0 + 150.0 * theta_loc.clamp(0.0, 1.0)) as u8;
            RGBColor(g, g, g)
        }
    }
}
