//! The brute-force map of paper 001 Fig. 5: mean identity error and decision time
//! of every arm `(theta_id, x_fix)` by Monte Carlo over the replay environment,
//! and the fixed-arm decision-time distribution and trajectories of Fig. 4.
//!
//! One episode per (fixation point, trial) serves every threshold exactly (the
//! policy never reads `theta_id`, see [`crate::run_episode`]), so 16 fixation
//! points x 10,000 episodes give 10,000 episodes for each of the 208 arms. The
//! optimum arm for any `alpha / beta` follows from the means without rerunning.

use abp_core::derive_seed;
use serde::{Deserialize, Serialize};

use super::arms::ArmSet;
use crate::montecarlo::{MonteCarloParams, OutcomeStats, ReplaySetup, run_steering_observed};
use crate::observer::SweepObserver;
use crate::steering::Steering;
use crate::{MeanSe, Result};

/// Seed-path key of the brute-force streams (kept apart from the learning streams,
/// so the map is an independent estimate of the arm means).
const BRUTE_KEY: u64 = 0x0042_5255_5445;

/// Mean outcome of every arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BruteForceMap {
    /// The arms.
    pub arms: ArmSet,
    /// Episodes per arm.
    pub episodes: usize,
    /// Statistics per arm (index as [`ArmSet::arm`]): decision time `T` (contacts),
    /// identity error `e` (identity units, mm of rod diameter) and location error.
    pub cells: Vec<OutcomeStats>,
}

/// The best arm for one `alpha / beta` and its mean outcome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Optimum {
    /// `alpha / beta`.
    pub ratio: f64,
    /// The arm.
    pub arm: usize,
    /// Its threshold.
    pub theta_id: f64,
    /// Its fixation point (physical units).
    pub fixation: f64,
    /// Mean decision time (contacts).
    pub taps: f64,
    /// Mean identity error.
    pub err_id: f64,
    /// Mean reward `-ratio * taps - err_id` ([P001 Eq. 9] with `beta = 1`).
    pub reward: f64,
    /// Whether every fixation point of the optimal threshold gives the same mean
    /// reward (the decision comes before any move, so `x_fix` is irrelevant).
    pub fixation_irrelevant: bool,
}

impl BruteForceMap {
    /// Mean reward of every arm for `alpha / beta = ratio`: [P001 Eq. 9],
    /// `r = -alpha T - beta e`, divided by `beta`.
    pub fn arm_means(&self, ratio: f64) -> Vec<f64> {
        self.cells
            .iter()
            .map(|c| -ratio * c.taps.mean() - c.err_id.mean())
            .collect()
    }

    /// The arm of largest mean reward for `ratio` (lowest arm index on ties).
    pub fn optimum(&self, ratio: f64) -> Optimum {
        let means = self.arm_means(ratio);
        let mut arm = 0;
        for (a, &m) in means.iter().enumerate() {
            if m > means[arm] {
                arm = a;
            }
        }
        let n_fix = self.arms.fixation().len();
        let row = &means[(arm / n_fix) * n_fix..(arm / n_fix + 1) * n_fix];
        let fixation_irrelevant = row.iter().all(|&m| (m - means[arm]).abs() <= 1e-12);
        let c = &self.cells[arm];
        Optimum {
            ratio,
            arm,
            theta_id: self.arms.theta_of(arm),
            fixation: self.arms.fixation_of(arm),
            taps: c.taps.mean(),
            err_id: c.err_id.mean(),
            reward: means[arm],
            fixation_irrelevant,
        }
    }
}

/// `a - b` of two accumulators over nested samples (`b`'s values are among `a`'s).
fn minus(a: &MeanSe, b: &MeanSe) -> MeanSe {
    MeanSe {
        n: a.n.saturating_sub(b.n),
        sum: a.sum - b.sum,
        sum_sq: (a.sum_sq - b.sum_sq).max(0.0),
    }
}

