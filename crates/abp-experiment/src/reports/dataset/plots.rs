//! The figures of the dataset report: the Fig. 3-like sweep, the Fig. 4-like
//! per-identity tap overview (paper 000 Sec. IV) and the single-contact accuracy
//! per location (line panels for one axis, heat maps over the first two axes).

use std::path::Path;

use abp_core::{ClassSpace, ContactSet};
use plotters::style::RGBColor;

use super::accuracy::{Accuracy, Tally, chance_axis_error};
use super::sweep::{changes, examples, identity_taps, slowest_axis, sweep_taps};
use super::traces::{Line, MAX_LEGEND, TracePanel, channel_colour, draw_rows};
use super::{TapSummary, pretty};
use crate::Result;
use crate::reports::figures::{HeatMap, Panel, Series, draw_heatmaps, draw_panels};

/// Width of the trace figures, in pixels.
const WIDTH_PX: u32 = 1200;

/// Panel letter `A`, `B`, ... (then `27`, `28`, ...).
fn letter(i: usize) -> String {
    if i < 26 {
        char::from(b'A' + i as u8).to_string()
    } else {
        (i + 1).to_string()
    }
}

fn identity_name(space: &ClassSpace, id: usize) -> String {
    format!("{} {}", space.identity().name, space.identity().labels[id])
}

/// Per-tap summaries of a split, with what is needed to draw them.
pub(super) struct Summaries<'a> {
    /// The class space.
    pub(super) space: &'a ClassSpace,
    /// The split drawn (training taps).
    pub(super) set: &'a ContactSet,
    /// `[tap * channels + channel]`.
    pub(super) values: Vec<f64>,
    /// How they were computed.
    pub(super) summary: TapSummary,
    /// Sampling rate of the time series.
    pub(super) sample_rate_hz: f64,
}

impl Summaries<'_> {
    fn lines(&self, xs: &[(f64, usize)]) -> Vec<Line> {
        let c = self.set.channels();
        (0..c)
            .map(|k| Line {
                label: format!("ch {k}"),
                colour: channel_colour(k, c),
                points: xs
                    .iter()
                    .map(|&(x, t)| (x, self.values[t * c + k]))
                    .collect(),
            })
            .collect()
    }

    fn y_label(&self) -> String {
        format!("{} value per tap", self.summary)
    }
}

/// Draws the Fig. 3-like figure of identity `id` into `path`; `false` (nothing drawn)
/// without location axes.
pub(super) fn sweep_figure(path: &Path, s: &Summaries<'_>, id: usize) -> Result<bool> {
    let (space, set) = (s.space, s.set);
    let grid = space.location();
    let taps = sweep_taps(space, set, id);
    if taps.is_empty() {
        return Ok(false);
    }
    let axis = &grid.axes()[0];
    // Taps of one class are spread evenly over the class interval, in recording order.
    let class = |t: usize| grid.coord(space.loc_of(set.class(t)), 0);
    let mut xs = Vec::with_capacity(taps.len());
    let mut start = 0;
    while start < taps.len() {
        let c = class(taps[start]);
        let end = start + taps[start..].iter().take_while(|&&t| class(t) == c).count();
        let n = end - start;
        xs.extend(
            taps[start..end]
                .iter()
                .enumerate()
                .map(|(j, &t)| (axis.value(c) + axis.step * j as f64 / n as f64, t)),
        );
        start = end;
    }
    let fixed: Vec<String> = grid.axes()[1..]
        .iter()
        .map(|a| format!("{} = {} {}", a.name, pretty(a.value(0)), a.unit))
        .collect();
    let at = if fixed.is_empty() {
        String::new()
    } else {
        format!(" at {}", fixed.join(", "))
    };
    let channels = set.channels();
    let sweep = TracePanel {
        title: format!(
            "A  {}: sweep along {}{at} ({} training taps)",
            identity_name(space, id),
            axis.name,
            taps.len()
        ),
        x_label: format!(
            "{} ({}); taps spread evenly within each class",
            axis.name, axis.unit
        ),
        y_label: s.y_label(),
        lines: s.lines(&xs),
        ticks: Vec::new(),
        legend: channels <= MAX_LEGEND,
    };
    let singles: Vec<TracePanel> = examples(taps.len())
        .into_iter()
        .enumerate()
        .map(|(j, pos)| {
            let t = taps[pos];
            let contact = set.contact(t);
            let lines = (0..channels)
                .map(|k| Line {
                    label: format!("ch {k}"),
                    colour: channel_colour(k, channels),
                    points: (0..set.samples())
                        .map(|m| (m as f64 / s.sample_rate_hz, contact.at(m, k)))
                        .collect(),
                })
                .collect();
            TracePanel {
                title: format!(
                    "{}  training tap {t}, {} = {} {}",
                    letter(j + 1),
                    axis.name,
                    pretty(axis.value(class(t))),
                    axis.unit
                ),
                x_label: "time (s)".into(),
                y_label: "value".into(),
                lines,
                ticks: Vec::new(),
                legend: false,
            }
        })
        .collect();
    draw_rows(path, &[(360, vec![sweep]), (260, singles)], WIDTH_PX)?;
    Ok(true)
}

