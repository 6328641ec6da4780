//! The SOLID sweep of paper 000 Secs. IV-V: every steering configuration
//! (passive, weakly active, fully active, fully active with noise) times every
//! identity threshold, by Monte Carlo over the replay virtual environment.

mod checks;
mod figures;
mod paper;
mod repeats;

pub use checks::solid_checks;
pub use repeats::run_solid_repeats;

use std::path::{Path, PathBuf};
use std::time::Instant;

use abp_core::ClassSpace;
use serde::{Deserialize, Serialize};

use crate::config::{ResolvedSolidSweep, SolidSweepConfig};
use crate::held_out_rows;
use crate::montecarlo::{MonteCarloParams, SteeringResult, run_steering_observed};
use crate::observer::SweepObserver;
use crate::output::{
    ClaimMode, OutputDir, RunIdentity, Shard, SweepIdentity, claim_output, load_part, read_part,
    read_ron, write_atomic, write_part, write_ron,
};
use crate::pool::build_pool;
use crate::prepare::{prepare_replay, resolve_dataset};
use crate::report::{Check, Report};
use crate::results::{per_location_csv, results_csv};
use crate::{ExperimentError, Result};

/// How and where a sweep runs (everything that is not the experiment itself).
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Skip configurations already finished in `out` (the manifest must match).
    pub resume: bool,
    /// Move whatever else `out` holds aside (to `<out>.old-<n>`) instead of refusing.
    pub force: bool,
    /// Run only this shard of the configurations.
    pub shard: Option<Shard>,
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// Source revision to record in the manifest.
    pub git_revision: Option<String>,
    /// Root of `datasets/` (recipes are built into `<root>/build/<name>`).
    pub datasets_root: PathBuf,
}

impl SweepOptions {
    /// Checks the options (`threads` in range, see [`crate::limits`]) before anything is written.
    pub fn check(&self) -> Result<()> {
        crate::limits::check_threads(self.threads)
    }

    /// The claim mode of these options.
    pub fn claim_mode(&self) -> ClaimMode {
        ClaimMode {
            resume: self.resume,
            force: self.force,
        }
    }
}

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

fn label(result_index: usize, steering: &crate::config::Steering) -> String {
    format!(
        "#{result_index} {} theta_loc={} sigma={}",
        steering.policy_name(),
        steering.theta_loc(),
        steering.sigma()
    )
}

/// Runs (or resumes) a SOLID sweep and writes its output folder.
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
    if resolved
        .steering
        .contains(&crate::config::Steering::InfoGain)
    {
        // Held-out rows (two folds of the training split), or in-sample rows when a
        // class has a single training contact.
        let params = prepared.model.params();
        let rows = match held_out_rows(&prepared.setup.space, &prepared.dataset.train, params)? {
            Some(rows) => rows,
            None => {
                tracing::warn!(
                    "a class has one training contact: the information-gain predictor uses in-sample rows"
                );
                prepared.model.likelihood_matrix(&prepared.dataset.train)?
            }
        };
        prepared.setup =
            prepared
                .setup
                .clone()
                .with_predictor(&rows, &prepared.dataset.train, 2)?;
    }
    let out = OutputDir::new(&options.out);
    let mut manifest = SolidManifest {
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
    let pool = build_pool(options.threads)?;
    let identity = manifest.identity()?;
    let claim = claim_output(&out, &manifest, options.claim_mode())?;
    if let Some(previous) = &claim.previous {
        manifest
            .timings
            .configs_s
            .clone_from(&previous.timings.configs_s);
        manifest
            .timings
            .configs_s
            .resize(resolved.steering.len(), None);
    }
    out.create()?;
    write_ron(&out.manifest(), &manifest)?;
    let params = MonteCarloParams {
        theta_id: resolved.theta_id.clone(),
        fixation: resolved.fixation.clone(),
        trials: resolved.trials,
        seed: resolved.seed,
        max_contacts: resolved.max_contacts,
        trajectories: resolved.trajectories,
    };
    let owned: Vec<usize> = (0..resolved.steering.len())
        .filter(|&i| options.shard.is_none_or(|s| s.owns(i)))
        .collect();
    observer.planned(owned.len(), resolved.trials);
    let mc_start = Instant::now();
    // Results run here are kept (not read back from their files for the tables).
    let mut fresh: Vec<Option<SteeringResult>> = vec![None; resolved.steering.len()];
    let mut saving = 0.0;
    for &i in &owned {
        let steering = &resolved.steering[i];
        let name = label(i, steering);
        let file = out.config_file(i);
        if options.resume
            && read_part::<SteeringResult>(&file, &identity)?
                .is_some_and(|r| r.steering == *steering)
        {
            observer.skipped(i, &name);
            continue;
        }
        observer.started(i, &name);
        let start = Instant::now();
        let result =
            pool.install(|| run_steering_observed(&prepared.setup, steering, &params, observer))?;
        let save = Instant::now();
        write_part(&file, &identity, &result)?;
        fresh[i] = Some(result);
        let secs = start.elapsed().as_secs_f64();
        manifest.timings.configs_s[i] = Some(secs);
        write_ron(&out.manifest(), &manifest)?;
        saving += save.elapsed().as_secs_f64();
        observer.finished(i, &name, secs);
    }
    manifest.timings.monte_carlo_s = mc_start.elapsed().as_secs_f64();
    write_ron(&out.manifest(), &manifest)?;
    let monte_carlo_s = manifest.timings.monte_carlo_s;
    phases.push(("Monte Carlo (without saving)", monte_carlo_s - saving));
    phases.push(("save configuration results (RON)", saving));
    if options.shard.is_some() {
        drop(claim);
        return Ok(SolidOutcome {
            out: options.out.clone(),
            results: Vec::new(),
            checks: Vec::new(),
            monte_carlo_s,
            phases,
        });
    }
    let lap = Instant::now();
    let results = load_results(&out, &resolved, &identity, fresh)?;
    phases.push(("load resumed results", lap.elapsed().as_secs_f64()));
    let checks = finalize_timed(&out, &manifest, &results, &mut phases)?;
    drop(claim);
    Ok(SolidOutcome {
        out: options.out.clone(),
        results,
        checks,
        monte_carlo_s,
        phases,
    })
}

