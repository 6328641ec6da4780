//! Figures of the SOLID sweep: Fig. 5 acuity maps, Fig. 6 A-G, Fig. 7 trajectories (paper 000).

use abp_core::ClassSpace;

use crate::Result;
use crate::experiments::solid::config::ResolvedSolidSweep;
use crate::montecarlo::SteeringResult;
use crate::output::OutputDir;
use crate::reports::figures::{
    HeatMap, Panel, Series, draw_heatmaps, draw_panels, steering_colour,
};
use crate::steering::Steering;

/// A statistic of a result at a threshold index: `(mean, standard error)`.
type Measure = Box<dyn Fn(&SteeringResult, usize) -> (f64, f64)>;

fn nearest(list: &[f64], target: f64) -> usize {
    (0..list.len())
        .min_by(|&a, &b| {
            (list[a] - target)
                .abs()
                .total_cmp(&(list[b] - target).abs())
        })
        .unwrap_or(0)
}

fn series_label(s: &Steering) -> String {
    match s.policy_name() {
        "passive" => "passive".into(),
        "active" => "active".into(),
        "active-noise" => format!("active, sigma={}", s.sigma()),
        "info-gain" => "information gain".into(),
        _ => format!("theta_loc={}", s.theta_loc()),
    }
}

fn line(r: &SteeringResult, x: impl Fn(usize) -> f64, y: impl Fn(usize) -> (f64, f64)) -> Series {
    let s = &r.steering;
    let strong = matches!(s.policy_name(), "passive" | "active" | "info-gain");
    Series {
        label: series_label(s),
        colour: steering_colour(s.policy_name(), s.theta_loc(), s.sigma()),
        points: (0..r.theta_id.len())
            .map(|j| {
                let (m, e) = y(j);
                (x(j), m, e)
            })
            .collect(),
        width: if strong { 2 } else { 1 },
        alpha: 1.0,
    }
}

