#![doc = include_str!("../README.md")]

pub mod config;
pub mod dataset_report;
mod environment;
mod error;
pub mod evidence;
pub mod evidence_stats;
pub mod explore;
pub mod figures;
pub mod hand;
pub mod import;
mod likelihood_table;
pub mod limits;
pub mod montecarlo;
mod observer;
pub mod output;
mod pool;
mod prepare;
pub mod report;
mod results;
pub mod rl;
pub mod runner;
pub mod solid;
mod source;
mod stats;
mod steering;
pub mod sweep_file;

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
