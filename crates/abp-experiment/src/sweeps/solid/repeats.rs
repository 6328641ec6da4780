//! The SOLID sweep over several recordings and run seeds: one ordinary sweep
//! folder per run under `<out>/runs/`, then the evidence report (each finding's
//! k of K x R and its pooled effect sizes, the acuities of paper 000 Fig. 6 over
//! the runs beside the paper's).

use super::run_solid_sweep;
use crate::Result;
use crate::evidence::{EvidenceOutcome, RepeatPlan, RunEvidence};
use crate::experiments::solid::config::SolidSweepConfig;
use crate::experiments::solid::{SolidManifest, paper, solid_effects};
use crate::observer::SweepObserver;
use crate::output::{OutputDir, read_ron};
use crate::reports::evidence::write_evidence;
use crate::reports::solid::report_acuities;
use crate::runner::SweepOptions;
use crate::sweeps::plan::planned_runs;

/// Runs the SOLID sweep `config` over `plan` (recordings x run seeds) and writes
/// the evidence report into `options.out`; each run's own folder is
/// `options.out/runs/<recording>-<run seed>/` (resumable with `options.resume`).
pub fn run_solid_repeats(
    config: &SolidSweepConfig,
    options: &SweepOptions,
    plan: RepeatPlan,
    observer: &dyn SweepObserver,
) -> Result<EvidenceOutcome> {
    let (planned, seeds) = planned_runs(plan, &config.dataset, config.seed.unwrap_or(1), options)?;
    let mut runs = Vec::new();
    let mut acuities = Vec::new();
    let mut monte_carlo_s = 0.0;
    let mut trials = 0;
    for run in planned {
        let mut c = config.clone();
        c.dataset = run.source;
        c.seed = Some(run.key.run_seed);
        let (key, dir) = (run.key, run.dir);
        let outcome = run_solid_sweep(&c, &run.options, observer)?;
        monte_carlo_s += outcome.monte_carlo_s;
        let manifest: SolidManifest = read_ron(&OutputDir::new(&dir).manifest())?;
        trials = manifest.config.trials;
        if let Some(a) = paper::acuities(&manifest.space, &outcome.results) {
            acuities.push(a);
        }
        runs.push(RunEvidence {
            effects: solid_effects(&manifest.space, &outcome.results),
            key,
            dir,
            checks: outcome.checks,
        });
    }
    let intro = format!(
        "Paper 000's findings over {} simulated recording(s) of the data set (recipe seeds {}; the first is the \
         shipped one) x {} run seed(s) from {}, {trials} trials per configuration. Each run's own report is in \
         its folder under runs/.",
        plan.recordings,
        seeds,
        plan.repeats,
        config.seed.unwrap_or(1),
    );
    write_evidence(
        &options.out,
        "abp SOLID sweep over recordings and run seeds",
        &intro,
        runs,
        monte_carlo_s,
        |report| {
            if !acuities.is_empty() {
                report_acuities(report, &acuities);
            }
        },
    )
}
