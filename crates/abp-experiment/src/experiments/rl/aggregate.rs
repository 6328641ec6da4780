//! Statistics over the repeats of a learning block (mean, standard error, spread),
//! shared by the tables, figures and checks of the RL sweep.

use super::RlResults;
use super::brute_force::{BruteForceMap, held_out_optimum};
use super::learning::LearningBlock;
use crate::MeanSe;

/// Mean and spread over repeats of everything a block reports.
#[derive(Debug, Clone, Default)]
pub(crate) struct BlockStats {
    /// Final-window decision time.
    pub(crate) taps: MeanSe,
    /// Final-window identity error.
    pub(crate) err_id: MeanSe,
    /// Final-window reward.
    pub(crate) reward: MeanSe,
    /// Final-window threshold.
    pub(crate) theta_id: MeanSe,
    /// Final-window fixation point.
    pub(crate) fixation: MeanSe,
    /// Threshold of the greedy arm at the end.
    pub(crate) greedy_theta_id: MeanSe,
    /// Fixation point of the greedy arm at the end.
    pub(crate) greedy_fixation: MeanSe,
    /// Brute-force mean reward of the greedy arm at the end.
    pub(crate) greedy_reward: MeanSe,
    /// Runs whose greedy arm is the brute-force optimum.
    pub(crate) greedy_is_best: u64,
    /// Cumulative regret at each checkpoint.
    pub(crate) regret: Vec<MeanSe>,
}

/// Standard deviation of the values behind `m` (`se * sqrt(n)`).
pub(crate) fn sd(m: &MeanSe) -> f64 {
    m.se() * (m.n as f64).sqrt()
}

/// Aggregates `block` over its repeats; brute-force quantities come from `map`.
pub(crate) fn block_stats(block: &LearningBlock, map: &BruteForceMap) -> BlockStats {
    let means = map.arm_means(block.ratio);
    let best = map.optimum(block.ratio).arm;
    let mut s = BlockStats::default();
    for r in &block.runs {
        s.taps.push(r.final_taps);
        s.err_id.push(r.final_err_id);
        s.reward.push(r.final_reward);
        s.theta_id.push(r.final_theta_id);
        s.fixation.push(r.final_fixation);
        let g = r.greedy_arm.min(means.len().saturating_sub(1));
        s.greedy_theta_id.push(map.arms.theta_of(g));
        s.greedy_fixation.push(map.arms.fixation_of(g));
        s.greedy_reward.push(means[g]);
        s.greedy_is_best += u64::from(g == best);
        if s.regret.len() < r.regret.len() {
            s.regret.resize(r.regret.len(), MeanSe::default());
        }
        for (acc, &v) in s.regret.iter_mut().zip(&r.regret) {
            acc.push(v);
        }
    }
    s
}

impl BlockStats {
    /// Mean cumulative regret at the last checkpoint.
    pub(crate) fn final_regret(&self) -> MeanSe {
        self.regret.last().copied().unwrap_or_default()
    }
}

/// Relative tolerance of "within 5 % of the brute-force optimum" (the sweep's finding 2).
pub(crate) const REWARD_TOLERANCE: f64 = 0.05;

/// Whether a learnt mean reward is within [`REWARD_TOLERANCE`] of the optimum (relative to `|optimum|`).
pub(crate) fn near_optimum(learned: f64, optimum: f64) -> bool {
    (learned - optimum).abs() <= REWARD_TOLERANCE * optimum.abs()
}

/// Table labels of `learners`: the learner's name, with `#k` appended when two share a name.
pub(crate) fn learner_labels(learners: &[abp_bandit::LearnerSpec]) -> Vec<String> {
    learners
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let shared = learners.iter().filter(|o| o.name() == s.name()).count() > 1;
            if shared {
                format!("{}#{k}", s.name())
            } else {
                s.name().to_string()
            }
        })
        .collect()
}

/// The optimum reward learnt rewards are compared with for `ratio`: chosen on one
/// half of the brute-force episodes and scored on the other when the sweep has the
/// split half, the full map's in-sample optimum otherwise.
pub(crate) fn reference_reward(results: &RlResults, ratio: f64) -> f64 {
    let map = &results.brute_force.map;
    results
        .split_half
        .as_ref()
        .and_then(|h| held_out_optimum(map, h, ratio).ok())
        .map_or_else(|| map.optimum(ratio).reward, |o| o.held_out)
}

/// The split-half correction over the risk-sweep ratios: mean of
/// `in-sample - held-out` optimum reward, and its mean relative to `|optimum|`.
pub(crate) fn optimum_correction(results: &RlResults) -> Option<(f64, f64)> {
    let half = results.split_half.as_ref()?;
    let map = &results.brute_force.map;
    let held: Vec<_> = results
        .risk_sweep
        .iter()
        .filter_map(|b| held_out_optimum(map, half, b.ratio).ok())
        .collect();
    if held.is_empty() {
        return None;
    }
    let n = held.len() as f64;
    let abs = held.iter().map(|h| h.correction()).sum::<f64>() / n;
    let rel = held
        .iter()
        .map(|h| h.correction() / h.in_sample.abs().max(1e-12))
        .sum::<f64>()
        / n;
    Some((abs, rel))
}

/// Finding 3's share of risk-sweep ratios within 5 % of the optimum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WithinShare {
    /// Ratios within 5 % of the held-out optimum (of the in-sample one without a split half).
    pub(crate) near_held_out: usize,
    /// Ratios within 5 % of the full map's in-sample optimum.
    pub(crate) near_in_sample: usize,
    /// `near_held_out / n`.
    pub(crate) held_out: f64,
    /// `near_in_sample / n`.
    pub(crate) in_sample: f64,
    /// Worst relative gap to the held-out optimum: `(gap, ratio, learnt, optimum)`.
    pub(crate) worst: Option<(f64, f64, f64, f64)>,
}

/// Finding 3's shares on `results`.
pub(crate) fn within_share(results: &RlResults) -> WithinShare {
    let map = &results.brute_force.map;
    let (mut near, mut near_in) = (0, 0);
    let mut worst: Option<(f64, f64, f64, f64)> = None;
    for b in &results.risk_sweep {
        let learned = block_stats(b, map).reward.mean();
        let reference = reference_reward(results, b.ratio);
        near += usize::from(near_optimum(learned, reference));
        near_in += usize::from(near_optimum(learned, map.optimum(b.ratio).reward));
        let gap = (learned - reference).abs() / reference.abs().max(1e-12);
        if worst.is_none_or(|w| gap > w.0) {
            worst = Some((gap, b.ratio, learned, reference));
        }
    }
    let n = results.risk_sweep.len().max(1) as f64;
    WithinShare {
        near_held_out: near,
        near_in_sample: near_in,
        held_out: near as f64 / n,
        in_sample: near_in as f64 / n,
        worst,
    }
}
