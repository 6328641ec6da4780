//! Active exploration on any recorded dataset whose one location axis is the
//! action the explorer chooses (paper 002 Secs. 2.3-2.4 without a simulator):
//! the palpation data of `datasets/palpation-phantom-2`, or any dataset of the
//! same structure.
//!
//! - The belief is over the identity classes only (the action is known),
//!   uniform at the start of a trial [P002 Eq. 1], updated by Bayes' rule per
//!   contact [P002 Eqs. 4-5]; a trial stops once the largest posterior exceeds
//!   the threshold and decides the MAP class [P002 Eq. 6], or at the contact cap.
//! - The measurement model is the `PerOrientation` histogram model of
//!   `abp-loop`'s [`ActionModel`] trained on the training split [P002 Eqs. 2-3].
//! - The environment replays the **test** split: each contact at action `a` is
//!   a recorded test contact of (a, true class), drawn uniformly.
//! - The information-gain predictor holds, per (action, class), the rows of the
//!   training contacts **scored by a model that did not see them** (two-fold
//!   cross-validation of the training split, [`crate::held_out_rows`]); the
//!   test split is never used by any policy.
//! - Policies: `Random` (paper 002's passive exploration), `Intrinsic` (Eqs.
//!   7-9 as [`abp_policy::IntrinsicMotivation`], unvisited states novel),
//!   `IntrinsicProgress` ([P002 Eqs. 7-9] read as progress,
//!   [`abp_policy::IntrinsicProgress`]), `InfoGain` (greedy expected entropy),
//!   `InfoGainSpread` (the same expectation, no repeats in a trial,
//!   [`abp_policy::InfoGainSpread`]), `InfoGainRobust` (a uniform draw among
//!   the `k` untaken actions of best expected gain, `k` set on the training
//!   split by [`abp_policy::plausibly_best_count`];
//!   [`abp_policy::InfoGainRobust`]) and `BestFixed` (the action of best
//!   cross-validated single-contact accuracy on the training split, repeated:
//!   a non-adaptive baseline). Candidates (options, see docs/experiments.md):
//!   the tempered, log-loss and blocked variants, and `InfoGainConfirmed` /
//!   `InfoGainConfirmedRobust` ([`abp_policy::InfoGainConfirmed`]: the ranking
//!   followed with the per-trial probability that the contacts confirm the
//!   model, else random exploration without repeats), and `InfoGainReliable` /
//!   `InfoGainReliableRobust` ([`abp_policy::InfoGainReliable`]: the ranking
//!   followed with the posterior mean probability that a contact of the trial
//!   is informative).
//! - `split: Session` (an option, [`ExploreSplit::Session`]): the test split's
//!   recordings halved in recorded order; unlabelled adaptation trials on the
//!   first half label their contacts with their own decisions, the
//!   `InfoGainSession*` policies rank actions with those rows (module
//!   `session`), and every policy replays the second half.
//!
//! Nothing here depends on one dataset: the action axis's name and unit come
//! from the manifest, the cap defaults to the number of actions.

mod calibration;
mod checks;
mod run;
mod session;
mod setup;
mod trials;

pub use calibration::{Calibration, calibration};
pub use run::{ExploreManifest, ExploreOutcome, ExploreRun, ExploreSetup, claim_explore_output};
pub(crate) use run::{explore_run, manifest};
pub use session::SessionSummary;
pub use setup::PerAction;
pub use trials::ExploreRow;

use abp_model::HistogramParams;
use serde::{Deserialize, Serialize};

use crate::source::DatasetSource;
use crate::{ExperimentError, Result};

/// The shipped palpation configuration (`crates/abp-experiment/configs/palpation.ron`).
const PALPATION: &str = include_str!("../../../configs/palpation.ron");