/// Draws every figure; returns `(file name, caption)` pairs for the report.
pub(super) fn draw_all(
    out: &OutputDir,
    space: &ClassSpace,
    config: &ResolvedSolidSweep,
    results: &[SteeringResult],
) -> Result<Vec<(String, String)>> {
    let mut figures = Vec::new();
    let grid = space.location();
    let id_unit = space
        .identity()
        .unit
        .clone()
        .filter(|_| space.identity().has_values())
        .unwrap_or_else(|| "rate".into());
    // Fig. 6: errors and decision time against theta_id (A-D) and against mean decision time (E-G).
    let mut measures: Vec<(String, Measure)> = Vec::new();
    for (a, axis) in grid.axes().iter().enumerate() {
        measures.push((
            format!("{} error ({})", axis.name, axis.unit),
            Box::new(move |r: &SteeringResult, j: usize| {
                (r.overall[j].err_loc[a].mean(), r.overall[j].err_loc[a].se())
            }),
        ));
    }
    measures.push((
        format!("identity error ({id_unit})"),
        Box::new(|r: &SteeringResult, j: usize| {
            (r.overall[j].err_id.mean(), r.overall[j].err_id.se())
        }),
    ));
    let taps = |r: &SteeringResult, j: usize| (r.overall[j].taps.mean(), r.overall[j].taps.se());
    let letters = ["A", "B", "C", "D", "E", "F", "G", "H", "I", "J"];
    let mut panels = Vec::new();
    let mut k = 0;
    for (name, f) in &measures {
        panels.push(Panel {
            title: format!("{}  {name} vs theta_id", letters[k]),
            x_label: "theta_id".into(),
            y_label: name.clone(),
            series: results
                .iter()
                .map(|r| line(r, |j| r.theta_id[j], |j| f(r, j)))
                .collect(),
            legend: k == 0,
        });
        k += 1;
    }
    panels.push(Panel {
        title: format!("{}  decision time vs theta_id", letters[k]),
        x_label: "theta_id".into(),
        y_label: "mean contacts".into(),
        series: results
            .iter()
            .map(|r| line(r, |j| r.theta_id[j], |j| taps(r, j)))
            .collect(),
        legend: false,
    });
    k += 1;
    for (name, f) in &measures {
        panels.push(Panel {
            title: format!("{}  {name} vs decision time", letters[k]),
            x_label: "mean contacts".into(),
            y_label: name.clone(),
            series: results
                .iter()
                .map(|r| line(r, |j| r.overall[j].taps.mean(), |j| f(r, j)))
                .collect(),
            legend: false,
        });
        k += 1;
    }
    let cols = 4;
    let rows = panels.len().div_ceil(cols);
    draw_panels(&out.file("fig6.svg"), &panels, rows, cols, (420, 320))?;
    figures.push(("fig6.svg".into(), "Fig. 6: acuity and decision time against theta_id (A-D) and against mean decision time (E-G); passive red, weakly active grey (darker = lower theta_loc), active black, active with noise green (darker = larger sigma).".into()));

    // Fig. 5: per-location acuity maps of passive perception at theta_id = 0.5.
    if let Some(passive) = results
        .iter()
        .find(|r| r.steering.policy_name() == "passive")
    {
        let j = nearest(&passive.theta_id, 0.5);
        let theta = passive.theta_id[j];
        let per = &passive.per_location[j];
        if grid.n_axes() == 2 {
            let (ax, ay) = (&grid.axes()[0], &grid.axes()[1]);
            let xs: Vec<f64> = (0..ax.classes)
                .map(|c| ax.value(c) + 0.5 * ax.step)
                .collect();
            let ys: Vec<f64> = (0..ay.classes)
                .map(|c| ay.value(c) + 0.5 * ay.step)
                .collect();
            let label_x = format!("{} ({})", ax.name, ax.unit);
            let label_y = format!("{} ({})", ay.name, ay.unit);
            let mut maps = Vec::new();
            for (a, axis) in grid.axes().iter().enumerate() {
                maps.push(HeatMap {
                    title: format!("{} error ({})", axis.name, axis.unit),
                    x_label: label_x.clone(),
                    y_label: label_y.clone(),
                    xs: xs.clone(),
                    ys: ys.clone(),
                    values: per.iter().map(|s| s.err_loc[a].mean()).collect(),
                });
            }
            maps.push(HeatMap {
                title: format!("identity error ({id_unit})"),
                x_label: label_x,
                y_label: label_y,
                xs,
                ys,
                values: per.iter().map(|s| s.err_id.mean()).collect(),
            });
            draw_heatmaps(&out.file("fig5.svg"), &maps, (420, 300))?;
        } else if grid.n_axes() == 1 {
            let axis = &grid.axes()[0];
            let xs: Vec<f64> = (0..axis.classes)
                .map(|c| axis.value(c) + 0.5 * axis.step)
                .collect();
            let mk = |title: &str, v: Vec<(f64, f64)>| Panel {
                title: title.into(),
                x_label: format!("{} ({})", axis.name, axis.unit),
                y_label: title.into(),
                series: vec![Series {
                    label: String::new(),
                    colour: steering_colour("passive", 1.0, 0.0),
                    points: xs.iter().zip(v).map(|(&x, (m, e))| (x, m, e)).collect(),
                    width: 2,
                    alpha: 1.0,
                }],
                legend: false,
            };
            let panels = vec![
                mk(
                    "location error",
                    per.iter()
                        .map(|s| (s.err_loc[0].mean(), s.err_loc[0].se()))
                        .collect(),
                ),
                mk(
                    "identity error",
                    per.iter()
                        .map(|s| (s.err_id.mean(), s.err_id.se()))
                        .collect(),
                ),
            ];
            draw_panels(&out.file("fig5.svg"), &panels, 1, 2, (420, 300))?;
        }
        if grid.n_axes() > 0 {
            figures.push(("fig5.svg".into(), format!("Fig. 5: passive perception acuity per initial location, theta_id = {theta}; light = small error.")));
        }
    }

    // Fig. 7: trajectories of passive, active and active-with-noise perception.
    if grid.n_axes() > 0 {
        let picks: Vec<&SteeringResult> = ["passive", "active"]
            .iter()
            .filter_map(|p| results.iter().find(|r| r.steering.policy_name() == *p))
            .chain(
                results
                    .iter()
                    .find(|r| r.steering.policy_name() == "active-noise"),
            )
            .collect();
        let display = nearest(&config.theta_id, 0.9);
        let mut panels = Vec::new();
        for (a, axis) in grid.axes().iter().enumerate() {
            for r in &picks {
                let series = r
                    .trajectories
                    .iter()
                    .map(|t| {
                        let stop = t
                            .max_identity
                            .iter()
                            .position(|&m| m > config.theta_id[display])
                            .map_or(t.true_location.len(), |p| p + 1);
                        Series {
                            label: String::new(),
                            colour: steering_colour(
                                r.steering.policy_name(),
                                r.steering.theta_loc(),
                                r.steering.sigma(),
                            ),
                            alpha: 0.3,
                            points: t.true_location[..stop]
                                .iter()
                                .enumerate()
                                .map(|(c, &l)| {
                                    (
                                        (c + 1) as f64,
                                        axis.value(grid.coord(l, a)) + 0.5 * axis.step,
                                        0.0,
                                    )
                                })
                                .collect(),
                            width: 1,
                        }
                    })
                    .collect();
                panels.push(Panel {
                    title: format!("{} {}", series_label(&r.steering), axis.name),
                    x_label: "contact".into(),
                    y_label: format!("{} ({})", axis.name, axis.unit),
                    series,
                    legend: false,
                });
            }
        }
        let cols = picks.len().max(1);
        draw_panels(
            &out.file("fig7.svg"),
            &panels,
            grid.n_axes(),
            cols,
            (420, 300),
        )?;
        figures.push(("fig7.svg".into(), format!("Fig. 7: true sensor location against contact for {} trajectories per policy, up to the decision at theta_id = {}.", config.trajectories, config.theta_id[display])));
    }
    Ok(figures)
}
