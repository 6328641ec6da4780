//! The findings of paper 001 Sec. III (and of the learner comparison), checked
//! on an RL sweep's results: the check table of its report.
//!
//! 1. The brute-force optimum fixation point lies in the central half of the
//!    location range (for every ratio where the fixation point matters at all).
//! 2. The optimal threshold and the optimal decision time fall as `alpha / beta` grows.
//! 3. With the risk sweep's learner (paper: optimistic greedy), the mean reward
//!    of the final window is within 5 % of the brute-force optimum for at
//!    least 90 % of the `alpha / beta` values (Fig. 7C). The optimum is chosen
//!    on half of the brute-force episodes and scored on the other half (the
//!    best of 208 noisy means is biased upwards); checks 3 and 4 compare with it.
//! 4. At least one learner other than optimistic greedy reaches that accuracy
//!    with at most half of optimistic greedy's cumulative regret, at every
//!    comparison ratio.
//! 5. Decision times of a fixed arm are positively skewed (Fig. 4B).
//! 6. Trajectories converge on the fixation point (Fig. 4A).

use abp_bandit::LearnerSpec;
use abp_core::ClassSpace;

use super::RlResults;
use super::aggregate::{
    block_stats, learner_labels, near_optimum, optimum_correction, reference_reward, within_share,
};
use super::config::ResolvedRlSweep;
use crate::check::Check;
use crate::evidence::Effect;
use crate::evidence_stats::RunEffect;

fn check(name: &str, pass: bool, detail: String) -> Check {
    Check {
        name: name.into(),
        pass,
        detail,
    }
}