/// A policy of the exploration experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ExplorePolicy {
    /// Uniformly random actions (paper 002's passive modality).
    Random,
    /// [P002 Eqs. 7-9], today's reading (unvisited states novel).
    Intrinsic,
    /// [P002 Eqs. 7-9] read as progress (remembered interest sends the explorer back).
    IntrinsicProgress,
    /// Greedy expected entropy, cross-validated predictor.
    InfoGain,
    /// Expected entropy without repeats in a trial.
    InfoGainSpread,
    /// The best single action on the training split, repeated.
    BestFixed,
    /// A uniform draw among the `k` untaken actions of best expected gain
    /// ([`abp_policy::InfoGainRobust`]; `k` from the training split).
    InfoGainRobust,
    /// Greedy expected entropy under the tempered predictor (a likelihood
    /// exponent per action fitted by log-loss on the held-out training rows,
    /// [`abp_policy::fit_temperatures`]).
    InfoGainTempered,
    /// [`Self::InfoGainSpread`] under the tempered predictor.
    InfoGainTemperedSpread,
    /// [`Self::InfoGainRobust`] under the tempered predictor.
    InfoGainTemperedRobust,
    /// Greedy expected log-loss of the true class among untaken actions
    /// ([`abp_policy::LogLossActions`] with one candidate).
    LogLoss,
    /// Expected log-loss, a uniform draw among the `k` best untaken actions (`k` as `InfoGainRobust`).
    LogLossRobust,
    /// Expected log-loss on every other contact, a uniform draw among the
    /// untaken actions on the others (at most half of a trial on the predictor).
    LogLossMixed,
    /// [`Self::InfoGainRobust`] with `k` from the rule on rows held out in
    /// recording order (halves of each class's training contacts).
    InfoGainBlocked,
    /// Greedy expected entropy among untaken actions with the probability that the
    /// trial's contacts confirm the model, else a uniform draw among untaken actions
    /// ([`abp_policy::InfoGainConfirmed`] with one candidate).
    InfoGainConfirmed,
    /// [`Self::InfoGainConfirmed`] whose choice under the model is the uniform draw
    /// among the `k` best untaken actions (`k` as `InfoGainRobust`).
    InfoGainConfirmedRobust,
    /// Greedy expected entropy among untaken actions with the posterior mean
    /// probability that the trial's contacts are informative, else a uniform draw
    /// among untaken actions ([`abp_policy::InfoGainReliable`] with one candidate).
    InfoGainReliable,
    /// [`Self::InfoGainReliable`] whose trusted choice is the uniform draw among
    /// the `k` best untaken actions (`k` as `InfoGainRobust`).
    InfoGainReliableRobust,
    /// Greedy expected entropy whose predictor rows are the pseudo-labelled
    /// contacts of the session's adaptation trials (`split: Session` only;
    /// see [`ExploreSplit::Session`]).
    InfoGainSession,
    /// [`Self::InfoGainSpread`] with the session predictor.
    InfoGainSessionSpread,
    /// [`Self::InfoGainRobust`] with the session predictor, `k` by the same
    /// rule on the pseudo-labelled rows.
    InfoGainSessionRobust,
}

/// Which recordings the experiment fits and which it replays.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ExploreSplit {
    /// Fit on the training split, replay the test split (the default).
    #[default]
    Shipped,
    /// A split check that never reads the test split: fit on the first half of
    /// each class's training recordings (recorded order), replay the second half.
    TrainHalves,
    /// Session adaptation (issue 12, session 8; an option): fit on the training
    /// split; the test split's recordings of each (action, class) are divided in
    /// recorded order into an **adaptation** half (the first) and an
    /// **evaluation** half (the second). Every policy replays the evaluation
    /// half only; before the Monte Carlo, adaptation trials replay the
    /// adaptation half with random exploration without repeats, and their
    /// contacts, labelled by each trial's decision (never the true class),
    /// are the predictor rows of the `InfoGainSession*` policies. Uses
    /// unlabelled test-session recordings, disjoint from the evaluated ones.
    /// Adaptation trials (`adaptation_trials`, default by rule): as many as
    /// the adaptation half holds recordings, so that nearly every recording is
    /// replayed and labelled (a trial takes several contacts).
    Session,
}

