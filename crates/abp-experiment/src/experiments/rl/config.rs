//! The RL sweep configuration (paper 001 Secs. II-A, III): a RON file that
//! deserializes into [`RlSweepConfig`] and resolves, against the dataset, into
//! the checked [`ResolvedRlSweep`].

use abp_bandit::{
    EpsilonGreedyParams, GaussianThompsonParams, GridGpThompsonParams, GridGpUcbParams,
    LearnerSpec, OptimisticGreedyParams, RiskReward, Ucb1Params,
};
use abp_core::ClassSpace;
use abp_model::HistogramParams;
use serde::{Deserialize, Serialize};

use super::arms::ArmSet;
use crate::source::{DatasetSource, paper_thresholds, parse_config};
use crate::{ExperimentError, Result};

/// The shipped configuration (`crates/abp-experiment/configs/rl.ron`).
const SHIPPED: &str = include_str!("../../../configs/rl.ron");

/// The 13 thresholds of paper 001 (Fig. 5): `0, 0.1, ..., 0.9, 0.95, 0.99, 0.999`.
pub fn rl_thresholds() -> Vec<f64> {
    let mut t = paper_thresholds();
    t.push(0.999);
    t
}

/// Which fixation points `x_fix` [P001 Eq. 6] are arms.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum FixationSet {
    /// Every location class, at its representative value `origin + c * step`
    /// (paper 001: the 16 location classes).
    #[default]
    EveryClass,
    /// These physical values (axis units); each must fall in a distinct class.
    Points(Vec<f64>),
}

/// Values of the risk ratio `alpha / beta` of [P001 Eq. 9].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RiskRatios {
    /// `max * k / count` for `k = 1..=count` (paper 001 Fig. 7: 100 values in `(0, 0.4]`).
    Even {
        /// Number of values.
        count: usize,
        /// Largest value.
        max: f64,
    },
    /// An explicit list.
    List(Vec<f64>),
}

impl Default for RiskRatios {
    fn default() -> Self {
        Self::Even {
            count: 100,
            max: 0.4,
        }
    }
}

impl RiskRatios {
    fn values(&self) -> Vec<f64> {
        match self {
            Self::Even { count, max } => (1..=*count)
                .map(|k| max * k as f64 / *count as f64)
                .collect(),
            Self::List(v) => v.clone(),
        }
    }
}

/// The brute-force map (paper 001 Fig. 5) and the fixed-arm figure (Fig. 4).
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `episodes` | `10000` | episodes per fixation point (each serves every threshold) | `>= 1` |
/// | `trajectories` | `30` | trajectories drawn in Fig. 4A | `<= episodes` |
/// | `fixed_theta_id` | `0.95` | threshold of the Fig. 4 arm | one of `theta_id` |
/// | `fixed_fixation` | `None` = the middle class (rl-1d: 8 mm) | fixation of the Fig. 4 arm | one of the fixation points |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BruteForceConfig {
    /// Episodes per fixation point.
    pub episodes: usize,
    /// Trajectories kept for Fig. 4A.
    pub trajectories: usize,
    /// Threshold of the fixed arm of Fig. 4.
    pub fixed_theta_id: f64,
    /// Fixation point of the fixed arm of Fig. 4 (physical units).
    pub fixed_fixation: Option<f64>,
}

impl Default for BruteForceConfig {
    fn default() -> Self {
        Self {
            episodes: 10_000,
            trajectories: 30,
            fixed_theta_id: 0.95,
            fixed_fixation: None,
        }
    }
}

/// One learning run (paper 001 Fig. 6).
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `risk` | `(alpha: 0.2, beta: 1.0)` | [P001 Eq. 9] coefficients; rewards use `beta = 1`, `alpha = alpha / beta` | finite, `>= 0`, `beta > 0` |
/// | `trials` | `5000` | learning trials (arm pulls) | `>= 1` |
/// | `learner` | `OptimisticGreedy((initial_value: 100.0))` | the learner [P001 Eq. 10] | any `abp_bandit::LearnerSpec` |
/// | `smooth` | `100` | moving-average window of Fig. 6 | `>= 1` |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearningRunConfig {
    /// Risk coefficients of [P001 Eq. 9].
    pub risk: RiskReward,
    /// Learning trials.
    pub trials: usize,
    /// The learner.
    pub learner: LearnerSpec,
    /// Smoothing window of the figure, trials.
    pub smooth: usize,
}