impl BruteForceMap {
    /// The map of the episodes of `self` that are not in `part` (a map of the
    /// first episodes of the same streams, as [`run_brute_force_half`] gives).
    pub fn without(&self, part: &BruteForceMap) -> Result<BruteForceMap> {
        if part.cells.len() != self.cells.len() || part.episodes > self.episodes {
            return Err(crate::ExperimentError::LengthMismatch {
                what: "cells of the split-half brute-force map (parts/brute_force_half.ron)".into(),
                expected: self.cells.len(),
                found: part.cells.len(),
            });
        }
        let cells = self
            .cells
            .iter()
            .zip(&part.cells)
            .map(|(a, b)| OutcomeStats {
                taps: minus(&a.taps, &b.taps),
                err_loc: a
                    .err_loc
                    .iter()
                    .zip(&b.err_loc)
                    .map(|(x, y)| minus(x, y))
                    .collect(),
                err_id: minus(&a.err_id, &b.err_id),
                capped: a.capped.saturating_sub(b.capped),
            })
            .collect();
        Ok(BruteForceMap {
            arms: self.arms.clone(),
            episodes: self.episodes - part.episodes,
            cells,
        })
    }
}

/// The brute-force optimum chosen on one half of the episodes and scored on the other.
///
/// The optimum of the full map is the largest of 208 noisy means, so its reward
/// is biased upwards (towards 0). Choosing the arm on half A and reading its
/// reward on half B (and the other way round, averaged) removes that bias: the
/// held-out reward is an unbiased estimate of the chosen arm's true reward, which
/// is at most the true optimum's, so the truth lies between the two.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldOutOptimum {
    /// `alpha / beta`.
    pub ratio: f64,
    /// Mean reward of the full map's optimum on the full map (biased upwards).
    pub in_sample: f64,
    /// Mean over the two halves of the reward of the arm chosen on the other half.
    pub held_out: f64,
}

impl HeldOutOptimum {
    /// Size of the correction, `in_sample - held_out` (reward units; >= 0 up to noise).
    pub fn correction(&self) -> f64 {
        self.in_sample - self.held_out
    }
}

/// The split-half optimum of `full` for `ratio`, with `half` the map of its first
/// half of the episodes.
pub fn held_out_optimum(
    full: &BruteForceMap,
    half: &BruteForceMap,
    ratio: f64,
) -> Result<HeldOutOptimum> {
    let other = full.without(half)?;
    let score = |choose: &BruteForceMap, score: &BruteForceMap| {
        score.arm_means(ratio)[choose.optimum(ratio).arm]
    };
    Ok(HeldOutOptimum {
        ratio,
        in_sample: full.optimum(ratio).reward,
        held_out: 0.5 * (score(half, &other) + score(&other, half)),
    })
}

/// The brute-force map of the first `episodes / 2` episodes of [`run_brute_force`]'s
/// streams (episode `k` draws the same numbers in both), without the fixed-arm run.
pub fn run_brute_force_half(
    setup: &ReplaySetup,
    arms: &ArmSet,
    params: &BruteForceParams,
) -> Result<BruteForceMap> {
    let steering = Steering::Fixation {
        theta_loc: 0.0,
        sigma: 0.0,
    };
    let n_fix = arms.fixation().len();
    let episodes = params.episodes / 2;
    let mut cells = vec![OutcomeStats::default(); arms.len()];
    for (x, &fix) in arms.fixation().iter().enumerate() {
        let mc = MonteCarloParams {
            theta_id: arms.theta_id().to_vec(),
            fixation: vec![fix],
            trials: episodes,
            seed: derive_seed(params.seed, &[BRUTE_KEY]),
            max_contacts: params.max_contacts,
            trajectories: 0,
        };
        let result = run_steering_observed(setup, &steering, &mc, &crate::Silent)?;
        for (d, stats) in result.overall.into_iter().enumerate() {
            cells[d * n_fix + x] = stats;
        }
    }
    Ok(BruteForceMap {
        arms: arms.clone(),
        episodes,
        cells,
    })
}

