//! The hand sweep of paper 002 end to end: the experiment
//! ([`crate::experiments::hand`]) on the runner, published by
//! [`crate::reports::hand`]; shard merge and the repeated-runs evidence report.

mod repeats;

pub use repeats::run_hand_repeats;

use std::path::{Path, PathBuf};

use crate::Result;
use crate::check::Check;
use crate::experiments::hand::{
    HandManifest, HandOutcome, HandResults, HandSweep, HandSweepConfig, prepare_hand_sweep,
};
use crate::observer::SweepObserver;
use crate::output::OutputDir;
use crate::reports::hand::write_hand;
use crate::runner::{Publish, SweepOptions, merge_sweep, run_sweep};

impl Publish for HandSweep {
    fn publish(
        out: &OutputDir,
        manifest: &HandManifest,
        results: &HandResults,
        _phases: &mut Vec<(&'static str, f64)>,
    ) -> Result<Vec<Check>> {
        write_hand(out, manifest, results)
    }
}

/// Runs (or resumes, or runs one shard of) the hand sweep of paper 002 and
/// writes its output folder.
///
/// Progress: `observer.planned(1, n)` announces the `n` trials still to run,
/// `trial_done` fires once per trial, `started` / `skipped` / `finished` once per
/// part.
pub fn run_hand_sweep(
    config: &HandSweepConfig,
    options: &SweepOptions,
    observer: &dyn SweepObserver,
) -> Result<HandOutcome> {
    options.check()?;
    let (sweep, manifest) = prepare_hand_sweep(config, options)?;
    let run = run_sweep(sweep, manifest, options, observer, Vec::new())?;
    let (results, checks) = match run.finished {
        Some(f) => (Some(f.results), f.checks),
        None => (None, Vec::new()),
    };
    Ok(HandOutcome {
        out: options.out.clone(),
        timings: run.manifest.timings,
        results,
        checks,
        skipped: run.skipped,
    })
}

/// Merges shard folders of one hand sweep into `out` ([`crate::runner::merge_sweep`]).
pub fn merge_hand(shards: &[PathBuf], out: &Path, force: bool) -> Result<HandOutcome> {
    let merged = merge_sweep::<HandSweep>(shards, out, force)?;
    Ok(HandOutcome {
        out: out.to_path_buf(),
        timings: merged.manifest.timings,
        results: Some(merged.finished.results),
        checks: merged.finished.checks,
        skipped: 0,
    })
}
