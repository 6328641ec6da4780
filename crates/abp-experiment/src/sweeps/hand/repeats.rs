//! The hand sweep over several recordings and run seeds: one ordinary sweep
//! folder per run under `<out>/runs/`, then the evidence report. A recording
//! other than the shipped one is the `hand-6` recipe rebuilt with another seed
//! (other test grasps); the live hand keeps the recipe's simulator parameters.

use abp_sim::{Recipe, Simulator};

use super::run_hand_sweep;
use crate::Result;
use crate::evidence::{EvidenceOutcome, RepeatPlan, RunEvidence};
use crate::experiments::hand::{HandSweepConfig, LiveConfig, LiveSetting, hand_effects};
use crate::observer::SweepObserver;
use crate::reports::evidence::write_evidence;
use crate::runner::SweepOptions;
use crate::source::DatasetSource;
use crate::sweeps::plan::planned_runs;

/// Runs the hand sweep `config` over `plan` and writes the evidence report into
/// `options.out` (each run in `options.out/runs/<recording>-<run seed>/`).
pub fn run_hand_repeats(
    config: &HandSweepConfig,
    options: &SweepOptions,
    plan: RepeatPlan,
    observer: &dyn SweepObserver,
) -> Result<EvidenceOutcome> {
    let (planned, seeds) = planned_runs(plan, &config.dataset, config.seed, options)?;
    // A rebuilt recording is a folder: give its live hand the recipe's simulator,
    // as the built-in source gets by default.
    let recipe_live = match &config.dataset {
        DatasetSource::Builtin(name) => match Recipe::builtin(name)?.simulator {
            Simulator::Hand(p) => Some(p),
            Simulator::Tapper(_) => None,
        },
        DatasetSource::Dir(_) => None,
    };
    let mut runs = Vec::new();
    let mut seconds = 0.0;
    for run in planned {
        let mut c = config.clone();
        if matches!(run.source, DatasetSource::Dir(_))
            && let Some(sim) = &recipe_live
        {
            match &mut c.live {
                LiveSetting::Off => {}
                LiveSetting::On(l) => {
                    if l.simulator.is_none() {
                        l.simulator = Some(sim.clone());
                    }
                }
                auto @ LiveSetting::Auto => {
                    *auto = LiveSetting::On(LiveConfig {
                        simulator: Some(sim.clone()),
                        ..LiveConfig::default()
                    });
                }
            }
        }
        c.dataset = run.source;
        c.seed = run.key.run_seed;
        let (key, dir) = (run.key, run.dir);
        let outcome = run_hand_sweep(&c, &run.options, observer)?;
        let t = &outcome.timings;
        seconds += [t.simulated_s, t.live_s].iter().flatten().sum::<f64>();
        let results = outcome
            .results
            .as_ref()
            .ok_or_else(|| crate::ExperimentError::Internal {
                what: "an unsharded hand run without results".into(),
            })?;
        runs.push(RunEvidence {
            effects: hand_effects(results),
            key,
            dir,
            checks: outcome.checks,
        });
    }
    let intro = format!(
        "Paper 002's findings over {} simulated recording(s) (recipe seeds {}; the first is the shipped one) x {} \
         run seed(s) from {}. Each run's own report is in its folder under runs/.",
        plan.recordings, seeds, plan.repeats, config.seed,
    );
    write_evidence(
        &options.out,
        "abp hand sweep over recordings and run seeds",
        &intro,
        runs,
        seconds,
        |_| {},
    )
}