/// Decision times and trajectories of one fixed arm (paper 001 Fig. 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedArmRun {
    /// The arm.
    pub arm: usize,
    /// Its threshold.
    pub theta_id: f64,
    /// Its fixation point (physical units).
    pub fixation: f64,
    /// `histogram[T]`: episodes that decided after `T` contacts.
    pub histogram: Vec<u64>,
    /// The first trajectories: true location class per contact, up to the decision.
    pub trajectories: Vec<Vec<usize>>,
}

impl FixedArmRun {
    /// `(mean, sample skewness)` of the decision time.
    pub fn moments(&self) -> (f64, f64) {
        let n: u64 = self.histogram.iter().sum();
        if n == 0 {
            return (0.0, 0.0);
        }
        let n = n as f64;
        let weighted = |f: &dyn Fn(f64) -> f64| -> f64 {
            self.histogram
                .iter()
                .enumerate()
                .map(|(t, &c)| c as f64 * f(t as f64))
                .sum::<f64>()
                / n
        };
        let mean = weighted(&|t| t);
        let m2 = weighted(&|t| (t - mean).powi(2));
        let m3 = weighted(&|t| (t - mean).powi(3));
        let skew = if m2 > 0.0 { m3 / m2.powf(1.5) } else { 0.0 };
        (mean, skew)
    }
}

/// The brute-force part of the sweep: the map and the fixed-arm run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BruteForce {
    /// Mean outcome of every arm.
    pub map: BruteForceMap,
    /// Fig. 4 data.
    pub fixed: FixedArmRun,
}

/// Parameters of [`run_brute_force`].
#[derive(Debug, Clone, PartialEq)]
pub struct BruteForceParams {
    /// Episodes per fixation point.
    pub episodes: usize,
    /// Contact cap per episode.
    pub max_contacts: u32,
    /// Run seed.
    pub seed: u64,
    /// The arm of Fig. 4.
    pub fixed_arm: usize,
    /// Trajectories kept for Fig. 4A.
    pub trajectories: usize,
}

/// Runs the brute-force map: for each fixation point, `episodes` fully active,
/// noise-free fixation episodes (`theta_loc = 0`, [P001 Eqs. 6-8]) from
/// uniformly random starts, each recording the decision at every threshold.
///
/// Episode `k` starts from the same (location, rod) and draws the same contact
/// stream for every fixation point (common random numbers), from streams of
/// the run seed; results are bit-identical for any thread count.
pub fn run_brute_force(
    setup: &ReplaySetup,
    arms: &ArmSet,
    params: &BruteForceParams,
    observer: &dyn SweepObserver,
) -> Result<BruteForce> {
    let (fixed_row, fixed_col) = arms.cell(params.fixed_arm)?;
    let steering = Steering::Fixation {
        theta_loc: 0.0,
        sigma: 0.0,
    };
    let n_fix = arms.fixation().len();
    let mut cells = vec![OutcomeStats::default(); arms.len()];
    let mut fixed = None;
    for (x, &fix) in arms.fixation().iter().enumerate() {
        let mc = MonteCarloParams {
            theta_id: arms.theta_id().to_vec(),
            fixation: vec![fix],
            trials: params.episodes,
            seed: derive_seed(params.seed, &[BRUTE_KEY]),
            max_contacts: params.max_contacts,
            trajectories: if x == fixed_col { params.episodes } else { 0 },
        };
        let result = run_steering_observed(setup, &steering, &mc, observer)?;
        for (d, stats) in result.overall.into_iter().enumerate() {
            cells[d * n_fix + x] = stats;
        }
        if x == fixed_col {
            let theta = arms.theta_id()[fixed_row];
            let mut histogram = vec![0u64; params.max_contacts as usize + 1];
            let mut trajectories = Vec::with_capacity(params.trajectories);
            for t in &result.trajectories {
                // [P001 Eq. 5]: the first contact whose largest identity marginal exceeds theta.
                let stop = t
                    .max_identity
                    .iter()
                    .position(|&m| m > theta)
                    .map_or(t.max_identity.len(), |p| p + 1);
                histogram[stop] += 1;
                if trajectories.len() < params.trajectories {
                    trajectories.push(t.true_location[..stop].to_vec());
                }
            }
            while histogram.len() > 1 && histogram.last() == Some(&0) {
                histogram.pop();
            }
            fixed = Some(FixedArmRun {
                arm: params.fixed_arm,
                theta_id: theta,
                fixation: fix,
                histogram,
                trajectories,
            });
        }
    }
    let fixed = fixed.ok_or(crate::ExperimentError::LengthMismatch {
        what: "fixation points of the arm set, looking for the fixed arm's fixation index".into(),
        expected: n_fix,
        found: fixed_col,
    })?;
    Ok(BruteForce {
        map: BruteForceMap {
            arms: arms.clone(),
            episodes: params.episodes,
            cells,
        },
        fixed,
    })
}

