//! Figures of the RL sweep: paper 001 Fig. 4 (trajectories, decision-time
//! distribution), Fig. 5 (brute-force map), Fig. 6 (one learning run), Fig. 7
//! (risk sweep), and the cumulative-regret comparison of the learners.

use abp_core::ClassSpace;
use plotters::style::RGBColor;

use crate::Result;
use crate::experiments::rl::RlResults;
use crate::experiments::rl::aggregate::{BlockStats, block_stats, learner_labels, sd};
use crate::experiments::rl::config::ResolvedRlSweep;
use crate::experiments::rl::learning::regret_checkpoints;
use crate::output::OutputDir;
use crate::reports::figures::{Panel, Series, draw_panels};

const RED: RGBColor = RGBColor(214, 39, 40);
const BLACK: RGBColor = RGBColor(0, 0, 0);
const GREY: RGBColor = RGBColor(140, 140, 140);
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(230, 120, 0),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(31, 119, 180),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn series(label: &str, colour: RGBColor, width: u32, points: Vec<(f64, f64, f64)>) -> Series {
    Series {
        label: label.into(),
        colour,
        points,
        width,
        alpha: 1.0,
    }
}

/// A faint line (no markers).
fn faint(colour: RGBColor, alpha: f64, points: Vec<(f64, f64, f64)>) -> Series {
    Series {
        label: String::new(),
        colour,
        points,
        width: 1,
        alpha,
    }
}

fn hline(label: &str, x0: f64, x1: f64, y: f64) -> Series {
    faint(RED, 0.99, vec![(x0, y, 0.0), (x1, y, 0.0)]).with_label(label)
}

trait WithLabel {
    fn with_label(self, label: &str) -> Self;
}

impl WithLabel for Series {
    fn with_label(mut self, label: &str) -> Self {
        self.label = label.into();
        self.width = 2;
        self
    }
}

fn panel(title: &str, x: &str, y: &str, series: Vec<Series>, legend: bool) -> Panel {
    Panel {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series,
        legend,
    }
}

/// Trailing moving average over `window` values (shorter at the start).
fn smooth(values: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    let mut out = Vec::with_capacity(values.len());
    let mut sum = 0.0;
    for (i, &v) in values.iter().enumerate() {
        sum += v;
        if i >= w {
            sum -= values[i - w];
        }
        out.push(sum / (i + 1).min(w) as f64);
    }
    out
}

/// Grey shade of threshold index `d` of `n`: light for low thresholds, dark for high (Fig. 5).
fn shade(d: usize, n: usize) -> RGBColor {
    let t = if n > 1 {
        d as f64 / (n - 1) as f64
    } else {
        1.0
    };
    let g = (210.0 * (1.0 - t)) as u8;
    RGBColor(g, g, g)
}

