//! The SOLID sweep of paper 000 Secs. IV-V: every steering configuration
//! (passive, weakly active, fully active, fully active with noise) times every
//! identity threshold, by Monte Carlo over the replay virtual environment.

mod checks;
pub(crate) mod config;
mod figures;
mod paper;
mod repeats;

pub use checks::solid_checks;
pub use repeats::run_solid_repeats;

use std::path::{Path, PathBuf};
use std::time::Instant;

use abp_core::ClassSpace;
use serde::{Deserialize, Serialize};

use crate::Result;
use crate::montecarlo::{MonteCarloParams, ReplaySetup, SteeringResult, run_steering_observed};
use crate::observer::SweepObserver;
use crate::output::{OutputDir, RunIdentity, Shard, SweepIdentity, write_atomic};
use crate::prepare::{prepare_replay, resolve_dataset};
use crate::report::{Check, Report};
use crate::results::{per_location_csv, results_csv};
use crate::runner::{Finished, PartSpec, RunTimes, Sweep, SweepManifest, merge_sweep, run_sweep};
use crate::solid::config::{ResolvedSolidSweep, SolidSweepConfig};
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
struct SolidSweep {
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

    fn finalise(
        out: &OutputDir,
        manifest: &SolidManifest,
        parts: Vec<SteeringResult>,
        phases: &mut Vec<(&'static str, f64)>,
    ) -> Result<Finished<Vec<SteeringResult>>> {
        let checks = finalize_timed(out, manifest, &parts, phases)?;
        Ok(Finished {
            results: parts,
            checks,
        })
    }
}

/// Runs (or resumes, or runs one shard of) a SOLID sweep and writes its output folder.
pub fn run_solid_sweep(
    config: &SolidSweepConfig,
    options: &SweepOptions,
    observer: &dyn SweepObserver,
) -> Result<SolidOutcome> {
    options.check()?;
    let lap = Instant::now();
    let dir = resolve_dataset(&config.dataset, &options.datasets_root)?;
    let mut phases = vec![("resolve dataset", lap.elapsed().as_secs_f64())];
    let mut prepared = prepare_replay(&dir, &config.model)?;
    phases.extend(prepared.phases.iter().copied());
    let resolved = config.resolve(&prepared.setup.space)?;
    if resolved.steering.contains(&Steering::InfoGain) {
        // Held-out rows (two folds of the training split), or in-sample rows when a
        // class has a single training contact; two rows per joint class.
        let predictor = abp_loop::tapper_predictor(
            &prepared.model,
            &prepared.dataset.train,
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

/// Writes the tables, figures and report of a complete sweep; returns the checks.
pub fn finalize(
    out: &OutputDir,
    manifest: &SolidManifest,
    results: &[SteeringResult],
) -> Result<Vec<Check>> {
    finalize_timed(out, manifest, results, &mut Vec::new())
}

/// [`finalize`], appending the time of each step to `phases`.
fn finalize_timed(
    out: &OutputDir,
    manifest: &SolidManifest,
    results: &[SteeringResult],
    phases: &mut Vec<(&'static str, f64)>,
) -> Result<Vec<Check>> {
    let space = &manifest.space;
    let mut lap = Instant::now();
    let mut mark = |phases: &mut Vec<(&'static str, f64)>, what: &'static str| {
        phases.push((what, lap.elapsed().as_secs_f64()));
        lap = Instant::now();
    };
    write_atomic(&out.file("results.csv"), &results_csv(space, results)?)?;
    mark(phases, "results.csv");
    write_atomic(
        &out.file("per_location.csv"),
        &per_location_csv(space, results)?,
    )?;
    mark(phases, "per_location.csv");
    let figures = figures::draw_all(out, space, &manifest.config, results)?;
    mark(phases, "figures");
    let checks = solid_checks(space, results);
    let mut report = Report::new(
        "abp SOLID sweep",
        &format!(
            "Active Bayesian perception for simultaneous object localisation and identification (paper 000). \
             Dataset {} (checksum {}), {} trials per configuration, seed {}, source revision {}.",
            manifest.dataset_dir.display(),
            manifest.dataset_checksum,
            manifest.config.trials,
            manifest.config.seed,
            manifest.git_revision.as_deref().unwrap_or("unknown"),
        ),
    );
    report.heading("Findings of paper 000 checked on this run");
    report.checks(&checks);
    report.heading("Figures");
    for (file, caption) in &figures {
        report.figure(file, caption);
    }
    if let Some(acuities) = paper::acuities(space, results) {
        paper::report_acuities(&mut report, &[acuities]);
    }
    report.heading("Summary");
    let (header, rows) = summary_table(space, results);
    report.table(&header, &rows);
    write_atomic(&out.file("report.html"), report.html().as_bytes())?;
    mark(phases, "checks and report");
    Ok(checks)
}

fn summary_table(
    space: &ClassSpace,
    results: &[SteeringResult],
) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header: Vec<String> = [
        "policy",
        "theta_loc",
        "sigma",
        "theta_id",
        "mean taps",
        "err id",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(
        space
            .location()
            .axes()
            .iter()
            .map(|a| format!("err {} ({})", a.name, a.unit)),
    );
    let mut rows = Vec::new();
    for r in results {
        for (j, s) in r.overall.iter().enumerate() {
            let mut row = vec![
                r.steering.policy_name().to_string(),
                r.steering.theta_loc().to_string(),
                r.steering.sigma().to_string(),
                r.theta_id[j].to_string(),
                format!("{:.2} ± {:.2}", s.taps.mean(), s.taps.se()),
                format!("{:.3} ± {:.3}", s.err_id.mean(), s.err_id.se()),
            ];
            row.extend(
                s.err_loc
                    .iter()
                    .map(|e| format!("{:.3} ± {:.3}", e.mean(), e.se())),
            );
            rows.push(row);
        }
    }
    (header, rows)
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