/// Checks findings 1-6 on `results`.
pub fn rl_checks(space: &ClassSpace, config: &ResolvedRlSweep, results: &RlResults) -> Vec<Check> {
    let map = &results.brute_force.map;
    let mut checks = Vec::new();
    let axis = &space.location().axes()[0];
    let unit = &axis.unit;
    let mut ratios: Vec<f64> = results.risk_sweep.iter().map(|b| b.ratio).collect();
    ratios.sort_by(f64::total_cmp);
    let optima: Vec<_> = ratios.iter().map(|&r| map.optimum(r)).collect();

    // 1.
    let (lo, hi) = (
        axis.origin + 0.25 * axis.span(),
        axis.origin + 0.75 * axis.span(),
    );
    let relevant: Vec<_> = optima.iter().filter(|o| !o.fixation_irrelevant).collect();
    let outside: Vec<_> = relevant
        .iter()
        .filter(|o| !(lo..hi).contains(&o.fixation))
        .collect();
    let mut fixations: Vec<f64> = relevant.iter().map(|o| o.fixation).collect();
    fixations.sort_by(f64::total_cmp);
    fixations.dedup();
    checks.push(check(
        "1. brute-force optimum fixation point in the central half of the range",
        !relevant.is_empty() && outside.is_empty(),
        format!(
            "central half [{lo}, {hi}) {unit}; optimum fixation points {fixations:?} {unit} over {} of {} ratios \
             (the others decide at the first contact, where x_fix is irrelevant); {} outside{}",
            relevant.len(),
            optima.len(),
            outside.len(),
            outside
                .first()
                .map_or(String::new(), |o| format!(", e.g. {} {unit} at alpha/beta {:.3}", o.fixation, o.ratio))
        ),
    ));

    // 2.
    let rises = |f: &dyn Fn(&super::Optimum) -> f64| {
        optima
            .windows(2)
            .filter(|w| f(&w[1]) > f(&w[0]) + 1e-12)
            .count()
    };
    let theta_up = rises(&|o| o.theta_id);
    let taps_up = rises(&|o| o.taps);
    match (optima.first(), optima.last()) {
        (Some(first), Some(last)) => checks.push(check(
            "2. optimal threshold and decision time fall as alpha/beta grows",
            theta_up == 0 && taps_up == 0 && last.theta_id < first.theta_id && last.taps < first.taps,
            format!(
                "alpha/beta {:.3} -> {:.3}: theta_id {} -> {}, T {:.2} -> {:.2} contacts; rises between neighbouring ratios: theta_id {theta_up}, T {taps_up}",
                first.ratio, last.ratio, first.theta_id, last.theta_id, first.taps, last.taps
            ),
        )),
        _ => checks.push(check(
            "2. optimal threshold and decision time fall as alpha/beta grows",
            false,
            "not checkable: no risk-sweep ratios".into(),
        )),
    }

    // 3. Against the optimum chosen on half of the brute-force episodes and scored
    // on the other half (the full map's best of 208 noisy means is biased upwards).
    let window = config.final_window;
    let learner = config.risk_sweep.learners[0].name();
    let share3 = within_share(results);
    let n = results.risk_sweep.len();
    let correction = optimum_correction(results);
    checks.push(check(
        &format!("3. {learner}: final {window}-trial mean reward within 5 % of the brute-force optimum for >= 90 % of alpha/beta values"),
        n > 0 && share3.held_out >= 0.9,
        format!(
            "{} of {n} ratios ({:.0} %) against the optimum chosen on half of the brute-force episodes and scored on the other half; \
             {} of {n} ({:.0} %) against the full map's in-sample optimum{}; {} repeats x {} trials each; worst relative gap {}",
            share3.near_held_out,
            100.0 * share3.held_out,
            share3.near_in_sample,
            100.0 * share3.in_sample,
            correction.map_or(String::new(), |(c, rel)| format!(
                " (split-half correction of the optimum reward: mean {c:.4}, {:.2} % of |optimum|)",
                100.0 * rel
            )),
            config.risk_sweep.repeats,
            config.risk_sweep.trials,
            share3.worst.map_or("n/a".into(), |(g, r, l, o)| {
                format!("{:.1} % at alpha/beta {r:.3} (learnt {l:.3} vs optimum {o:.3})", 100.0 * g)
            })
        ),
    ));

    // 4.
    let cmp = &config.comparison;
    let labels = learner_labels(&cmp.learners);
    let n_r = cmp.ratios.len();
    let name4 = format!(
        "4. a learner beyond optimistic greedy: within 5 % with <= half its cumulative regret at {} trials",
        cmp.trials
    );
    let reference = cmp
        .learners
        .iter()
        .position(|s| matches!(s, LearnerSpec::OptimisticGreedy(_)));
    match reference {
        None => checks.push(check(
            &name4,
            false,
            "not checkable: the comparison has no optimistic greedy learner".into(),
        )),
        Some(g) => {
            let stats = |k: usize, j: usize| block_stats(&results.comparison[k * n_r + j], map);
            let greedy: Vec<f64> = (0..n_r)
                .map(|j| stats(g, j).final_regret().mean())
                .collect();
            let mut winners = Vec::new();
            let mut details = Vec::new();
            for (k, spec) in cmp.learners.iter().enumerate() {
                if matches!(spec, LearnerSpec::OptimisticGreedy(_)) {
                    continue;
                }
                let mut all = true;
                let mut parts = Vec::new();
                for (j, &ratio) in cmp.ratios.iter().enumerate() {
                    let st = stats(k, j);
                    let reference = reference_reward(results, ratio);
                    let regret = st.final_regret().mean();
                    let ok = near_optimum(st.reward.mean(), reference) && regret <= 0.5 * greedy[j];
                    all &= ok;
                    parts.push(format!(
                        "{ratio}: regret {regret:.0} ({:.0} % of greedy){}",
                        100.0 * regret / greedy[j].max(1e-12),
                        if near_optimum(st.reward.mean(), reference) {
                            ""
                        } else {
                            ", not within 5 %"
                        }
                    ));
                }
                if all {
                    winners.push(labels[k].clone());
                }
                details.push(format!("{} [{}]", labels[k], parts.join("; ")));
            }
            checks.push(check(
                &name4,
                !winners.is_empty(),
                format!(
                    "optimistic greedy regret {:?} at alpha/beta {:?}; {}; passing: {}",
                    greedy.iter().map(|r| r.round()).collect::<Vec<_>>(),
                    cmp.ratios,
                    details.join("; "),
                    if winners.is_empty() {
                        "none".into()
                    } else {
                        winners.join(", ")
                    }
                ),
            ));
        }
    }

    // 5.
    let fixed = &results.brute_force.fixed;
    let (mean, skew) = fixed.moments();
    checks.push(check(
        "5. Fig. 4B: decision times of a fixed arm are positively skewed",
        skew > 0.0,
        format!(
            "theta_id {}, x_fix {} {unit}: mean {mean:.2} contacts (paper ~3), skewness {skew:.2}",
            fixed.theta_id, fixed.fixation
        ),
    ));

    // 6.
    let fix_class = axis.class_of(fixed.fixation);
    let moved: Vec<&Vec<usize>> = fixed.trajectories.iter().filter(|t| t.len() >= 3).collect();
    let reached = moved
        .iter()
        .filter(|t| {
            let last = *t.last().unwrap_or(&usize::MAX);
            fix_class.is_some_and(|c| last.abs_diff(c) <= 1)
        })
        .count();
    let share = reached as f64 / moved.len().max(1) as f64;
    checks.push(check(
        "6. Fig. 4A: trajectories converge on the fixation point (>= 90 % end within one class)",
        !moved.is_empty() && share >= 0.9,
        format!(
            "{reached} of {} trajectories with >= 3 contacts end within one class of x_fix = {} {unit}",
            moved.len(),
            fixed.fixation
        ),
    ));
    checks
}