impl Default for LearningRunConfig {
    fn default() -> Self {
        Self {
            risk: RiskReward {
                alpha: 0.2,
                beta: 1.0,
            },
            trials: 5000,
            learner: LearnerSpec::default(),
            smooth: 100,
        }
    }
}

/// The risk sweep (paper 001 Fig. 7).
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `ratios` | `Even(count: 100, max: 0.4)` | values of `alpha / beta` | each finite, `>= 0` |
/// | `trials` | `5000` | learning trials per run | `>= 1` |
/// | `repeats` | `30` | independent runs per ratio (the mean of 10 moves the share of ratios within 5 % of the optimum by +/- 15 points between seeds) | `>= 1` |
/// | `learner` | `OptimisticGreedy((initial_value: 100.0))` | the learner | any `LearnerSpec` |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RiskSweepConfig {
    /// Risk ratios.
    pub ratios: RiskRatios,
    /// Learning trials per run.
    pub trials: usize,
    /// Runs per ratio.
    pub repeats: usize,
    /// The learner.
    pub learner: LearnerSpec,
}

impl Default for RiskSweepConfig {
    fn default() -> Self {
        Self {
            ratios: RiskRatios::default(),
            trials: 5000,
            repeats: 30,
            learner: LearnerSpec::default(),
        }
    }
}

/// Every learner of `abp-bandit` with its defaults, in reward units for `beta = 1`
/// (so no scaling applies: `GridGpUcbParams::default().scaled(1.0)` is the default).
pub fn default_learners() -> Vec<LearnerSpec> {
    vec![
        LearnerSpec::OptimisticGreedy(OptimisticGreedyParams::default()),
        LearnerSpec::EpsilonGreedy(EpsilonGreedyParams::default()),
        LearnerSpec::Ucb1(Ucb1Params::default()),
        LearnerSpec::GaussianThompson(GaussianThompsonParams::default()),
        LearnerSpec::GridGpUcb(GridGpUcbParams::default()),
        LearnerSpec::GridGpThompson(GridGpThompsonParams::default()),
    ]
}

/// The learner comparison (beyond paper 001; its Sec. IV suggests it).
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `ratios` | `[0.05, 0.2, 0.4]` | values of `alpha / beta` | each finite, `>= 0`, non-empty |
/// | `trials` | `5000` | learning trials per run | `>= 1` |
/// | `repeats` | `20` | independent runs per (learner, ratio) | `>= 1` |
/// | `learners` | every learner of `abp-bandit`, defaults | the learners compared (the first `OptimisticGreedy` is the reference) | non-empty |
/// | `regret_every` | `50` | trials between recorded cumulative-regret points | `>= 1` |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComparisonConfig {
    /// Risk ratios.
    pub ratios: Vec<f64>,
    /// Learning trials per run.
    pub trials: usize,
    /// Runs per (learner, ratio).
    pub repeats: usize,
    /// The learners.
    pub learners: Vec<LearnerSpec>,
    /// Trials between regret checkpoints.
    pub regret_every: usize,
}

impl Default for ComparisonConfig {
    fn default() -> Self {
        Self {
            ratios: vec![0.05, 0.2, 0.4],
            trials: 5000,
            repeats: 20,
            learners: default_learners(),
            regret_every: 50,
        }
    }
}

