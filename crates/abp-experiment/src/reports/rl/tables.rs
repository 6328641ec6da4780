//! CSV tables of the RL sweep and the summary tables of its report.
//!
//! Floats are written in Rust's shortest round-trip form, so the files are
//! byte-identical for identical results.

use crate::experiments::rl::RlResults;
use crate::experiments::rl::aggregate::{block_stats, learner_labels, near_optimum, sd};
use crate::experiments::rl::config::ResolvedRlSweep;
use crate::experiments::rl::learning::regret_checkpoints;
use crate::{ExperimentError, Result};

fn csv_err(file: &'static str) -> impl Fn(csv::Error) -> ExperimentError {
    move |e| ExperimentError::WriteFailed {
        path: file.into(),
        reason: e.to_string(),
    }
}

fn table(file: &'static str, header: &[&str], rows: Vec<Vec<String>>) -> Result<Vec<u8>> {
    let err = csv_err(file);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(&err)?;
    for r in rows {
        w.write_record(r).map_err(&err)?;
    }
    w.into_inner().map_err(|e| ExperimentError::WriteFailed {
        path: file.into(),
        reason: e.to_string(),
    })
}

fn s(v: impl ToString) -> String {
    v.to_string()
}

/// Every CSV file of the sweep as `(file name, bytes)`.
pub(super) fn all(
    config: &ResolvedRlSweep,
    results: &RlResults,
) -> Result<Vec<(&'static str, Vec<u8>)>> {
    let map = &results.brute_force.map;
    let arms = &map.arms;
    let mut files = Vec::new();

    // brute_force.csv (Fig. 5).
    let rows = (0..arms.len())
        .map(|a| {
            let c = &map.cells[a];
            let mut r = vec![
                s(arms.theta_of(a)),
                s(arms.fixation_of(a)),
                s(c.taps.mean()),
                s(c.taps.se()),
                s(c.err_id.mean()),
                s(c.err_id.se()),
                s(c.taps.n),
                s(c.capped),
            ];
            let loc = c.err_loc.first().copied().unwrap_or_default();
            r.extend([s(loc.mean()), s(loc.se())]);
            r
        })
        .collect();
    files.push((
        "brute_force.csv",
        table(
            "brute_force.csv",
            &[
                "theta_id",
                "fixation",
                "mean_taps",
                "se_taps",
                "mean_err_id",
                "se_err_id",
                "episodes",
                "capped",
                "mean_err_loc",
                "se_err_loc",
            ],
            rows,
        )?,
    ));

    // decision_times.csv (Fig. 4B).
    let fixed = &results.brute_force.fixed;
    let rows = fixed
        .histogram
        .iter()
        .enumerate()
        .map(|(t, &n)| vec![s(fixed.theta_id), s(fixed.fixation), s(t), s(n)])
        .collect();
    files.push((
        "decision_times.csv",
        table(
            "decision_times.csv",
            &["theta_id", "fixation", "contacts", "episodes"],
            rows,
        )?,
    ));

    // learning_run.csv (Fig. 6).
    let tr = &results.learning_run.trace;
    let rows = (0..tr.arms.len())
        .map(|t| {
            let a = tr.arms[t];
            vec![
                s(t + 1),
                s(a),
                s(arms.theta_of(a)),
                s(arms.fixation_of(a)),
                s(tr.taps[t]),
                s(tr.err_id[t]),
                s(tr.reward[t]),
            ]
        })
        .collect();
    files.push((
        "learning_run.csv",
        table(
            "learning_run.csv",
            &[
                "trial", "arm", "theta_id", "fixation", "taps", "err_id", "reward",
            ],
            rows,
        )?,
    ));

    // risk_sweep.csv (Fig. 7).
    let rows = results
        .risk_sweep
        .iter()
        .map(|b| {
            let st = block_stats(b, map);
            let o = map.optimum(b.ratio);
            let mut r = vec![s(b.ratio), s(st.reward.n)];
            for m in [
                &st.err_id,
                &st.taps,
                &st.reward,
                &st.theta_id,
                &st.fixation,
                &st.greedy_theta_id,
                &st.greedy_fixation,
            ] {
                r.extend([s(m.mean()), s(sd(m))]);
            }
            r.extend([
                s(o.arm),
                s(o.theta_id),
                s(o.fixation),
                s(o.taps),
                s(o.err_id),
                s(o.reward),
                s(near_optimum(st.reward.mean(), o.reward)),
            ]);
            r
        })
        .collect();
    files.push((
        "risk_sweep.csv",
        table(
            "risk_sweep.csv",
            &[
                "ratio",
                "repeats",
                "mean_err_id",
                "sd_err_id",
                "mean_taps",
                "sd_taps",
                "mean_reward",
                "sd_reward",
                "mean_theta_id",
                "sd_theta_id",
                "mean_fixation",
                "sd_fixation",
                "mean_greedy_theta_id",
                "sd_greedy_theta_id",
                "mean_greedy_fixation",
                "sd_greedy_fixation",
                "opt_arm",
                "opt_theta_id",
                "opt_fixation",
                "opt_taps",
                "opt_err_id",
                "opt_reward",
                "within_5pct",
            ],
            rows,
        )?,
    ));

    // learners.csv and regret.csv (comparison).
    let cmp = &config.comparison;
    let labels = learner_labels(&cmp.learners);
    let checkpoints = regret_checkpoints(cmp.trials, cmp.regret_every);
    let mut summary = Vec::new();
    let mut curves = Vec::new();
    for (i, b) in results.comparison.iter().enumerate() {
        let label = &labels[i / cmp.ratios.len()];
        let st = block_stats(b, map);
        let o = map.optimum(b.ratio);
        let fr = st.final_regret();
        summary.push(vec![
            label.clone(),
            s(b.ratio),
            s(st.reward.n),
            s(b.trials),
            s(fr.mean()),
            s(fr.se()),
            s(st.reward.mean()),
            s(st.reward.se()),
            s(o.reward),
            s(near_optimum(st.reward.mean(), o.reward)),
            s(st.greedy_reward.mean()),
            s(st.greedy_is_best),
        ]);
        for (t, m) in checkpoints.iter().zip(&st.regret) {
            curves.push(vec![
                label.clone(),
                s(b.ratio),
                s(t),
                s(m.mean()),
                s(m.se()),
            ]);
        }
    }
    files.push((
        "learners.csv",
        table(
            "learners.csv",
            &[
                "learner",
                "ratio",
                "repeats",
                "trials",
                "mean_regret",
                "se_regret",
                "mean_final_reward",
                "se_final_reward",
                "opt_reward",
                "within_5pct",
                "mean_greedy_arm_reward",
                "greedy_is_best",
            ],
            summary,
        )?,
    ));
    files.push((
        "regret.csv",
        table(
            "regret.csv",
            &["learner", "ratio", "trial", "mean_regret", "se_regret"],
            curves,
        )?,
    ));
    Ok(files)
}

