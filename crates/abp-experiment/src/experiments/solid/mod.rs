//! The SOLID sweep of paper 000 Secs. IV-V: every steering configuration
//! (passive, weakly active, fully active, fully active with noise) times every
//! identity threshold, by Monte Carlo over the replay virtual environment.

mod checks;
pub(crate) mod config;
pub(crate) mod paper;

pub use checks::solid_checks;
pub(crate) use checks::solid_effects;

use std::path::PathBuf;
use std::time::Instant;

use abp_core::ClassSpace;
use serde::{Deserialize, Serialize};

use crate::Result;
use crate::check::Check;
use crate::experiments::solid::config::{ResolvedSolidSweep, SolidSweepConfig};
use crate::montecarlo::{MonteCarloParams, ReplaySetup, SteeringResult, run_steering_observed};
use crate::observer::SweepObserver;
use crate::output::{RunIdentity, Shard, SweepIdentity};
use crate::prepare::{prepare_replay, resolve_dataset};
use crate::runner::{PartSpec, RunTimes, Sweep, SweepManifest};
use crate::steering::Steering;

pub use crate::runner::SweepOptions;

/// Wall-clock figures of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Reading the dataset, training, likelihood matrix (s).
    pub prepare_s: f64,
    /// Per configuration (s), `None` where not run by this folder's runs.
    pub configs_s: Vec<Option<f64>>,
    /// Monte Carlo total of the last run (s).
    pub monte_carlo_s: f64,
}

/// `manifest.ron` of a SOLID sweep folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidManifest {
    /// Always `"solid"`.
    pub kind: String,
    /// The resolved configuration.
    pub config: ResolvedSolidSweep,
    /// The class space of the dataset.
    pub space: ClassSpace,
    /// Dataset folder used.
    pub dataset_dir: PathBuf,
    /// Dataset content checksum.
    pub dataset_checksum: String,
    /// Source revision, when known.
    pub git_revision: Option<String>,
    /// Shard this folder holds (`None`: all configurations).
    pub shard: Option<Shard>,
    /// Timings.
    pub timings: Timings,
}

impl SweepIdentity for SolidManifest {
    fn identity(&self) -> Result<RunIdentity> {
        RunIdentity::new(&self.kind, &self.config, &self.dataset_checksum, self.shard)
    }
}

/// What a finished sweep returns.
#[derive(Debug, Clone)]
pub struct SolidOutcome {
    /// The output folder.
    pub out: PathBuf,
    /// Results of every configuration (empty when only a shard ran).
    pub results: Vec<SteeringResult>,
    /// The checks of the paper's findings (empty when only a shard ran).
    pub checks: Vec<Check>,
    /// Seconds of Monte Carlo in this run.
    pub monte_carlo_s: f64,
    /// Where this run's time went: (step, seconds) in order (docs/performance.md).
    pub phases: Vec<(&'static str, f64)>,
}

fn label(result_index: usize, steering: &Steering) -> String {
    format!(
        "#{result_index} {} theta_loc={} sigma={}",
        steering.policy_name(),
        steering.theta_loc(),
        steering.sigma()
    )
}

impl SweepManifest for SolidManifest {
    fn shard(&self) -> Option<Shard> {
        self.shard
    }

    fn set_shard(&mut self, shard: Option<Shard>) {
        self.shard = shard;
    }

    fn carry_timings(&mut self, previous: &Self) {
        self.timings
            .configs_s
            .clone_from(&previous.timings.configs_s);
        self.timings
            .configs_s
            .resize(self.config.steering.len(), None);
    }

    fn clear_timings(&mut self) {
        self.timings.configs_s = vec![None; self.config.steering.len()];
        self.timings.monte_carlo_s = 0.0;
    }

    fn part_seconds(&self, index: usize, _part: &PartSpec) -> Option<f64> {
        self.timings.configs_s.get(index).copied().flatten()
    }