/// The RL sweep of paper 001 as written in a RON file (`Rl(...)`); every field is optional.
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `dataset` | `Builtin("rl-1d")` | data to replay | builtin name or `Dir("path")`; one location axis |
/// | `model` | `()` (100 bins, eps 1e-10, per-channel) | histogram model, [P001 Eq. 1] | see `abp-model` |
/// | `theta_id` | `[0, 0.1, ..., 0.9, 0.95, 0.99, 0.999]` | thresholds, [P001 Eq. 5] (arm rows) | each in `[0, 1]`, non-empty |
/// | `fixation` | `EveryClass` | fixation points, [P001 Eq. 6] (arm columns) | `EveryClass` or `Points([..])` inside the grid, distinct classes |
/// | `max_contacts` | `100` | contact cap per episode | `>= 1` |
/// | `seed` | `1` | run seed; every stream derives from it | any `u64` |
/// | `final_window` | `500` | last trials averaged as the "final" outcome of a run | `1..=trials` of every learning part |
/// | `brute_force` | see [`BruteForceConfig`] | Figs. 4-5 | |
/// | `learning_run` | see [`LearningRunConfig`] | Fig. 6 | |
/// | `risk_sweep` | see [`RiskSweepConfig`] | Fig. 7 | |
/// | `comparison` | see [`ComparisonConfig`] | learner comparison | |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RlSweepConfig {
    /// Dataset to replay.
    pub dataset: DatasetSource,
    /// Measurement model options.
    pub model: HistogramParams,
    /// Thresholds `theta_id` (arm rows).
    pub theta_id: Vec<f64>,
    /// Fixation points (arm columns).
    pub fixation: FixationSet,
    /// Contact cap per episode.
    pub max_contacts: u32,
    /// Run seed.
    pub seed: u64,
    /// Final window of a learning run, trials.
    pub final_window: usize,
    /// Brute-force map.
    pub brute_force: BruteForceConfig,
    /// The single learning run.
    pub learning_run: LearningRunConfig,
    /// The risk sweep.
    pub risk_sweep: RiskSweepConfig,
    /// The learner comparison.
    pub comparison: ComparisonConfig,
}

impl Default for RlSweepConfig {
    fn default() -> Self {
        Self {
            dataset: DatasetSource::Builtin("rl-1d".into()),
            model: HistogramParams::default(),
            theta_id: rl_thresholds(),
            fixation: FixationSet::default(),
            max_contacts: 100,
            seed: 1,
            final_window: 500,
            brute_force: BruteForceConfig::default(),
            learning_run: LearningRunConfig::default(),
            risk_sweep: RiskSweepConfig::default(),
            comparison: ComparisonConfig::default(),
        }
    }
}

/// The single learning run, checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedLearningRun {
    /// Risk coefficients as given.
    pub risk: RiskReward,
    /// `alpha / beta`: rewards are `-ratio * T - e`.
    pub ratio: f64,
    /// Learning trials.
    pub trials: usize,
    /// The learner.
    pub learner: LearnerSpec,
    /// Smoothing window, trials.
    pub smooth: usize,
}

/// A set of learning runs (one learner or several, several ratios), checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedLearningSet {
    /// Risk ratios `alpha / beta`.
    pub ratios: Vec<f64>,
    /// Learning trials per run.
    pub trials: usize,
    /// Runs per (learner, ratio).
    pub repeats: usize,
    /// The learners.
    pub learners: Vec<LearnerSpec>,
    /// Trials between regret checkpoints.
    pub regret_every: usize,
}

/// An RL sweep with every default applied and every value checked against the dataset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedRlSweep {
    /// Dataset to replay.
    pub dataset: DatasetSource,
    /// Measurement model options.
    pub model: HistogramParams,
    /// The arms (thresholds x fixation points).
    pub arms: ArmSet,
    /// Contact cap per episode.
    pub max_contacts: u32,
    /// Run seed.
    pub seed: u64,
    /// Final window, trials.
    pub final_window: usize,
    /// Episodes per fixation point of the brute-force map.
    pub episodes: usize,
    /// Trajectories kept for Fig. 4A.
    pub trajectories: usize,
    /// Fixed arm of Fig. 4.
    pub fixed_arm: usize,
    /// The single learning run.
    pub learning_run: ResolvedLearningRun,
    /// The risk sweep (one learner).
    pub risk_sweep: ResolvedLearningSet,
    /// The learner comparison.
    pub comparison: ResolvedLearningSet,
}

fn invalid(field: &'static str, reason: impl Into<String>) -> ExperimentError {
    ExperimentError::InvalidConfig {
        field,
        reason: reason.into(),
    }
}

/// A count in `1..=`[`MAX_TRIALS`](crate::limits::MAX_TRIALS).
fn at_least_one(field: &'static str, v: usize) -> Result<usize> {
    crate::limits::check_count(field, v, crate::limits::MAX_TRIALS)?;
    Ok(v)
}

/// Largest `risk_sweep.ratios: Even(count: ...)`.
pub(crate) const MAX_RATIOS: usize = 10_000;

