//! The hand sweep over several recordings and run seeds: one ordinary sweep
//! folder per run under `<out>/runs/`, then the evidence report. A recording
//! other than the shipped one is the `hand-6` recipe rebuilt with another seed
//! (other test grasps); the live hand keeps the recipe's simulator parameters.

use abp_sim::{Recipe, Simulator};

use super::checks::hand_effects;
use super::{HandSweepConfig, LiveConfig, LiveSetting, run_hand_sweep};
use crate::Result;
use crate::evidence::{
    EvidenceOutcome, RepeatPlan, RunEvidence, plan_runs, recordings, write_evidence,
};
use crate::observer::SweepObserver;
use crate::runner::SweepOptions;
use crate::source::DatasetSource;

/// Runs the hand sweep `config` over `plan` and writes the evidence report into
/// `options.out` (each run in `options.out/runs/<recording>-<run seed>/`).
pub fn run_hand_repeats(
    config: &HandSweepConfig,
    options: &SweepOptions,
    plan: RepeatPlan,
    observer: &dyn SweepObserver,
) -> Result<EvidenceOutcome> {
    plan.check()?;
    if options.shard.is_some() {
        return Err(crate::ExperimentError::Unsupported {
            what: "--shard with --recordings or --repeats".into(),
        });
    }
    let sources = recordings(&config.dataset, plan.recordings, &options.datasets_root)?;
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
    for (key, source) in plan_runs(plan, &sources, config.seed) {
        let mut c = config.clone();
        if matches!(source, DatasetSource::Dir(_))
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
        c.dataset = source;
        c.seed = key.run_seed;
        let dir = options.out.join("runs").join(key.folder());
        let opts = SweepOptions {
            out: dir.clone(),
            ..options.clone()
        };
        let outcome = run_hand_sweep(&c, &opts, observer)?;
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
    let seeds: Vec<String> = sources
        .iter()
        .map(|(_, s)| s.map_or("folder".into(), |s| s.to_string()))
        .collect();
    let intro = format!(
        "Paper 002's findings over {} simulated recording(s) (recipe seeds {}; the first is the shipped one) x {} \
         run seed(s) from {}. Each run's own report is in its folder under runs/.",
        plan.recordings,
        seeds.join(", "),
        plan.repeats,
        config.seed,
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