    fn record_part(&mut self, index: usize, _part: &PartSpec, seconds: f64) {
        if let Some(slot) = self.timings.configs_s.get_mut(index) {
            *slot = Some(seconds);
        }
    }

    fn record_run(&mut self, run: &RunTimes) {
        self.timings.monte_carlo_s = run.total_s;
    }
}

/// The SOLID sweep on the runner: one part per steering configuration.
pub(crate) struct SolidSweep {
    setup: ReplaySetup,
    steering: Vec<Steering>,
    params: MonteCarloParams,
}

impl Sweep for SolidSweep {
    const KIND: &'static str = "solid";
    type Manifest = SolidManifest;
    type Part = SteeringResult;
    type Results = Vec<SteeringResult>;

    fn parts(manifest: &SolidManifest) -> Vec<PartSpec> {
        manifest
            .config
            .steering
            .iter()
            .enumerate()
            .map(|(i, s)| {
                PartSpec::new(
                    format!("configs/{i:04}.ron"),
                    label(i, s),
                    manifest.config.trials,
                    "monte_carlo",
                )
            })
            .collect()
    }

    fn accepts(&self, index: usize, part: &SteeringResult) -> bool {
        self.steering.get(index) == Some(&part.steering)
    }

    fn run_part(
        &self,
        index: usize,
        _done: &[Option<SteeringResult>],
        observer: &dyn SweepObserver,
    ) -> Result<SteeringResult> {
        run_steering_observed(&self.setup, &self.steering[index], &self.params, observer)
    }

    fn join(_manifest: &SolidManifest, parts: Vec<SteeringResult>) -> Result<Vec<SteeringResult>> {
        Ok(parts)
    }
}

/// Timed steps: (step, seconds) in order.
pub(crate) type Phases = Vec<(&'static str, f64)>;

/// Prepares a SOLID sweep for the runner: resolves and reads the dataset,
/// trains the model (and the information-gain predictor when a configuration
/// needs it), and builds the manifest. Returns the sweep, its manifest and the
/// timed preparation steps.
pub(crate) fn prepare_solid(
    config: &SolidSweepConfig,
    options: &SweepOptions,
) -> Result<(SolidSweep, SolidManifest, Phases)> {
    let lap = Instant::now();
    let dir = resolve_dataset(&config.dataset, &options.datasets_root)?;
    let mut phases = vec![("resolve dataset", lap.elapsed().as_secs_f64())];
    let mut prepared = prepare_replay(&dir, &config.model)?;
    phases.extend(prepared.phases.iter().copied());
    let lap = Instant::now();
    let resolved = config.resolve(&prepared.setup.space)?;
    if resolved.steering.contains(&Steering::InfoGain) {
        // Held-out rows (two folds of the training split), or in-sample rows when a
        // class has a single training contact; two rows per joint class.
        let predictor = abp_loop::tapper_predictor(
            &prepared.model,
            &prepared.train,
            abp_loop::TAPPER_PREDICTOR_ROWS,
        )?;
        prepared.setup = prepared.setup.clone().with_predictor(predictor);
    }
    let manifest = SolidManifest {
        kind: "solid".into(),
        config: resolved.clone(),
        space: prepared.setup.space.clone(),
        dataset_dir: dir.clone(),
        dataset_checksum: prepared.checksum.clone(),
        git_revision: options.git_revision.clone(),
        shard: options.shard,
        timings: Timings {
            prepare_s: prepared.seconds,
            configs_s: vec![None; resolved.steering.len()],
            ..Timings::default()
        },
    };
    let sweep = SolidSweep {
        setup: prepared.setup,
        params: MonteCarloParams {
            theta_id: resolved.theta_id.clone(),
            fixation: resolved.fixation.clone(),
            trials: resolved.trials,
            seed: resolved.seed,
            max_contacts: resolved.max_contacts,
            trajectories: resolved.trajectories,
        },
        steering: resolved.steering,
    };
    phases.push((
        "resolve configuration (+ predictor)",
        lap.elapsed().as_secs_f64(),
    ));
    Ok((sweep, manifest, phases))
}
