//! Statistics over the repeats of a learning block (mean, standard error, spread),
//! shared by the tables, figures and checks of the RL sweep.

use super::brute_force::BruteForceMap;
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
