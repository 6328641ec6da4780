//! The Barrett-hand object-exploration experiments of paper 002 (Secs. 2.3-3,
//! Figs. 6-9): a hand grasps an object at wrist orientations it chooses and
//! accumulates evidence until its belief about the object exceeds a threshold.
//!
//! # Model and belief
//!
//! - **The 'where' is known.** The orientation of each grasp is the action the
//!   policy chose, so the belief is over the objects only: an identity-only
//!   class space ([`HandModel::belief_space`], `ClassSpace::identity_only`),
//!   uniform at the start of a trial [P002 Eq. 1], updated by Bayes'
//!   rule with each grasp [P002 Eqs. 4-5]; a trial stops once the largest
//!   posterior exceeds the threshold and decides the MAP object [P002 Eq. 6].
//! - **Measurement model** ([`ObjectModel`]). Default `PerOrientation`: the
//!   histogram model of `abp-model` [P002 Eqs. 2-3] is trained on the
//!   hand data set's joint (orientation, object) classes, and a grasp at
//!   orientation `o` is scored with the 6 object entries of its joint
//!   log-likelihood row at location `o`. Option `PerObject`: one histogram set
//!   per object trained on every orientation pooled ([P002 Eqs. 2-3] read
//!   literally, classes = objects).
//! - **Information-gain predictor** ([`build_predictor`]): for each orientation
//!   `o` and object `i`, the predictor holds the object log-likelihood rows of
//!   grasps of `(o, i)`: the training grasp (the training split has one per
//!   class) and, by default, 4 more synthesised by the hand simulator on a seed
//!   stream of their own ([`resimulate`]; never the test split), so `K = 5`.
//!   The training row is scored by the histograms it helped build and is
//!   over-confident; the re-simulated rows are held out. The measurement model
//!   itself is trained on the training split only, for every policy.
//! - A model trained on another object set than the test data (the data set's
//!   test split, or the live hand's objects) is an error naming the first
//!   difference ([`check_object_set`]).
//!
//! # Experiments
//!
//! 1. **Simulated environment** (Figs. 6-7): the test split replayed by an
//!    `abp_sim::ReplayHand`; each trial draws an object uniformly, each grasp a
//!    recorded test grasp of (orientation, object). Random exploration and
//!    information gain do not read the threshold, so one trial serves every
//!    threshold exactly; intrinsic motivation's prediction error
//!    `E(t) = max P - theta` [P002 Eq. 8] does, so it runs each threshold separately.
//! 2. **Live hand** (Figs. 8-9, the paper's "real environment"): every object
//!    explored `repeats` times per policy and threshold, each grasp synthesised
//!    anew by `abp_sim::HandSim` (fresh noise and placement jitter every grasp).
//!
//! Every trial starts with the same initial exploration (default: 0, 120 and
//! 240 degrees, before the stop rule applies), then follows the policy; it is
//! capped at 30 grasps (the number of orientations). `run_hand_sweep` writes
//! `manifest.ron`, one file per finished part under `parts/` (`--resume` skips
//! them), `results.csv`, `confusion.csv`, the figures and `report.html`
//! (`crate::sweeps::hand`, drawn by `crate::reports::hand`).

mod checks;
mod config;
mod environment;
mod live_setting;
mod montecarlo;
mod policy;
mod predictor;
mod results;
mod sweep;

pub use abp_loop::{
    ActionDecision as HandDecision, ActionEnvironment as HandEnvironment, ActionModel as HandModel,
    ActionModelKind as ObjectModel, EpisodeLimits, LiveHandEnvironment, check_object_set,
    run_action_episode as run_hand_episode,
};
pub use checks::hand_checks;
pub(crate) use checks::hand_effects;
pub use config::{
    HandSweepConfig, InfoGainConfig, IntrinsicConfig, LiveConfig, LiveSetting, ResolvedHandSweep,
    SimulatedConfig, hand_thresholds, initial_classes, orientation_axis,
};
pub use environment::ReplayHandEnvironment;
pub use montecarlo::{
    HandBlock, HandEnvironmentKind, HandSetup, HandStats, LiveHand, ReplaySplit, replay_object,
    run_live, run_simulated,
};
pub use policy::{HandPolicy, PolicyFactory};
pub use predictor::{build_predictor, resimulate};
pub use results::HandResults;
pub use sweep::{
    HandManifest, HandOutcome, HandTimings, PreparedHand, hand_predictor, hand_setup, prepare_hand,
};
pub(crate) use sweep::{HandSweep, prepare_hand_sweep};