/// Draws the Fig. 4-like figure (one panel per identity, all its training taps in
/// recording order) into `path`. Returns the axis whose changes are marked, if any.
pub(super) fn taps_figure(path: &Path, s: &Summaries<'_>) -> Result<Option<usize>> {
    let (space, set) = (s.space, s.set);
    let groups: Vec<Vec<usize>> = (0..space.n_id())
        .map(|i| identity_taps(space, set, i))
        .collect();
    let axis = slowest_axis(space, set, &groups);
    let tick_note = match axis {
        Some(a) => format!("; ticks: {} changes", space.location().axes()[a].name),
        None => String::new(),
    };
    let height = if groups.len() <= 6 { 220 } else { 160 };
    let rows: Vec<(u32, Vec<TracePanel>)> = groups
        .iter()
        .enumerate()
        .map(|(i, taps)| {
            let xs: Vec<(f64, usize)> = taps
                .iter()
                .enumerate()
                .map(|(j, &t)| (j as f64, t))
                .collect();
            let ticks = axis.map_or_else(Vec::new, |a| {
                changes(space, set, taps, a)
                    .into_iter()
                    .map(|j| j as f64 - 0.5)
                    .collect()
            });
            let panel = TracePanel {
                title: format!(
                    "{}  {} ({} training taps)",
                    letter(i),
                    identity_name(space, i),
                    taps.len()
                ),
                x_label: format!("tap (recording order){tick_note}"),
                y_label: s.y_label(),
                lines: s.lines(&xs),
                ticks,
                legend: false,
            };
            (height, vec![panel])
        })
        .collect();
    draw_rows(path, &rows, WIDTH_PX)?;
    Ok(axis)
}

/// Tallies summed over every axis but the first two: `result[c0 * n1 + c1]`.
pub(super) fn first_two_axes(space: &ClassSpace, per_location: &[Tally]) -> Vec<Tally> {
    let grid = space.location();
    let axes = grid.axes();
    let (n0, n1) = (axes[0].classes, axes[1].classes);
    let mut out = vec![Tally::new(axes.len()); n0 * n1];
    for (l, t) in per_location.iter().enumerate() {
        out[grid.coord(l, 0) * n1 + grid.coord(l, 1)].merge(t);
    }
    out
}

const BLUE: RGBColor = RGBColor(31, 119, 180);
const GREY: RGBColor = RGBColor(150, 150, 150);

fn series(label: &str, colour: RGBColor, points: Vec<(f64, f64, f64)>) -> Series {
    Series {
        label: label.into(),
        colour,
        points,
        width: 2,
        alpha: 1.0,
    }
}

