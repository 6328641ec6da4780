//! The RL sweep over several recordings and run seeds: one ordinary sweep folder
//! per run under `<out>/runs/`, then the evidence report (each finding's k of
//! K x R, finding 3's "within 5 %" share with its interval over the runs, the
//! split-half correction of the brute-force optimum).

use super::run_rl_sweep;
use crate::Result;
use crate::evidence::{EvidenceOutcome, RepeatPlan, RunEvidence};
use crate::experiments::rl::{RlManifest, RlSweepConfig, rl_effects};
use crate::observer::SweepObserver;
use crate::output::{OutputDir, read_ron};
use crate::reports::evidence::write_evidence;
use crate::runner::SweepOptions;
use crate::sweeps::plan::planned_runs;

/// Runs the RL sweep `config` over `plan` and writes the evidence report into
/// `options.out` (each run in `options.out/runs/<recording>-<run seed>/`).
pub fn run_rl_repeats(
    config: &RlSweepConfig,
    options: &SweepOptions,
    plan: RepeatPlan,
    observer: &dyn SweepObserver,
) -> Result<EvidenceOutcome> {
    let (planned, seeds) = planned_runs(plan, &config.dataset, config.seed, options)?;
    let mut runs = Vec::new();
    let mut seconds = 0.0;
    for run in planned {
        let mut c = config.clone();
        c.dataset = run.source;
        c.seed = run.key.run_seed;
        let (key, dir) = (run.key, run.dir);
        let outcome = run_rl_sweep(&c, &run.options, observer)?;
        let t = &outcome.timings;
        seconds += [
            t.brute_force_s,
            t.learning_run_s,
            t.risk_sweep_s,
            t.comparison_s,
        ]
        .iter()
        .flatten()
        .sum::<f64>();
        let manifest: RlManifest = read_ron(&OutputDir::new(&dir).manifest())?;
        let results = outcome
            .results
            .as_ref()
            .ok_or_else(|| crate::ExperimentError::Internal {
                what: "an unsharded RL run without results".into(),
            })?;
        runs.push(RunEvidence {
            effects: rl_effects(&manifest.space, &manifest.config, results),
            key,
            dir,
            checks: outcome.checks,
        });
    }
    let intro = format!(
        "Paper 001's findings over {} simulated recording(s) (recipe seeds {}; the first is the shipped one) x {} \
         run seed(s) from {}. Checks 3 and 4 compare learnt rewards with the brute-force optimum chosen on half \
         of its episodes and scored on the other half; the in-sample optimum (the best of the map's noisy means) \
         is biased upwards by the split-half correction shown. Each run's own report is in its folder under runs/.",
        plan.recordings, seeds, plan.repeats, config.seed,
    );
    write_evidence(
        &options.out,
        "abp RL sweep over recordings and run seeds",
        &intro,
        runs,
        seconds,
        |_| {},
    )
}
