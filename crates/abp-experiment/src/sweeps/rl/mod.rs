//! The RL sweep of paper 001 end to end: the experiment
//! ([`crate::experiments::rl`]) on the runner, published by
//! [`crate::reports::rl`]; shard merge and the repeated-runs evidence report.

mod repeats;

pub use repeats::run_rl_repeats;

use std::path::{Path, PathBuf};

use crate::Result;
use crate::check::Check;
use crate::experiments::rl::{
    RlManifest, RlOutcome, RlResults, RlSweep, RlSweepConfig, prepare_rl,
};
use crate::observer::SweepObserver;
use crate::output::OutputDir;
use crate::reports::rl::write_rl;
use crate::runner::{Publish, SweepOptions, merge_sweep, run_sweep};

impl Publish for RlSweep {
    fn publish(
        out: &OutputDir,
        manifest: &RlManifest,
        results: &RlResults,
        _phases: &mut Vec<(&'static str, f64)>,
    ) -> Result<Vec<Check>> {
        write_rl(out, manifest, results)
    }
}

/// Runs (or resumes, or runs one shard of) the RL sweep of paper 001 and writes
/// its output folder.
///
/// Progress: `observer.planned(1, n)` announces the `n` episodes still to run
/// (parts differ in size, so they are counted in episodes), `trial_done` fires
/// once per episode, and `started` / `skipped` / `finished` once per part
/// (index 0 the brute-force map, 1 the learning run, then the risk-sweep
/// blocks, then the comparison blocks). Every shard computes the brute-force
/// map (the learners are scored against it) and its first half.
pub fn run_rl_sweep(
    config: &RlSweepConfig,
    options: &SweepOptions,
    observer: &dyn SweepObserver,
) -> Result<RlOutcome> {
    options.check()?;
    let (sweep, manifest) = prepare_rl(config, options)?;
    let run = run_sweep(sweep, manifest, options, observer, Vec::new())?;
    let (results, checks) = match run.finished {
        Some(f) => (Some(f.results), f.checks),
        None => (None, Vec::new()),
    };
    Ok(RlOutcome {
        out: options.out.clone(),
        timings: run.manifest.timings,
        results,
        checks,
        skipped: run.skipped,
    })
}

/// Merges shard folders of one RL sweep into `out` ([`crate::runner::merge_sweep`]).
pub fn merge_rl(shards: &[PathBuf], out: &Path, force: bool) -> Result<RlOutcome> {
    let merged = merge_sweep::<RlSweep>(shards, out, force)?;
    Ok(RlOutcome {
        out: out.to_path_buf(),
        timings: merged.manifest.timings,
        results: Some(merged.finished.results),
        checks: merged.finished.checks,
        skipped: 0,
    })
}