/// Refuses an RL sweep whose parts would hold more than
/// [`MEMORY_LIMIT`](crate::limits::MEMORY_LIMIT): the brute-force map holds
/// every episode's outcome (one decision per threshold) per fixation point,
/// a learning run's trace 28 bytes per trial, and a block's repeats run (at
/// most one per worker) at once.
fn check_rl_memory(r: &ResolvedRlSweep) -> Result<()> {
    let decision = std::mem::size_of::<crate::Decision>() as u128;
    let per_episode = 96 + r.arms.theta_id().len() as u128 * decision;
    let brute = r.episodes as u128 * r.arms.fixation().len() as u128 * per_episode
        + r.trajectories as u128 * 8 * u128::from(r.max_contacts);
    let workers = crate::limits::max_threads() as u128;
    let block = |s: &ResolvedLearningSet| s.trials as u128 * 28 * (s.repeats as u128).min(workers);
    let learning = r.learning_run.trials as u128 * 28;
    let bytes = brute + learning + block(&r.risk_sweep).max(block(&r.comparison));
    crate::limits::check_memory(
        "brute_force.episodes",
        bytes,
        &format!(
            "{} episodes x {} fixation points x {per_episode} bytes, plus learning traces of 28 bytes per trial",
            r.episodes,
            r.arms.fixation().len()
        ),
    )
}

fn check_ratios(field: &'static str, ratios: &[f64]) -> Result<Vec<f64>> {
    if ratios.is_empty() {
        return Err(invalid(field, "must not be empty"));
    }
    if let Some(r) = ratios.iter().find(|r| !(r.is_finite() && **r >= 0.0)) {
        return Err(invalid(
            field,
            format!("alpha / beta = {r} must be finite and >= 0"),
        ));
    }
    Ok(ratios.to_vec())
}

/// Builds every learner once over `arms` so bad parameters are caught before anything runs.
fn check_learners(field: &'static str, learners: &[LearnerSpec], arms: &ArmSet) -> Result<()> {
    if learners.is_empty() {
        return Err(invalid(field, "must name at least one learner"));
    }
    for spec in learners {
        spec.build(arms.grid())?;
    }
    Ok(())
}

impl RlSweepConfig {
    /// The shipped configuration (`configs/rl.ron`, embedded).
    pub fn shipped() -> Result<Self> {
        // The file's one variant: `Rl(...)`, as a sweep file writes it.
        #[derive(Deserialize)]
        enum Shipped {
            Rl(RlSweepConfig),
        }
        let Shipped::Rl(c) = parse_config(SHIPPED, std::path::Path::new("configs/rl.ron"))?;
        Ok(c)
    }