#[cfg(test)]
mod tests {
    use abp_core::{ClassSpace, Identity, LocationAxis, stream_rng};
    use rand::RngExt;

    use super::*;

    /// A map of `arms` whose arms all have mean reward `-0.5` (taps 0, error
    /// Bernoulli(0.5)) over `episodes` episodes drawn from `rng`.
    fn noisy_map(arms: &ArmSet, episodes: usize, rng: &mut impl rand::Rng) -> BruteForceMap {
        let cells = (0..arms.len())
            .map(|_| {
                let mut s = OutcomeStats::default();
                for _ in 0..episodes {
                    s.taps.push(0.0);
                    s.err_id
                        .push(f64::from(u8::from(rng.random::<f64>() < 0.5)));
                }
                s
            })
            .collect();
        BruteForceMap {
            arms: arms.clone(),
            episodes,
            cells,
        }
    }

    fn add(a: &BruteForceMap, b: &BruteForceMap) -> BruteForceMap {
        let mut m = a.clone();
        m.episodes += b.episodes;
        for (x, y) in m.cells.iter_mut().zip(&b.cells) {
            x.taps.merge(&y.taps);
            x.err_id.merge(&y.err_id);
        }
        m
    }

    #[test]
    fn the_split_half_optimum_removes_the_best_of_many_bias() {
        let space = ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, 16).unwrap()],
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        )
        .unwrap();
        let fix: Vec<f64> = (0..16).map(f64::from).collect();
        let arms = ArmSet::new(&space, &super::super::rl_thresholds(), &fix).unwrap();
        // Every arm has true reward -0.5: the in-sample best of 208 noisy means sits
        // well above it (about 2.7 SE for 208 arms), the held-out one does not.
        let mut rng = stream_rng(3, &[4]);
        let (mut in_sample, mut held_out) = (0.0, 0.0);
        let reps = 20;
        for _ in 0..reps {
            let a = noisy_map(&arms, 200, &mut rng);
            let b = noisy_map(&arms, 200, &mut rng);
            let full = add(&a, &b);
            // The second half is recovered from the full map and the first.
            let other = full.without(&a).unwrap();
            assert_eq!(other.episodes, 200);
            assert!((other.cells[5].err_id.mean() - b.cells[5].err_id.mean()).abs() < 1e-12);
            let o = held_out_optimum(&full, &a, 0.1).unwrap();
            in_sample += o.in_sample / f64::from(reps);
            held_out += o.held_out / f64::from(reps);
        }
        // SE of one arm's mean over 400 episodes: 0.025; of the held-out mean over
        // 20 repeats: 0.025 / sqrt(2 * 20) ~ 0.004.
        assert!(in_sample > -0.5 + 0.05, "in-sample {in_sample}");
        assert!((held_out + 0.5).abs() < 0.015, "held-out {held_out}");
        // A half that is not part of the map is refused.
        let mut wrong = noisy_map(&arms, 10, &mut rng);
        wrong.cells.pop();
        assert!(noisy_map(&arms, 20, &mut rng).without(&wrong).is_err());
    }
}