impl ExplorePolicy {
    /// Name in tables and files.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::Intrinsic => "intrinsic",
            Self::IntrinsicProgress => "intrinsic-progress",
            Self::InfoGain => "info-gain",
            Self::InfoGainSpread => "info-gain-spread",
            Self::BestFixed => "best-fixed",
            Self::InfoGainRobust => "info-gain-robust",
            Self::InfoGainTempered => "info-gain-tempered",
            Self::InfoGainTemperedSpread => "info-gain-tempered-spread",
            Self::InfoGainTemperedRobust => "info-gain-tempered-robust",
            Self::LogLoss => "log-loss",
            Self::LogLossRobust => "log-loss-robust",
            Self::LogLossMixed => "log-loss-mixed",
            Self::InfoGainBlocked => "info-gain-blocked",
            Self::InfoGainConfirmed => "info-gain-confirmed",
            Self::InfoGainConfirmedRobust => "info-gain-confirmed-robust",
            Self::InfoGainReliable => "info-gain-reliable",
            Self::InfoGainReliableRobust => "info-gain-reliable-robust",
            Self::InfoGainSession => "info-gain-session",
            Self::InfoGainSessionSpread => "info-gain-session-spread",
            Self::InfoGainSessionRobust => "info-gain-session-robust",
        }
    }

    /// Whether the policy reads the threshold [P002 Eq. 8], so a trial serves one threshold only.
    pub fn reads_threshold(&self) -> bool {
        matches!(self, Self::Intrinsic | Self::IntrinsicProgress)
    }

    /// Whether the policy scores actions by expected information gain (so it is calibrated and checked for contacts).
    pub fn is_info_gain(&self) -> bool {
        matches!(
            self,
            Self::InfoGain
                | Self::InfoGainSpread
                | Self::InfoGainRobust
                | Self::InfoGainTempered
                | Self::InfoGainTemperedSpread
                | Self::InfoGainTemperedRobust
                | Self::LogLoss
                | Self::LogLossRobust
                | Self::LogLossMixed
                | Self::InfoGainBlocked
                | Self::InfoGainConfirmed
                | Self::InfoGainConfirmedRobust
                | Self::InfoGainReliable
                | Self::InfoGainReliableRobust
                | Self::InfoGainSession
                | Self::InfoGainSessionSpread
                | Self::InfoGainSessionRobust
        )
    }

    /// Whether the policy's predictor is the session one (`split: Session` only).
    pub fn is_session(&self) -> bool {
        matches!(
            self,
            Self::InfoGainSession | Self::InfoGainSessionSpread | Self::InfoGainSessionRobust
        )
    }

    /// Whether the policy's predictor is the tempered one.
    pub fn is_tempered(&self) -> bool {
        matches!(
            self,
            Self::InfoGainTempered | Self::InfoGainTemperedSpread | Self::InfoGainTemperedRobust
        )
    }

    fn key(&self) -> u64 {
        match self {
            Self::Random => 1,
            Self::Intrinsic => 2,
            Self::IntrinsicProgress => 3,
            Self::InfoGain => 4,
            Self::InfoGainSpread => 5,
            Self::BestFixed => 6,
            Self::InfoGainRobust => 7,
            Self::InfoGainTempered => 8,
            Self::InfoGainTemperedSpread => 9,
            Self::InfoGainTemperedRobust => 10,
            Self::LogLoss => 11,
            Self::LogLossRobust => 12,
            Self::LogLossMixed => 13,
            Self::InfoGainBlocked => 14,
            Self::InfoGainConfirmed => 15,
            Self::InfoGainConfirmedRobust => 16,
            Self::InfoGainReliable => 17,
            Self::InfoGainReliableRobust => 18,
            Self::InfoGainSession => 19,
            Self::InfoGainSessionSpread => 20,
            Self::InfoGainSessionRobust => 21,
        }
    }
}

