#![doc = include_str!("../README.md")]

pub mod check;
mod environment;
mod error;
pub mod evidence;
pub mod evidence_stats;
pub mod experiments;
pub mod import;
mod likelihood_table;
pub mod limits;
pub mod montecarlo;
mod observer;
pub mod output;
pub mod parts_manifest;
mod pool;
mod prepare;
pub mod reports;
mod results;
pub mod runner;
mod source;
mod stats;
mod steering;
pub mod sweep_file;
pub mod sweeps;

pub use abp_loop::{
    Decision, Environment, EpisodeScratch, Evidence, Step, TapperEnvironment, run_episode,
};
pub use abp_model::held_out_rows;
pub use environment::ReplayEnvironment;
pub use error::{ExperimentError, Result};
pub use likelihood_table::LikelihoodTable;
pub use observer::{Silent, SweepObserver};
pub use prepare::{Prepared, builtin_dir, prepare_replay, resolve_dataset};
pub use results::{per_location_csv, results_csv};
pub use stats::MeanSe;

/// Sweep configurations, as front ends (`cargo xtask sweep`, `abp.run_sweep`)
/// name them: RON files that deserialize into typed, validated structs.
///
/// Every field is optional; an absent field takes the paper's default for the
/// dataset at hand (see `docs/experiments.md` for the reference table). Values a
/// dataset cannot honour (a fixation point on a dataset without location axes,
/// a threshold outside `[0, 1]`) are rejected with an error naming the field.
///
/// This module only gathers names: each sweep's configuration lives with its
/// experiment (`experiments::{solid, rl, hand}`), the shared pieces in a leaf
/// module (`source`), the file-level `SweepFile` above them (`sweep_file`).
/// Code of the crate names the modules themselves, not this one.
pub mod config {
    pub use crate::experiments::solid::config::{
        ResolvedSolidSweep, SOLID_EPSILON, SolidSweepConfig, check_fixation, default_fixation,
    };
    pub use crate::source::{DatasetSource, paper_thresholds};
    pub use crate::steering::Steering;
    pub use crate::sweep_file::SweepFile;
}

/// The SOLID sweep of paper 000: the experiment ([`experiments::solid`]) and its
/// entry points ([`sweeps::solid`]: run, merge, repeats), under one name.
pub mod solid {
    pub use crate::experiments::solid::*;
    pub use crate::sweeps::solid::*;
}

/// The RL sweep of paper 001: the experiment ([`experiments::rl`]) and its entry
/// points ([`sweeps::rl`]: run, merge, repeats), under one name.
pub mod rl {
    pub use crate::experiments::rl::*;
    pub use crate::sweeps::rl::*;
}

/// The hand sweep of paper 002: the experiment ([`experiments::hand`]), its
/// entry points ([`sweeps::hand`]: run, merge, repeats) and the hand report's
/// colours ([`reports::hand`]), under one name.
pub mod hand {
    pub use crate::experiments::hand::*;
    pub use crate::reports::hand::{CONFUSION_THETA, policy_colour};
    pub use crate::sweeps::hand::*;
}

/// The palpation explorer (paper 002 without a simulator): the experiment
/// ([`experiments::explore`]) and its entry points ([`sweeps::palpation`]).
pub mod explore {
    pub use crate::experiments::explore::*;
    pub use crate::sweeps::palpation::*;
}

/// The dataset report (`cargo xtask dataset report`): [`reports::dataset`].
pub mod dataset_report {
    pub use crate::reports::dataset::*;
}