/// The effect sizes of findings 3-6 on one run (finding numbers as in [`rl_checks`]).
pub(crate) fn rl_effects(
    space: &ClassSpace,
    config: &ResolvedRlSweep,
    results: &RlResults,
) -> Vec<Effect> {
    let mut out = Vec::new();
    let mut push = |finding: usize, name: &str, bar: &str, value: f64, se: Option<f64>| {
        out.push(Effect {
            finding,
            name: name.into(),
            bar: bar.into(),
            run: RunEffect { value, se },
        });
    };
    let n = results.risk_sweep.len();
    if n > 0 {
        let share = within_share(results);
        // Within one run the ratios are the sample: binomial SE over them.
        let se = |p: f64| Some((p * (1.0 - p) / n as f64).sqrt());
        push(
            3,
            "share of alpha/beta within 5 % of the split-half optimum",
            ">= 0.9",
            share.held_out,
            se(share.held_out),
        );
        push(
            3,
            "share within 5 % of the in-sample optimum (biased)",
            ">= 0.9",
            share.in_sample,
            se(share.in_sample),
        );
        if let Some((_, rel)) = optimum_correction(results) {
            push(
                3,
                "split-half correction of the optimum reward (% of |optimum|)",
                "informative",
                100.0 * rel,
                None,
            );
        }
    }
    // 4: the best learner other than optimistic greedy, by its worst regret share.
    let cmp = &config.comparison;
    let map = &results.brute_force.map;
    let n_r = cmp.ratios.len();
    if let Some(g) = cmp
        .learners
        .iter()
        .position(|s| matches!(s, LearnerSpec::OptimisticGreedy(_)))
        && results.comparison.len() == cmp.learners.len() * n_r
    {
        let stats = |k: usize, j: usize| block_stats(&results.comparison[k * n_r + j], map);
        let worst_share = |k: usize| {
            (0..n_r)
                .map(|j| {
                    stats(k, j).final_regret().mean() / stats(g, j).final_regret().mean().max(1e-12)
                })
                .fold(0.0, f64::max)
        };
        if let Some(best) = (0..cmp.learners.len())
            .filter(|&k| k != g)
            .map(worst_share)
            .min_by(f64::total_cmp)
        {
            push(
                4,
                "best other learner: largest regret / optimistic greedy's over the ratios",
                "<= 0.5",
                best,
                None,
            );
        }
    }
    let (_, skew) = results.brute_force.fixed.moments();
    push(
        5,
        "skewness of the fixed arm's decision times",
        "> 0",
        skew,
        None,
    );
    let axis = &space.location().axes()[0];
    let fixed = &results.brute_force.fixed;
    let fix_class = axis.class_of(fixed.fixation);
    let moved: Vec<&Vec<usize>> = fixed.trajectories.iter().filter(|t| t.len() >= 3).collect();
    if !moved.is_empty() {
        let reached = moved
            .iter()
            .filter(|t| {
                let last = *t.last().unwrap_or(&usize::MAX);
                fix_class.is_some_and(|c| last.abs_diff(c) <= 1)
            })
            .count();
        push(
            6,
            "share of trajectories ending within one class of x_fix",
            ">= 0.9",
            reached as f64 / moved.len() as f64,
            None,
        );
    }
    out
}
