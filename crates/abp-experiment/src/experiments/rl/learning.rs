//! Learning active perception by reinforcement (paper 001 Sec. II-A, [P001 Eqs. 9-10]):
//! each arm pull is one full active-perception episode with the arm's threshold
//! and fixation point, rewarded by `r = -alpha T - beta e` ([P001 Eq. 9], normalised to
//! `beta = 1`), and fed to an `abp-bandit` learner.
//!
//! Pulls of one run are sequential (the learner adapts), so runs, not pulls, go
//! in parallel. Nothing is precomputed per arm beyond the replay likelihood
//! table; each pull runs [`run_episode`] with one threshold.
//!
//! Streams: the start and the contacts of trial `t` of repeat `r` come from
//! streams keyed by `(seed, r, t)` only, common to every learner and ratio
//! (common random numbers); the learner's tie-breaking stream is keyed by
//! `(seed, learner, ratio, r)`. A run is fully determined by its seed.

use abp_bandit::{Learner, LearnerSpec, RiskReward};
use abp_core::{ClassSpace, SeedStream, derive_seed, stream_rng};
use abp_filter::Belief;
use abp_policy::{FixationParams, FixationPoint};
use abp_sim::ReplayTapper;
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::arms::ArmSet;
use super::brute_force::BruteForceMap;
use crate::environment::ReplayEnvironment;
use crate::montecarlo::ReplaySetup;
use crate::observer::SweepObserver;
use crate::{ExperimentError, Result};
use abp_loop::{Decision, EpisodeScratch, run_episode};

const START_KEY: u64 = 0x0052_4c53_5441_5254;
const CONTACT_KEY: u64 = 0x524c_434f_4e54;
const POLICY_KEY: u64 = 0x0052_4c50_4f4c;
const LEARNER_KEY: u64 = 0x0052_4c4c_4541_524e;

/// The outcome of one pull (one perceptual decision).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PullOutcome {
    /// Decision time `T` (contacts).
    pub contacts: u32,
    /// Identity error `e` (identity units, mm of rod diameter).
    pub err_id: f64,
    /// Whether the contact cap was hit before the threshold was crossed.
    pub capped: bool,
}

/// The bandit whose arms are active-perception strategies: pulling arm
/// `(theta_id, x_fix)` runs one episode of fully active, noise-free fixation
/// [P001 Eqs. 5-8] from a uniformly random start location and rod.
#[derive(Debug)]
pub struct PerceptionBandit<'a> {
    space: &'a ClassSpace,
    arms: &'a ArmSet,
    policies: Vec<FixationPoint>,
    env: ReplayEnvironment<'a>,
    scratch: EpisodeScratch,
    max_contacts: u32,
    seed: u64,
}

impl<'a> PerceptionBandit<'a> {
    /// A bandit over `arms` replaying `setup`, with contact cap `max_contacts` and run seed `seed`.
    pub fn new(
        setup: &'a ReplaySetup,
        arms: &'a ArmSet,
        max_contacts: u32,
        seed: u64,
    ) -> Result<Self> {
        if max_contacts == 0 {
            return Err(ExperimentError::InvalidConfig {
                field: "max_contacts",
                reason: "must be at least 1".into(),
            });
        }
        let space = &setup.space;
        let policies = arms
            .fixation()
            .iter()
            .map(|&x| FixationPoint::new(space.location(), &FixationParams::new([x], 0.0)))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let tapper = ReplayTapper::new(std::sync::Arc::clone(&setup.index), 0)?;
        Ok(Self {
            space,
            arms,
            policies,
            env: ReplayEnvironment::new(tapper, &setup.table, space.location()),
            scratch: EpisodeScratch::new(Belief::uniform(space)),
            max_contacts,
            seed,
        })
    }

    /// The arms.
    pub fn arms(&self) -> &ArmSet {
        self.arms
    }