/// Every configuration's results: those run now from memory, the others from
/// their part files (which must belong to this run).
fn load_results(
    out: &OutputDir,
    resolved: &ResolvedSolidSweep,
    identity: &RunIdentity,
    fresh: Vec<Option<SteeringResult>>,
) -> Result<Vec<SteeringResult>> {
    fresh
        .into_iter()
        .take(resolved.steering.len())
        .enumerate()
        .map(|(i, r)| match r {
            Some(r) => Ok(r),
            None => load_part(&out.config_file(i), identity),
        })
        .collect()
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

/// Merges shard folders of one sweep into `out`, giving the same tables and
/// figures as an unsharded run. `out` follows the folder rule of
/// [`crate::output`]: it may be absent, empty or hold this very merged sweep;
/// anything else is refused unless `force` moves it aside.
pub fn merge_solid(shards: &[PathBuf], out: &Path, force: bool) -> Result<SolidOutcome> {
    let Some(first) = shards.first() else {
        return Err(ExperimentError::Merge {
            reason: "no shard folders given".into(),
        });
    };
    let read_shard = |dir: &Path| -> Result<SolidManifest> {
        let d = OutputDir::new(dir);
        match crate::output::inspect_folder(dir)? {
            crate::output::FolderContent::Sweep { kind } if kind == "solid" => {
                read_ron(&d.manifest())
            }
            other => Err(ExperimentError::Merge {
                reason: format!(
                    "{} is not a SOLID shard folder: it {}",
                    dir.display(),
                    other.describe()
                ),
            }),
        }
    };
    let base = read_shard(first)?;
    let base_id = base.identity()?;
    let n = base.config.steering.len();
    let mut found: Vec<Option<(PathBuf, RunIdentity)>> = vec![None; n];
    let mut timings = vec![None; n];
    for dir in shards {
        let d = OutputDir::new(dir);
        let m = read_shard(dir)?;
        let id = m.identity()?;
        if let Some(reason) = id.difference(&base_id.with_shard(id.shard())) {
            return Err(ExperimentError::Merge {
                reason: format!(
                    "{} is not a shard of the same sweep as {}: {reason}",
                    dir.display(),
                    first.display()
                ),
            });
        }
        for i in 0..n {
            let f = d.config_file(i);
            if f.exists() && found[i].is_none() {
                found[i] = Some((f, id.clone()));
                timings[i] = m.timings.configs_s.get(i).copied().flatten();
            }
        }
    }
    if let Some(i) = found.iter().position(Option::is_none) {
        return Err(ExperimentError::Merge {
            reason: format!("configuration {i} is in none of the shard folders"),
        });
    }
    let mut manifest = base;
    manifest.shard = None;
    manifest.timings.configs_s = timings;
    manifest.timings.monte_carlo_s = manifest.timings.configs_s.iter().flatten().sum();
    let merged_id = manifest.identity()?;
    let mut results = Vec::with_capacity(n);
    for (f, id) in found.iter().flatten() {
        results.push(load_part::<SteeringResult>(f, id)?);
    }
    let out_dir = OutputDir::new(out);
    let claim = claim_output(
        &out_dir,
        &manifest,
        ClaimMode {
            resume: true,
            force,
        },
    )?;
    out_dir.create()?;
    for (i, r) in results.iter().enumerate() {
        write_part(&out_dir.config_file(i), &merged_id, r)?;
    }
    write_ron(&out_dir.manifest(), &manifest)?;
    let checks = finalize(&out_dir, &manifest, &results)?;
    drop(claim);
    Ok(SolidOutcome {
        out: out.to_path_buf(),
        results,
        checks,
        monte_carlo_s: manifest.timings.monte_carlo_s,
        phases: Vec::new(),
    })
}