/// Draws the accuracy per location into `path`: line panels for one location axis,
/// heat maps over the first two axes for more; `false` (nothing drawn) without axes.
pub(super) fn accuracy_figure(path: &Path, space: &ClassSpace, acc: &Accuracy) -> Result<bool> {
    let grid = space.location();
    let axes = grid.axes();
    let identity = space.identity();
    match axes.len() {
        0 => Ok(false),
        1 => {
            let axis = &axes[0];
            let at = |f: &dyn Fn(&Tally) -> Option<f64>| -> Vec<(f64, f64, f64)> {
                acc.per_location
                    .iter()
                    .enumerate()
                    .filter_map(|(c, t)| f(t).map(|v| (axis.value(c), v, 0.0)))
                    .collect()
            };
            let x_label = format!("{} ({})", axis.name, axis.unit);
            let chance_id: Vec<(f64, f64, f64)> = (0..axis.classes)
                .map(|c| (axis.value(c), acc.chance.identity_accuracy, 0.0))
                .collect();
            let chance_mae = (0..axis.classes)
                .map(|c| {
                    (
                        axis.value(c),
                        chance_axis_error(c, axis.classes, axis.step),
                        0.0,
                    )
                })
                .collect();
            let mut panels = vec![
                Panel {
                    title: "A  identity accuracy".into(),
                    x_label: x_label.clone(),
                    y_label: "fraction correct".into(),
                    series: vec![
                        series("single contact", BLUE, at(&Tally::identity_accuracy)),
                        series("chance", GREY, chance_id),
                    ],
                    legend: true,
                },
                Panel {
                    title: format!("B  {} error", axis.name),
                    x_label: x_label.clone(),
                    y_label: format!("mean |error| ({})", axis.unit),
                    series: vec![
                        series("single contact", BLUE, at(&|t: &Tally| t.location_mae(0))),
                        series("chance", GREY, chance_mae),
                    ],
                    legend: true,
                },
            ];
            if identity.has_values() {
                let unit = identity.unit.clone().unwrap_or_default();
                let chance: Vec<(f64, f64, f64)> = (0..axis.classes)
                    .map(|c| (axis.value(c), acc.chance.identity_error, 0.0))
                    .collect();
                panels.push(Panel {
                    title: format!("C  {} error", identity.name),
                    x_label,
                    y_label: format!("mean |error| ({unit})"),
                    series: vec![
                        series("single contact", BLUE, at(&Tally::identity_error)),
                        series("chance (mean)", GREY, chance),
                    ],
                    legend: true,
                });
            }
            let cols = panels.len();
            draw_panels(path, &panels, 1, cols, (420, 300))?;
            Ok(true)
        }
        _ => {
            let cells = first_two_axes(space, &acc.per_location);
            let (a0, a1) = (&axes[0], &axes[1]);
            let xs: Vec<f64> = (0..a0.classes).map(|c| a0.value(c)).collect();
            let ys: Vec<f64> = (0..a1.classes).map(|c| a1.value(c)).collect();
            let map = |title: String, f: &dyn Fn(&Tally) -> Option<f64>| HeatMap {
                title,
                x_label: format!("{} ({})", a0.name, a0.unit),
                y_label: format!("{} ({})", a1.name, a1.unit),
                xs: xs.clone(),
                ys: ys.clone(),
                values: cells.iter().map(|t| f(t).unwrap_or(f64::NAN)).collect(),
            };
            let mut maps = vec![map("identity error rate".into(), &|t: &Tally| {
                t.identity_accuracy().map(|a| 1.0 - a)
            })];
            for (a, axis) in axes.iter().enumerate().take(2) {
                maps.push(map(
                    format!("{} MAE ({})", axis.name, axis.unit),
                    &|t: &Tally| t.location_mae(a),
                ));
            }
            draw_heatmaps(path, &maps, (420, 320))?;
            Ok(true)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn letters_run_a_to_z_then_numbers() {
        assert_eq!(letter(0), "A");
        assert_eq!(letter(25), "Z");
        assert_eq!(letter(26), "27");
    }
}
