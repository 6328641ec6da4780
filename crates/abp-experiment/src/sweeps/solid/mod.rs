//! The SOLID sweep of paper 000 end to end: the experiment
//! ([`crate::experiments::solid`]) on the runner, published by
//! [`crate::reports::solid`]; shard merge and the repeated-runs evidence report.

mod repeats;

pub use repeats::run_solid_repeats;

use std::path::{Path, PathBuf};

use crate::Result;
use crate::check::Check;
use crate::experiments::solid::config::SolidSweepConfig;
use crate::experiments::solid::{SolidManifest, SolidOutcome, SolidSweep, prepare_solid};
use crate::montecarlo::SteeringResult;
use crate::observer::SweepObserver;
use crate::output::OutputDir;
use crate::reports::solid::write_solid;
use crate::runner::{Publish, SweepOptions, merge_sweep, run_sweep};

impl Publish for SolidSweep {
    fn publish(
        out: &OutputDir,
        manifest: &SolidManifest,
        results: &Vec<SteeringResult>,
        phases: &mut Vec<(&'static str, f64)>,
    ) -> Result<Vec<Check>> {
        write_solid(out, manifest, results, phases)
    }
}

/// Runs (or resumes, or runs one shard of) a SOLID sweep and writes its output folder.
pub fn run_solid_sweep(
    config: &SolidSweepConfig,
    options: &SweepOptions,
    observer: &dyn SweepObserver,
) -> Result<SolidOutcome> {
    options.check()?;
    let (sweep, manifest, phases) = prepare_solid(config, options)?;
    let run = run_sweep(sweep, manifest, options, observer, phases)?;
    let (results, checks) = match run.finished {
        Some(f) => (f.results, f.checks),
        None => (Vec::new(), Vec::new()),
    };
    Ok(SolidOutcome {
        out: options.out.clone(),
        results,
        checks,
        monte_carlo_s: run.manifest.timings.monte_carlo_s,
        phases: run.phases,
    })
}

/// Merges shard folders of one SOLID sweep into `out`, giving the same tables
/// and figures as an unsharded run ([`crate::runner::merge_sweep`]).
pub fn merge_solid(shards: &[PathBuf], out: &Path, force: bool) -> Result<SolidOutcome> {
    let merged = merge_sweep::<SolidSweep>(shards, out, force)?;
    Ok(SolidOutcome {
        out: out.to_path_buf(),
        monte_carlo_s: merged.manifest.timings.monte_carlo_s,
        results: merged.finished.results,
        checks: merged.finished.checks,
        phases: Vec::new(),
    })
}