    /// Pulls `arm` as trial `trial` of repeat `repeat`: one episode from the start
    /// and contact stream of `(seed, repeat, trial)`. Allocation-free.
    pub fn pull(&mut self, arm: usize, repeat: u64, trial: u64) -> Result<PullOutcome> {
        let (d, x) = self.arms.cell(arm)?;
        let mut start = stream_rng(self.seed, &[START_KEY, repeat, trial]);
        let location = start.random_range(0..self.space.n_loc());
        let identity = start.random_range(0..self.space.n_id());
        self.env.start(
            identity,
            location,
            derive_seed(self.seed, &[CONTACT_KEY, repeat, trial]),
        )?;
        let mut rng = stream_rng(self.seed, &[POLICY_KEY, repeat, trial]);
        let thresholds = [self.arms.theta_id()[d]];
        let mut decision = [Decision::default()];
        run_episode(
            &mut self.env,
            &mut self.policies[x],
            &mut self.scratch,
            &thresholds,
            self.max_contacts,
            &mut rng,
            &mut decision,
            None,
        )?;
        let d = decision[0];
        Ok(PullOutcome {
            contacts: d.contacts,
            err_id: self.space.identity().error(identity, d.identity),
            capped: d.capped,
        })
    }
}

/// Every pull of one learning run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trace {
    /// Arm pulled at each trial.
    pub arms: Vec<usize>,
    /// Decision time of each trial (contacts).
    pub taps: Vec<u32>,
    /// Identity error of each trial.
    pub err_id: Vec<f64>,
    /// Reward of each trial ([P001 Eq. 9], `beta = 1`).
    pub reward: Vec<f64>,
    /// The learner's greedy arm after the last trial ([`Learner::best_arm`]).
    pub greedy_arm: usize,
}

/// A stable seed key of a learner specification (its RON text, FNV-1a).
fn spec_key(spec: &LearnerSpec) -> u64 {
    let text = ron::to_string(spec).unwrap_or_else(|_| spec.name().to_string());
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Runs `trials` learning trials of the learner `spec` at `alpha / beta = ratio`
/// as repeat `repeat` (paper 001 Sec. II-A: select an arm, pull it, reward
/// `-ratio * T - e`, update, [P001 Eq. 10] for the greedy learners).
pub fn run_learner(
    bandit: &mut PerceptionBandit<'_>,
    spec: &LearnerSpec,
    ratio: f64,
    trials: usize,
    repeat: u64,
    observer: &dyn SweepObserver,
) -> Result<Trace> {
    let risk = RiskReward {
        alpha: ratio,
        beta: 1.0,
    }
    .check()?;
    let mut learner = spec.build(bandit.arms().grid())?;
    let mut rng = stream_rng(
        bandit.seed,
        &[
            LEARNER_KEY,
            spec_key(spec),
            SeedStream::key_f64(ratio),
            repeat,
        ],
    );
    let mut trace = Trace {
        arms: Vec::with_capacity(trials),
        taps: Vec::with_capacity(trials),
        err_id: Vec::with_capacity(trials),
        reward: Vec::with_capacity(trials),
        greedy_arm: 0,
    };
    for trial in 0..trials as u64 {
        let arm = learner.select(&mut rng);
        let outcome = bandit.pull(arm, repeat, trial)?;
        let reward = risk.reward(f64::from(outcome.contacts), outcome.err_id);
        learner.update(arm, reward)?;
        trace.arms.push(arm);
        trace.taps.push(outcome.contacts);
        trace.err_id.push(outcome.err_id);
        trace.reward.push(reward);
        observer.trial_done();
    }
    trace.greedy_arm = learner.best_arm();
    Ok(trace)
}

/// The trials after which cumulative regret is recorded: `every, 2 every, ...`, and the last.
pub fn regret_checkpoints(trials: usize, every: usize) -> Vec<usize> {
    let every = every.max(1);
    let mut v: Vec<usize> = (1..=trials / every).map(|k| k * every).collect();
    if v.last() != Some(&trials) {
        v.push(trials);
    }
    v
}

/// What one learning run achieved, scored against the brute-force map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSummary {
    /// Repeat index.
    pub repeat: u64,
    /// Mean decision time over the final window.
    pub final_taps: f64,
    /// Mean identity error over the final window.
    pub final_err_id: f64,
    /// Mean reward over the final window.
    pub final_reward: f64,
    /// Mean threshold of the arms pulled in the final window.
    pub final_theta_id: f64,
    /// Mean fixation point of the arms pulled in the final window.
    pub final_fixation: f64,
    /// The learner's greedy arm at the end.
    pub greedy_arm: usize,
    /// Cumulative pseudo-regret against the brute-force arm means at each
    /// [`regret_checkpoints`] trial (reward units).
    pub regret: Vec<f64>,
}

