//! What the repeated-runs entry points (`run_*_repeats`) share: the plan's
//! checks, the recordings, each run's folder and options, and the recipe seeds
//! their evidence report names.

use std::path::PathBuf;

use crate::evidence::{RepeatPlan, RunKey, plan_runs, recordings};
use crate::runner::SweepOptions;
use crate::source::DatasetSource;
use crate::{ExperimentError, Result};

/// One run of a plan: its key, its data source, its folder and its options.
pub(crate) struct PlannedRun {
    pub(crate) key: RunKey,
    pub(crate) source: DatasetSource,
    pub(crate) dir: PathBuf,
    pub(crate) options: SweepOptions,
}

/// The runs of `plan` over `dataset` (run seeds from `seed`), each in its own
/// folder under `<options.out>/runs/`, and the recipe seeds of the recordings
/// (`"folder"` for a data set folder), comma-separated.
pub(crate) fn planned_runs(
    plan: RepeatPlan,
    dataset: &DatasetSource,
    seed: u64,
    options: &SweepOptions,
) -> Result<(Vec<PlannedRun>, String)> {
    plan.check()?;
    if options.shard.is_some() {
        return Err(ExperimentError::Unsupported {
            what: "--shard with --recordings or --repeats".into(),
        });
    }
    let sources = recordings(dataset, plan.recordings, &options.datasets_root)?;
    let runs = plan_runs(plan, &sources, seed)
        .into_iter()
        .map(|(key, source)| {
            let dir = options.out.join("runs").join(key.folder());
            PlannedRun {
                options: SweepOptions {
                    out: dir.clone(),
                    ..options.clone()
                },
                key,
                source,
                dir,
            }
        })
        .collect();
    let seeds: Vec<String> = sources
        .iter()
        .map(|(_, s)| s.map_or("folder".into(), |s| s.to_string()))
        .collect();
    Ok((runs, seeds.join(", ")))
}