/// Draws every figure; returns `(file name, caption)` pairs for the report.
pub(super) fn draw_all(
    out: &OutputDir,
    space: &ClassSpace,
    config: &ResolvedRlSweep,
    results: &RlResults,
) -> Result<Vec<(String, String)>> {
    let mut figures = Vec::new();
    let axis = &space.location().axes()[0];
    let unit = &axis.unit;
    let id_unit = space
        .identity()
        .unit
        .clone()
        .filter(|_| space.identity().has_values())
        .unwrap_or_else(|| "rate".into());
    let map = &results.brute_force.map;
    let arms = &map.arms;
    let x_fix_label = format!("fixation point x_fix ({unit})");

    // Fig. 4.
    let fixed = &results.brute_force.fixed;
    let longest = fixed
        .trajectories
        .iter()
        .map(Vec::len)
        .max()
        .unwrap_or(1)
        .max(2) as f64;
    // The fixation point first, so the trajectories are drawn over it.
    let mut traj = vec![hline("x_fix", 1.0, longest, fixed.fixation)];
    traj.extend(fixed.trajectories.iter().map(|t| {
        faint(
            BLACK,
            0.35,
            t.iter()
                .enumerate()
                .map(|(c, &l)| ((c + 1) as f64, axis.value(l), 0.0))
                .collect(),
        )
    }));
    let total: u64 = fixed.histogram.iter().sum();
    let mut steps = Vec::new();
    for (t, &n) in fixed.histogram.iter().enumerate() {
        let f = n as f64 / total.max(1) as f64;
        steps.push((t as f64 - 0.5, f, 0.0));
        steps.push((t as f64 + 0.5, f, 0.0));
    }
    let (mean, skew) = fixed.moments();
    draw_panels(
        &out.file("fig4.svg"),
        &[
            panel(
                &format!("A  trajectories, theta_id = {}", fixed.theta_id),
                "contact",
                &format!("sensor location ({unit})"),
                traj,
                false,
            ),
            panel(
                &format!("B  decision times (mean {mean:.2}, skew {skew:.2})"),
                "decision time (contacts)",
                "fraction of episodes",
                vec![faint(BLACK, 0.99, steps)],
                false,
            ),
        ],
        1,
        2,
        (480, 340),
    )?;
    figures.push((
        "fig4.svg".into(),
        format!(
            "Fig. 4: active perception with fixation point {} {unit} and threshold {}: (A) true sensor location of {} trajectories up to the decision; (B) distribution of decision times over {} episodes.",
            fixed.fixation,
            fixed.theta_id,
            fixed.trajectories.len(),
            total
        ),
    ));

    // Fig. 5.
    let n_theta = arms.theta_id().len();
    let n_fix = arms.fixation().len();
    let line = |d: usize, f: &dyn Fn(usize) -> (f64, f64)| {
        series(
            &format!("theta_id = {}", arms.theta_id()[d]),
            shade(d, n_theta),
            2,
            (0..n_fix)
                .map(|x| {
                    let (m, e) = f(d * n_fix + x);
                    (arms.fixation()[x], m, e)
                })
                .collect(),
        )
    };
    let err: Vec<Series> = (0..n_theta)
        .map(|d| {
            line(d, &|a| {
                (map.cells[a].err_id.mean(), map.cells[a].err_id.se())
            })
        })
        .collect();
    let taps: Vec<Series> = (0..n_theta)
        .map(|d| line(d, &|a| (map.cells[a].taps.mean(), map.cells[a].taps.se())))
        .collect();
    draw_panels(
        &out.file("fig5.svg"),
        &[
            panel(
                "A  identity error",
                &x_fix_label,
                &format!("mean identity error ({id_unit})"),
                err,
                true,
            ),
            panel(
                "B  decision time",
                &x_fix_label,
                "mean decision time (contacts)",
                taps,
                false,
            ),
        ],
        1,
        2,
        (560, 400),
    )?;
    figures.push((
        "fig5.svg".into(),
        format!(
            "Fig. 5: brute-force map, {} episodes per arm: mean identity error (A) and decision time (B) against fixation point, one line per threshold (darker = higher theta_id), bands ± SE.",
            map.episodes
        ),
    ));

    // Fig. 6.
    let lr = &results.learning_run;
    let tr = &lr.trace;
    let w = config.learning_run.smooth;
    let opt = map.optimum(lr.ratio);
    let n = tr.arms.len() as f64;
    let smoothed = |values: Vec<f64>| -> Vec<(f64, f64, f64)> {
        smooth(&values, w)
            .into_iter()
            .enumerate()
            .map(|(t, v)| ((t + 1) as f64, v, 0.0))
            .collect()
    };
    let learnt = |label: &str, values: Vec<f64>, target: f64| {
        vec![
            hline("brute-force optimum", 1.0, n.max(2.0), target),
            faint(BLACK, 0.99, smoothed(values)).with_label(label),
        ]
    };
    let fig6 = [
        (
            "A  identity error",
            format!("error ({id_unit})"),
            learnt("learnt", tr.err_id.clone(), opt.err_id),
        ),
        (
            "B  decision time",
            "contacts".into(),
            learnt(
                "learnt",
                tr.taps.iter().map(|&t| f64::from(t)).collect(),
                opt.taps,
            ),
        ),
        (
            "C  reward",
            "reward".into(),
            learnt("learnt", tr.reward.clone(), opt.reward),
        ),
        (
            "D  threshold",
            "theta_id".into(),
            learnt(
                "learnt",
                tr.arms.iter().map(|&a| arms.theta_of(a)).collect(),
                opt.theta_id,
            ),
        ),
        (
            "E  fixation point",
            format!("x_fix ({unit})"),
            learnt(
                "learnt",
                tr.arms.iter().map(|&a| arms.fixation_of(a)).collect(),
                opt.fixation,
            ),
        ),
    ];
    let panels: Vec<Panel> = fig6
        .into_iter()
        .enumerate()
        .map(|(i, (t, y, s))| panel(t, "trial", &y, s, i == 0))
        .collect();
    draw_panels(&out.file("fig6.svg"), &panels, 2, 3, (640, 320))?;
    figures.push((
        "fig6.svg".into(),
        format!(
            "Fig. 6: one learning run ({}, alpha/beta = {}, {} trials), every quantity smoothed over {w} trials (black); brute-force optimum in red.",
            lr.learner.name(),
            lr.ratio,
            tr.arms.len()
        ),
    ));

    // Fig. 7.
    let stats: Vec<(f64, BlockStats)> = results
        .risk_sweep
        .iter()
        .map(|b| (b.ratio, block_stats(b, map)))
        .collect();
    let optima: Vec<_> = stats.iter().map(|(r, _)| map.optimum(*r)).collect();
    let along = |f: &dyn Fn(&BlockStats) -> (f64, f64)| -> Vec<(f64, f64, f64)> {
        stats
            .iter()
            .map(|(r, s)| {
                let (m, e) = f(s);
                (*r, m, e)
            })
            .collect()
    };
    let opt_line = |f: &dyn Fn(&crate::experiments::rl::Optimum) -> f64| {
        series(
            "brute-force optimum",
            RED,
            2,
            optima.iter().map(|o| (o.ratio, f(o), 0.0)).collect(),
        )
    };
    let window = config.final_window;
    let learnt_label = format!("last {window} trials (mean ± SD)");
    let mut fig7 = vec![
        panel(
            "A  final identity error",
            "alpha/beta",
            &format!("error ({id_unit})"),
            vec![
                series(
                    &learnt_label,
                    BLACK,
                    2,
                    along(&|s| (s.err_id.mean(), sd(&s.err_id))),
                ),
                opt_line(&|o| o.err_id),
            ],
            true,
        ),
        panel(
            "B  final decision time",
            "alpha/beta",
            "contacts",
            vec![
                series(
                    &learnt_label,
                    BLACK,
                    2,
                    along(&|s| (s.taps.mean(), sd(&s.taps))),
                ),
                opt_line(&|o| o.taps),
            ],
            false,
        ),
        panel(
            "C  final reward",
            "alpha/beta",
            "reward",
            vec![
                series(
                    &learnt_label,
                    BLACK,
                    2,
                    along(&|s| (s.reward.mean(), sd(&s.reward))),
                ),
                opt_line(&|o| o.reward),
            ],
            false,
        ),
        panel(
            "D  threshold",
            "alpha/beta",
            "theta_id",
            vec![
                series(
                    &learnt_label,
                    BLACK,
                    2,
                    along(&|s| (s.theta_id.mean(), sd(&s.theta_id))),
                ),
                series(
                    "greedy arm at the end",
                    GREY,
                    1,
                    along(&|s| (s.greedy_theta_id.mean(), 0.0)),
                ),
                opt_line(&|o| o.theta_id),
            ],
            true,
        ),
        panel(
            "E  fixation point",
            "alpha/beta",
            &format!("x_fix ({unit})"),
            vec![
                series(
                    &learnt_label,
                    BLACK,
                    2,
                    along(&|s| (s.fixation.mean(), sd(&s.fixation))),
                ),
                series(
                    "greedy arm at the end",
                    GREY,
                    1,
                    along(&|s| (s.greedy_fixation.mean(), 0.0)),
                ),
                opt_line(&|o| o.fixation),
            ],
            false,
        ),
    ];
    // The optimum first, so the learnt lines are drawn over it.
    for p in &mut fig7 {
        p.series.rotate_right(1);
    }
    draw_panels(&out.file("fig7.svg"), &fig7, 2, 3, (440, 320))?;
    figures.push((
        "fig7.svg".into(),
        format!(
            "Fig. 7: risk sweep, {} values of alpha/beta, {} runs of {} trials each ({}): final error (A), decision time (B), reward (C), threshold (D) and fixation point (E) over the last {window} trials (black, band ± SD over runs; grey: the learner's greedy arm at the end), brute-force optimum in red.",
            stats.len(),
            config.risk_sweep.repeats,
            config.risk_sweep.trials,
            config.risk_sweep.learners[0].name()
        ),
    ));

    // Regret comparison.
    let cmp = &config.comparison;
    let labels = learner_labels(&cmp.learners);
    let checkpoints = regret_checkpoints(cmp.trials, cmp.regret_every);
    let n_r = cmp.ratios.len();
    let panels: Vec<Panel> = cmp
        .ratios
        .iter()
        .enumerate()
        .map(|(j, ratio)| {
            let lines = (0..cmp.learners.len())
                .map(|k| {
                    let st = block_stats(&results.comparison[k * n_r + j], map);
                    series(
                        &labels[k],
                        PALETTE[k % PALETTE.len()],
                        2,
                        checkpoints
                            .iter()
                            .zip(&st.regret)
                            .map(|(&t, m)| (t as f64, m.mean(), m.se()))
                            .collect(),
                    )
                })
                .collect();
            panel(
                &format!("alpha/beta = {ratio}"),
                "trial",
                "cumulative regret",
                lines,
                j == 0,
            )
        })
        .collect();
    draw_panels(&out.file("regret.svg"), &panels, 1, n_r.max(1), (640, 360))?;
    figures.push((
        "regret.svg".into(),
        format!(
            "Learner comparison: cumulative pseudo-regret against the brute-force arm means, mean ± SE over {} runs per learner.",
            cmp.repeats
        ),
    ));
    Ok(figures)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trailing_average_closed_form() {
        assert_eq!(smooth(&[1.0, 3.0, 5.0, 7.0], 2), vec![1.0, 2.0, 4.0, 6.0]);
        assert_eq!(smooth(&[2.0, 4.0], 10), vec![2.0, 3.0]);
    }
}
