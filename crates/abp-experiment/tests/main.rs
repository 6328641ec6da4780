//! The integration tests of abp-experiment, one binary so that plotters, faer
//! and rayon are linked once (`autotests = false` in Cargo.toml: a new test
//! file is a module here, not a binary of its own).

mod common;
mod dataset_report;
mod evidence;
mod hand;
mod hand_any_dataset;
mod montecarlo;
mod output_folder;
mod rl;
mod shards;
mod sweep;