/// The exploration experiment as written in a RON file (`Explore(...)`); every field is optional.
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `dataset` | `Builtin("palpation-phantom-2")` | a dataset with one location axis (the action): a folder under `datasets/` or `Dir("path")` | |
/// | `model` | `(epsilon: 1e-3)` | histograms [P002 Eqs. 2-3]; the hand experiment's design value, not tuned here | see `abp-model` |
/// | `theta` | `[0, 0.05, ..., 0.95, 0.999]` | belief thresholds [P002 Eq. 6] | each in `[0, 1]` |
/// | `policies` | all seven | policies compared | non-empty, distinct, `Random` among them |
/// | `initial` | `[]` | initial exploration, in the action axis's unit (`initial_deg` is an alias) | distinct values of the axis |
/// | `max_contacts` | `None` = number of actions | contact cap per trial | `>= 1` and `>=` the initial exploration |
/// | `trials` | `5000` | trials per policy and threshold | `>= 1` |
/// | `calibration_trials` | `1000` | information-gain trials whose predicted and realised entropy reductions are compared | `>= 0` |
/// | `seed` | `1` | run seed | any `u64` |
/// | `robust_candidates` | `None` = the rule [`abp_policy::plausibly_best_count`] on the training split | `InfoGainRobust`'s `k` | `>= 1` |
/// | `split` | `Shipped` | `Shipped` (fit train, replay test), `TrainHalves` (fit the first half of the training split, replay the second; a check that never reads the test split) or `Session` (fit train; adapt on the first half of the test split, unlabelled; replay the second) | |
/// | `adaptation_trials` | `None` = as many as the adaptation half holds recordings | adaptation trials of `split: Session` | `>= 1` |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExploreConfig {
    /// The dataset.
    pub dataset: DatasetSource,
    /// Histogram options.
    pub model: HistogramParams,
    /// Belief thresholds.
    pub theta: Vec<f64>,
    /// Policies compared.
    pub policies: Vec<ExplorePolicy>,
    /// Initial exploration, in the action axis's unit.
    #[serde(alias = "initial_deg")]
    pub initial: Vec<f64>,
    /// Contact cap (default: the number of actions).
    pub max_contacts: Option<u32>,
    /// Trials per policy and threshold.
    pub trials: usize,
    /// Calibration trials.
    pub calibration_trials: usize,
    /// Run seed.
    pub seed: u64,
    /// `InfoGainRobust`'s number of candidates (default: the training-split rule).
    pub robust_candidates: Option<usize>,
    /// Which recordings are fitted and which replayed.
    pub split: ExploreSplit,
    /// Adaptation trials of `split: Session` (default: the rule in [`ExploreSplit::Session`]).
    /// Not written when unset, so manifests of runs without it are unchanged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adaptation_trials: Option<usize>,
}

impl Default for ExploreConfig {
    fn default() -> Self {
        Self {
            dataset: DatasetSource::Builtin("palpation-phantom-2".into()),
            model: HistogramParams {
                epsilon: 1e-3,
                ..HistogramParams::default()
            },
            theta: crate::experiments::hand::hand_thresholds(),
            policies: vec![
                ExplorePolicy::Random,
                ExplorePolicy::Intrinsic,
                ExplorePolicy::IntrinsicProgress,
                ExplorePolicy::InfoGain,
                ExplorePolicy::InfoGainSpread,
                ExplorePolicy::InfoGainRobust,
                ExplorePolicy::BestFixed,
            ],
            initial: Vec::new(),
            max_contacts: None,
            trials: 5000,
            calibration_trials: 1000,
            seed: 1,
            robust_candidates: None,
            split: ExploreSplit::Shipped,
            adaptation_trials: None,
        }
    }
}

/// The `Explore(...)` wrapper of a RON config file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ExploreFile {
    /// The exploration experiment.
    Explore(ExploreConfig),
}

impl ExploreConfig {
    /// The shipped palpation configuration.
    pub fn palpation() -> Result<Self> {
        Self::from_ron(PALPATION, std::path::Path::new("configs/palpation.ron"))
    }

    /// Parses an `Explore(...)` RON text; `file` names it in errors.
    pub fn from_ron(text: &str, file: &std::path::Path) -> Result<Self> {
        let parsed: ExploreFile = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES)
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(text)
            .map_err(|e| ExperimentError::ConfigParse {
                file: file.to_path_buf(),
                reason: e.to_string(),
            })?;
        let ExploreFile::Explore(c) = parsed;
        Ok(c)
    }
}

/// Whether `text` is an `Explore(...)` config (rather than a `SweepFile`).
/// Leading `//` comment lines and blank lines are skipped.
pub fn is_explore(text: &str) -> bool {
    text.lines()
        .map(str::trim_start)
        .find(|l| !l.is_empty() && !l.starts_with("//"))
        .is_some_and(|l| l.starts_with("Explore"))
}