impl Trace {
    /// Scores the run: final-window means (last `window` trials) and cumulative
    /// regret against the arm means of `map` at `ratio` (`abp_bandit::cumulative_regret`).
    pub fn summarise(
        &self,
        map: &BruteForceMap,
        ratio: f64,
        window: usize,
        regret_every: usize,
        repeat: u64,
    ) -> Result<RunSummary> {
        let n = self.arms.len();
        let from = n.saturating_sub(window.max(1));
        let len = (n - from).max(1) as f64;
        let mean = |v: &mut dyn Iterator<Item = f64>| v.sum::<f64>() / len;
        let arms = &map.arms;
        let means = map.arm_means(ratio);
        let mut regret = Vec::new();
        let mut total = 0.0;
        let mut prev = 0;
        for t in regret_checkpoints(n, regret_every) {
            total += abp_bandit::cumulative_regret(&means, &self.arms[prev..t])?;
            regret.push(total);
            prev = t;
        }
        Ok(RunSummary {
            repeat,
            final_taps: mean(&mut self.taps[from..].iter().map(|&t| f64::from(t))),
            final_err_id: mean(&mut self.err_id[from..].iter().copied()),
            final_reward: mean(&mut self.reward[from..].iter().copied()),
            final_theta_id: mean(&mut self.arms[from..].iter().map(|&a| arms.theta_of(a))),
            final_fixation: mean(&mut self.arms[from..].iter().map(|&a| arms.fixation_of(a))),
            greedy_arm: self.greedy_arm,
            regret,
        })
    }
}

/// The runs of one learner at one ratio (one resumable part of the sweep).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningBlock {
    /// The learner.
    pub learner: LearnerSpec,
    /// `alpha / beta`.
    pub ratio: f64,
    /// Trials per run.
    pub trials: usize,
    /// One summary per repeat, in repeat order.
    pub runs: Vec<RunSummary>,
}

/// Everything a block of learning runs needs.
#[derive(Debug, Clone, Copy)]
pub struct BlockParams<'a> {
    /// Replay state.
    pub setup: &'a ReplaySetup,
    /// Brute-force map (arms and their means, for regret).
    pub map: &'a BruteForceMap,
    /// Contact cap per episode.
    pub max_contacts: u32,
    /// Run seed.
    pub seed: u64,
    /// Trials per run.
    pub trials: usize,
    /// Runs.
    pub repeats: usize,
    /// Final window, trials.
    pub final_window: usize,
    /// Trials between regret checkpoints.
    pub regret_every: usize,
}

/// Runs `repeats` independent learning runs of `spec` at `ratio` in parallel
/// (rayon); results are in repeat order and identical for any thread count.
pub fn run_block(
    params: &BlockParams<'_>,
    spec: &LearnerSpec,
    ratio: f64,
    observer: &dyn SweepObserver,
) -> Result<LearningBlock> {
    let runs = (0..params.repeats as u64)
        .into_par_iter()
        .map(|repeat| {
            let mut bandit = PerceptionBandit::new(
                params.setup,
                &params.map.arms,
                params.max_contacts,
                params.seed,
            )?;
            let trace = run_learner(&mut bandit, spec, ratio, params.trials, repeat, observer)?;
            trace.summarise(
                params.map,
                ratio,
                params.final_window,
                params.regret_every,
                repeat,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(LearningBlock {
        learner: *spec,
        ratio,
        trials: params.trials,
        runs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_end_at_the_last_trial() {
        assert_eq!(regret_checkpoints(10, 4), vec![4, 8, 10]);
        assert_eq!(regret_checkpoints(8, 4), vec![4, 8]);
        assert_eq!(regret_checkpoints(3, 0), vec![1, 2, 3]);
    }

    #[test]
    fn spec_keys_differ_by_parameters() {
        let a = LearnerSpec::default();
        let b: LearnerSpec = ron::from_str("OptimisticGreedy((initial_value: 50.0))").unwrap();
        assert_ne!(spec_key(&a), spec_key(&b));
        assert_eq!(spec_key(&a), spec_key(&LearnerSpec::default()));
    }
}