/// The learner table of the report: one row per (learner, ratio).
pub(super) fn learner_summary(
    config: &ResolvedRlSweep,
    results: &RlResults,
) -> (Vec<String>, Vec<Vec<String>>) {
    let map = &results.brute_force.map;
    let cmp = &config.comparison;
    let labels = learner_labels(&cmp.learners);
    let header = [
        "learner",
        "alpha/beta",
        "cumulative regret (mean ± SE)",
        "final reward (mean ± SE)",
        "optimum reward",
        "within 5 %",
        "greedy arm = optimum",
    ]
    .map(String::from)
    .to_vec();
    let rows = results
        .comparison
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let st = block_stats(b, map);
            let o = map.optimum(b.ratio);
            let fr = st.final_regret();
            vec![
                labels[i / cmp.ratios.len()].clone(),
                s(b.ratio),
                format!("{:.0} ± {:.0}", fr.mean(), fr.se()),
                format!("{:.4} ± {:.4}", st.reward.mean(), st.reward.se()),
                format!("{:.4}", o.reward),
                if near_optimum(st.reward.mean(), o.reward) {
                    "yes".into()
                } else {
                    "no".into()
                },
                format!("{}/{}", st.greedy_is_best, st.reward.n),
            ]
        })
        .collect();
    (header, rows)
}

/// The risk table of the report: every `step`-th ratio.
pub(super) fn risk_summary(results: &RlResults, step: usize) -> (Vec<String>, Vec<Vec<String>>) {
    let map = &results.brute_force.map;
    let header = [
        "alpha/beta",
        "optimum (theta_id, x_fix)",
        "optimum T, e, reward",
        "learnt final theta_id, x_fix",
        "learnt final T, e, reward",
        "within 5 %",
    ]
    .map(String::from)
    .to_vec();
    let n = results.risk_sweep.len();
    let rows = results
        .risk_sweep
        .iter()
        .enumerate()
        .filter(|(j, _)| (j + 1) % step.max(1) == 0 || *j == 0 || *j + 1 == n)
        .map(|(_, b)| {
            let st = block_stats(b, map);
            let o = map.optimum(b.ratio);
            vec![
                format!("{:.3}", b.ratio),
                format!(
                    "({}, {}{})",
                    o.theta_id,
                    o.fixation,
                    if o.fixation_irrelevant {
                        ", any x_fix"
                    } else {
                        ""
                    }
                ),
                format!("{:.2}, {:.3}, {:.3}", o.taps, o.err_id, o.reward),
                format!("{:.3}, {:.2}", st.theta_id.mean(), st.fixation.mean()),
                format!(
                    "{:.2}, {:.3}, {:.3}",
                    st.taps.mean(),
                    st.err_id.mean(),
                    st.reward.mean()
                ),
                if near_optimum(st.reward.mean(), o.reward) {
                    "yes".into()
                } else {
                    "no".into()
                },
            ]
        })
        .collect();
    (header, rows)
}
