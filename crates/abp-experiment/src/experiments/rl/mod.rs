//! The reinforcement-learning experiments of paper 001 (Sec. II-A [P001 Eqs. 6-10],
//! Sec. III, Figs. 4-7): active perception whose decision threshold and fixation
//! point are learnt by a multi-armed bandit, plus a comparison of every learner
//! of `abp-bandit` by cumulative regret.
//!
//! `run_rl_sweep` (`crate::sweeps::rl`) writes one output folder:
//! `manifest.ron`, one file per finished part under `parts/` (the brute-force map, the learning run, each
//! (learner, ratio) block of repeats; `--resume` skips those already there),
//! CSV tables, SVG figures and `report.html` with the check table.

pub(crate) mod aggregate;
mod arms;
mod brute_force;
mod checks;
pub(crate) mod config;
pub(crate) mod learning;
mod sweep;

pub use arms::ArmSet;
pub use brute_force::{
    BruteForce, BruteForceMap, BruteForceParams, FixedArmRun, Optimum, run_brute_force,
};
pub use brute_force::{HeldOutOptimum, held_out_optimum, run_brute_force_half};
pub use checks::rl_checks;
pub(crate) use checks::rl_effects;
pub use config::{
    BruteForceConfig, ComparisonConfig, FixationSet, LearningRunConfig, ResolvedLearningRun,
    ResolvedLearningSet, ResolvedRlSweep, RiskRatios, RiskSweepConfig, RlSweepConfig,
    default_learners, rl_thresholds,
};
pub use learning::{
    BlockParams, LearningBlock, PerceptionBandit, PullOutcome, RunSummary, Trace,
    regret_checkpoints, run_block, run_learner,
};
pub use sweep::{LearningRunPart, RlManifest, RlOutcome, RlPart, RlResults, RlTimings};
pub(crate) use sweep::{RlSweep, prepare_rl};