    /// Applies defaults for `space` and checks every value.
    pub fn resolve(&self, space: &ClassSpace) -> Result<ResolvedRlSweep> {
        self.model.check()?;
        let grid = space.location();
        if grid.n_axes() != 1 {
            return Err(invalid(
                "dataset",
                format!(
                    "the RL sweep needs exactly one location axis, the dataset has {}",
                    grid.n_axes()
                ),
            ));
        }
        let axis = &grid.axes()[0];
        let fixation = match &self.fixation {
            FixationSet::EveryClass => (0..axis.classes).map(|c| axis.value(c)).collect(),
            FixationSet::Points(p) => p.clone(),
        };
        let arms = ArmSet::new(space, &self.theta_id, &fixation)?;
        let max_contacts = self.max_contacts;
        if max_contacts == 0 || max_contacts > crate::limits::MAX_CONTACTS {
            return Err(invalid(
                "max_contacts",
                format!(
                    "{max_contacts} is outside 1..={}",
                    crate::limits::MAX_CONTACTS
                ),
            ));
        }
        let bf = &self.brute_force;
        let episodes = at_least_one("brute_force.episodes", bf.episodes)?;
        if bf.trajectories > episodes {
            return Err(invalid(
                "brute_force.trajectories",
                format!("{} is more than the {episodes} episodes", bf.trajectories),
            ));
        }
        let fixed_theta = arms
            .theta_id()
            .iter()
            .position(|&t| (t - bf.fixed_theta_id).abs() < 1e-12)
            .ok_or_else(|| {
                invalid(
                    "brute_force.fixed_theta_id",
                    format!("{} is not one of theta_id", bf.fixed_theta_id),
                )
            })?;
        let fixed_class = match bf.fixed_fixation {
            None => axis.classes / 2,
            Some(v) => axis.class_of(v).ok_or_else(|| {
                invalid(
                    "brute_force.fixed_fixation",
                    format!("{v} {} is outside the grid", axis.unit),
                )
            })?,
        };
        let fixed_col = arms
            .fixation_classes()
            .iter()
            .position(|&c| c == fixed_class)
            .ok_or_else(|| {
                invalid(
                    "brute_force.fixed_fixation",
                    format!(
                        "class {fixed_class} ({} {}) is not one of the fixation points",
                        axis.value(fixed_class),
                        axis.unit
                    ),
                )
            })?;
        let fixed_arm = arms.arm(fixed_theta, fixed_col)?;

        let lr = &self.learning_run;
        let risk = lr.risk.check()?;
        if risk.beta <= 0.0 {
            return Err(invalid(
                "learning_run.risk.beta",
                "must be > 0 (rewards are normalised to beta = 1)",
            ));
        }
        let trials = at_least_one("learning_run.trials", lr.trials)?;
        check_learners("learning_run.learner", &[lr.learner], &arms)?;
        let learning_run = ResolvedLearningRun {
            risk: lr.risk,
            ratio: risk.alpha / risk.beta,
            trials,
            learner: lr.learner,
            smooth: at_least_one("learning_run.smooth", lr.smooth)?,
        };

        let rs = &self.risk_sweep;
        if let RiskRatios::Even { count, .. } = rs.ratios
            && (count == 0 || count > MAX_RATIOS)
        {
            return Err(invalid(
                "risk_sweep.ratios",
                format!("count {count} is outside 1..={MAX_RATIOS}"),
            ));
        }
        check_learners("risk_sweep.learner", &[rs.learner], &arms)?;
        let risk_sweep = ResolvedLearningSet {
            ratios: check_ratios("risk_sweep.ratios", &rs.ratios.values())?,
            trials: at_least_one("risk_sweep.trials", rs.trials)?,
            repeats: at_least_one("risk_sweep.repeats", rs.repeats)?,
            learners: vec![rs.learner],
            regret_every: self.comparison.regret_every.max(1),
        };

        let cmp = &self.comparison;
        check_learners("comparison.learners", &cmp.learners, &arms)?;
        let comparison = ResolvedLearningSet {
            ratios: check_ratios("comparison.ratios", &cmp.ratios)?,
            trials: at_least_one("comparison.trials", cmp.trials)?,
            repeats: at_least_one("comparison.repeats", cmp.repeats)?,
            learners: cmp.learners.clone(),
            regret_every: at_least_one("comparison.regret_every", cmp.regret_every)?,
        };

        let shortest = trials.min(risk_sweep.trials).min(comparison.trials);
        if self.final_window == 0 || self.final_window > shortest {
            return Err(invalid(
                "final_window",
                format!(
                    "{} must be in 1..={shortest} (the shortest learning run)",
                    self.final_window
                ),
            ));
        }
        let resolved = ResolvedRlSweep {
            dataset: self.dataset.clone(),
            model: self.model,
            arms,
            max_contacts,
            seed: self.seed,
            final_window: self.final_window,
            episodes,
            trajectories: bf.trajectories,
            fixed_arm,
            learning_run,
            risk_sweep,
            comparison,
        };
        check_rl_memory(&resolved)?;
        Ok(resolved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_config_parses_and_matches_the_paper() {
        let c = RlSweepConfig::shipped().unwrap();
        assert_eq!(c.theta_id, rl_thresholds());
        assert_eq!(c.theta_id.len(), 13);
        assert_eq!(c.fixation, FixationSet::EveryClass);
        assert_eq!(c.risk_sweep.ratios.values().len(), 100);
        assert_eq!(c.comparison.learners.len(), 6);
        assert!(c.risk_sweep.repeats >= 10 && c.comparison.repeats >= 20);
    }

    #[test]
    fn even_ratios_exclude_zero_and_end_at_max() {
        let v = RiskRatios::Even { count: 4, max: 0.4 }.values();
        assert_eq!(v, vec![0.1, 0.2, 0.30000000000000004, 0.4]);
    }
}
