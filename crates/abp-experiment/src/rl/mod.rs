//! The reinforcement-learning experiments of paper 001 (Sec. II-A Eqs. 6-10,
//! Sec. III, Figs. 4-7): active perception whose decision threshold and fixation
//! point are learnt by a multi-armed bandit, plus a comparison of every learner
//! of `abp-bandit` by cumulative regret.
//!
//! [`run_rl_sweep`] writes one output folder: `manifest.ron`, one file per
//! finished part under `parts/` (the brute-force map, the learning run, each
//! (learner, ratio) block of repeats; `--resume` skips those already there),
//! CSV tables, SVG figures and `report.html` with the check table.

mod aggregate;
mod arms;
mod brute_force;
mod checks;
mod config;
mod figures;
mod learning;
mod repeats;
mod tables;

pub use arms::ArmSet;
pub use brute_force::{
    BruteForce, BruteForceMap, BruteForceParams, FixedArmRun, Optimum, run_brute_force,
};
pub use brute_force::{HeldOutOptimum, held_out_optimum, run_brute_force_half};
pub use checks::rl_checks;
pub use config::{
    BruteForceConfig, ComparisonConfig, FixationSet, LearningRunConfig, ResolvedLearningRun,
    ResolvedLearningSet, ResolvedRlSweep, RiskRatios, RiskSweepConfig, RlSweepConfig,
    default_learners, rl_thresholds,
};
pub use learning::{
    BlockParams, LearningBlock, PerceptionBandit, PullOutcome, RunSummary, Trace,
    regret_checkpoints, run_block, run_learner,
};
pub use repeats::run_rl_repeats;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use abp_bandit::LearnerSpec;
use abp_core::ClassSpace;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::observer::SweepObserver;
use crate::output::{
    OutputDir, RunIdentity, SweepIdentity, claim_output, load_part, read_part, write_atomic,
    write_part, write_ron,
};
use crate::pool::build_pool;
use crate::prepare::{prepare_replay, resolve_dataset};
use crate::report::{Check, Report};
use crate::solid::SweepOptions;
use crate::{ExperimentError, Result};

/// Wall-clock figures of an RL sweep (seconds; `None` where no run of this folder computed it).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RlTimings {
    /// Reading the dataset, training, likelihood table.
    pub prepare_s: f64,
    /// The brute-force map.
    pub brute_force_s: Option<f64>,
    /// The single learning run.
    pub learning_run_s: Option<f64>,
    /// The risk sweep (wall time of the parts computed by the last run that computed any).
    pub risk_sweep_s: Option<f64>,
    /// The learner comparison (as `risk_sweep_s`).
    pub comparison_s: Option<f64>,
    /// Seconds per finished part, by part file name.
    pub parts_s: BTreeMap<String, f64>,
}

/// `manifest.ron` of an RL sweep folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RlManifest {
    /// Always `"rl"`.
    pub kind: String,
    /// The resolved configuration.
    pub config: ResolvedRlSweep,
    /// The class space of the dataset.
    pub space: ClassSpace,
    /// Dataset folder used.
    pub dataset_dir: PathBuf,
    /// Dataset content checksum.
    pub dataset_checksum: String,
    /// Source revision, when known.
    pub git_revision: Option<String>,
    /// Timings.
    pub timings: RlTimings,
}

impl SweepIdentity for RlManifest {
    fn identity(&self) -> Result<RunIdentity> {
        RunIdentity::new(&self.kind, &self.config, &self.dataset_checksum, None)
    }
}

/// The single learning run of Fig. 6, with every pull.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningRunPart {
    /// The learner.
    pub learner: LearnerSpec,
    /// `alpha / beta`.
    pub ratio: f64,
    /// Every pull.
    pub trace: Trace,
    /// Its summary.
    pub summary: RunSummary,
}

/// Every part of a finished sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct RlResults {
    /// Brute-force map and the fixed-arm run (Figs. 4-5).
    pub brute_force: BruteForce,
    /// The learning run (Fig. 6).
    pub learning_run: LearningRunPart,
    /// One block per risk ratio (Fig. 7).
    pub risk_sweep: Vec<LearningBlock>,
    /// One block per (learner, ratio), learner-major.
    pub comparison: Vec<LearningBlock>,
    /// The brute-force map of the first half of its episodes, for the split-half
    /// optimum ([`brute_force::held_out_optimum`]); `None` for a map of fewer than 2 episodes.
    pub split_half: Option<BruteForceMap>,
}

/// What a finished RL sweep returns.
#[derive(Debug, Clone)]
pub struct RlOutcome {
    /// The output folder.
    pub out: PathBuf,
    /// All results.
    pub results: RlResults,
    /// The checks of the paper's findings.
    pub checks: Vec<Check>,
    /// Timings (as in the manifest).
    pub timings: RlTimings,
    /// Parts skipped because `--resume` found them finished.
    pub skipped: usize,
}

/// File name (under `parts/`) of the brute-force part.
const BRUTE_FILE: &str = "brute_force.ron";
/// File name of the learning-run part.
const LEARNING_FILE: &str = "learning_run.ron";
/// File name of the first half of the brute-force map (split-half optimum).
const HALF_FILE: &str = "brute_force_half.ron";

fn risk_file(j: usize) -> String {
    format!("risk-{j:03}.ron")
}

fn compare_file(k: usize, spec: &LearnerSpec, j: usize) -> String {
    format!("compare-{k:02}-{}-{j:02}.ron", spec.name())
}

fn part_path(out: &OutputDir, name: &str) -> PathBuf {
    out.file("parts").join(name)
}

/// A learning block to run: its part index, file name, learner and ratio.
struct BlockJob {
    index: usize,
    file: String,
    spec: LearnerSpec,
    ratio: f64,
    trials: usize,
    repeats: usize,
}

impl BlockJob {
    fn label(&self) -> String {
        format!(
            "#{} {} alpha/beta={:.4} ({} x {} trials)",
            self.index,
            self.spec.name(),
            self.ratio,
            self.repeats,
            self.trials
        )
    }

    fn done(&self, block: &LearningBlock) -> bool {
        block.learner == self.spec
            && block.ratio == self.ratio
            && block.trials == self.trials
            && block.runs.len() == self.repeats
    }
}

fn jobs(config: &ResolvedRlSweep) -> (Vec<BlockJob>, Vec<BlockJob>) {
    let rs = &config.risk_sweep;
    let risk: Vec<BlockJob> = rs
        .ratios
        .iter()
        .enumerate()
        .map(|(j, &ratio)| BlockJob {
            index: 2 + j,
            file: risk_file(j),
            spec: rs.learners[0],
            ratio,
            trials: rs.trials,
            repeats: rs.repeats,
        })
        .collect();
    let cmp = &config.comparison;
    let base = 2 + risk.len();
    let mut comparison = Vec::new();
    for (k, spec) in cmp.learners.iter().enumerate() {
        for (j, &ratio) in cmp.ratios.iter().enumerate() {
            comparison.push(BlockJob {
                index: base + comparison.len(),
                file: compare_file(k, spec, j),
                spec: *spec,
                ratio,
                trials: cmp.trials,
                repeats: cmp.repeats,
            });
        }
    }
    (risk, comparison)
}

/// Shared state of the parts in flight: the manifest (rewritten after each part).
struct Ledger<'a> {
    out: &'a OutputDir,
    identity: &'a RunIdentity,
    manifest: Mutex<RlManifest>,
}

impl Ledger<'_> {
    fn record(&self, file: &str, seconds: f64) -> Result<()> {
        let mut m = self
            .manifest
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        m.timings.parts_s.insert(file.to_string(), seconds);
        write_ron(&self.out.manifest(), &*m)
    }

    fn update(&self, f: impl FnOnce(&mut RlTimings)) -> Result<()> {
        let mut m = self
            .manifest
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        f(&mut m.timings);
        write_ron(&self.out.manifest(), &*m)
    }
}

/// Runs the blocks of `jobs` not finished yet (in parallel, each block's repeats
/// in parallel too), writing each block as soon as it is done; returns the wall
/// time when anything ran.
fn run_blocks(
    jobs: &[BlockJob],
    done: &[bool],
    params: &BlockParams<'_>,
    ledger: &Ledger<'_>,
    observer: &dyn SweepObserver,
) -> Result<Option<f64>> {
    let pending: Vec<&BlockJob> = jobs
        .iter()
        .zip(done)
        .filter(|(_, d)| !**d)
        .map(|(j, _)| j)
        .collect();
    if pending.is_empty() {
        return Ok(None);
    }
    let start = Instant::now();
    pending.par_iter().try_for_each(|job| -> Result<()> {
        let label = job.label();
        observer.started(job.index, &label);
        let t0 = Instant::now();
        let p = BlockParams {
            trials: job.trials,
            repeats: job.repeats,
            ..*params
        };
        let block = run_block(&p, &job.spec, job.ratio, observer)?;
        write_part(&part_path(ledger.out, &job.file), ledger.identity, &block)?;
        let secs = t0.elapsed().as_secs_f64();
        ledger.record(&job.file, secs)?;
        observer.finished(job.index, &label, secs);
        Ok(())
    })?;
    Ok(Some(start.elapsed().as_secs_f64()))
}

fn load_if<T: serde::de::DeserializeOwned>(
    resume: bool,
    path: &Path,
    identity: &RunIdentity,
    ok: impl Fn(&T) -> bool,
) -> Result<Option<T>> {
    if !resume {
        return Ok(None);
    }
    Ok(read_part::<T>(path, identity)?.filter(|v| ok(v)))
}

/// Runs (or resumes) the RL sweep of paper 001 and writes its output folder.
///
/// Progress: `observer.planned(1, n)` announces the `n` episodes still to run
/// (parts differ in size, so they are counted in episodes), `trial_done` fires
/// once per episode, and `started` / `skipped` / `finished` once per part
/// (index 0 the brute-force map, 1 the learning run, then the risk-sweep
/// blocks, then the comparison blocks). Shards are not supported.
pub fn run_rl_sweep(
    config: &RlSweepConfig,
    options: &SweepOptions,
    observer: &dyn SweepObserver,
) -> Result<RlOutcome> {
    if options.shard.is_some() {
        return Err(ExperimentError::Unsupported {
            what: "--shard for the RL sweep".into(),
        });
    }
    options.check()?;
    let dir = resolve_dataset(&config.dataset, &options.datasets_root)?;
    let prepared = prepare_replay(&dir, &config.model)?;
    let resolved = config.resolve(&prepared.setup.space)?;
    let out = OutputDir::new(&options.out);
    let mut manifest = RlManifest {
        kind: "rl".into(),
        config: resolved.clone(),
        space: prepared.setup.space.clone(),
        dataset_dir: dir.clone(),
        dataset_checksum: prepared.checksum.clone(),
        git_revision: options.git_revision.clone(),
        timings: RlTimings {
            prepare_s: prepared.seconds,
            ..RlTimings::default()
        },
    };
    let pool = build_pool(options.threads)?;
    let identity = manifest.identity()?;
    let claim = claim_output(&out, &manifest, options.claim_mode())?;
    if let Some(previous) = claim.previous.clone() {
        manifest.timings = RlTimings {
            prepare_s: prepared.seconds,
            ..previous.timings
        };
    }
    let parts = out.file("parts");
    std::fs::create_dir_all(&parts).map_err(crate::error::io_err(&parts))?;
    write_ron(&out.manifest(), &manifest)?;
    let setup = &prepared.setup;
    let resume = options.resume;

    // Which parts are finished.
    let brute_path = part_path(&out, BRUTE_FILE);
    let brute_done: Option<brute_force::BruteForce> =
        load_if(resume, &brute_path, &identity, |b: &BruteForce| {
            b.map.arms == resolved.arms && b.map.episodes == resolved.episodes
        })?;
    let lr = &resolved.learning_run;
    let learning_path = part_path(&out, LEARNING_FILE);
    let learning_done: Option<LearningRunPart> =
        load_if(resume, &learning_path, &identity, |p: &LearningRunPart| {
            p.learner == lr.learner && p.ratio == lr.ratio && p.trace.arms.len() == lr.trials
        })?;
    let (risk_jobs, cmp_jobs) = jobs(&resolved);
    let block_done = |jobs: &[BlockJob]| -> Result<Vec<bool>> {
        jobs.iter()
            .map(|j| {
                Ok(load_if(
                    resume,
                    &part_path(&out, &j.file),
                    &identity,
                    |b: &LearningBlock| j.done(b),
                )?
                .is_some())
            })
            .collect()
    };
    let risk_done = block_done(&risk_jobs)?;
    let cmp_done = block_done(&cmp_jobs)?;
    let episodes = |jobs: &[BlockJob], done: &[bool]| -> usize {
        jobs.iter()
            .zip(done)
            .filter(|(_, d)| !**d)
            .map(|(j, _)| j.trials * j.repeats)
            .sum()
    };
    let mut pending = episodes(&risk_jobs, &risk_done) + episodes(&cmp_jobs, &cmp_done);
    if brute_done.is_none() {
        pending += resolved.episodes * resolved.arms.fixation().len();
    }
    if learning_done.is_none() {
        pending += lr.trials;
    }
    observer.planned(1, pending);
    let skipped = usize::from(brute_done.is_some())
        + usize::from(learning_done.is_some())
        + risk_done.iter().chain(&cmp_done).filter(|d| **d).count();

    // 1. Brute-force map (Figs. 4-5).
    let brute = match brute_done {
        Some(b) => {
            observer.skipped(0, "brute-force map");
            b
        }
        None => {
            observer.started(0, "brute-force map");
            let t0 = Instant::now();
            let params = BruteForceParams {
                episodes: resolved.episodes,
                max_contacts: resolved.max_contacts,
                seed: resolved.seed,
                fixed_arm: resolved.fixed_arm,
                trajectories: resolved.trajectories,
            };
            let b = pool.install(|| run_brute_force(setup, &resolved.arms, &params, observer))?;
            write_part(&brute_path, &identity, &b)?;
            let secs = t0.elapsed().as_secs_f64();
            manifest.timings.brute_force_s = Some(secs);
            manifest.timings.parts_s.insert(BRUTE_FILE.into(), secs);
            write_ron(&out.manifest(), &manifest)?;
            observer.finished(0, "brute-force map", secs);
            b
        }
    };
    // The first half of the map's episodes, for the optimum chosen on one half and
    // scored on the other (its own part; silent: not counted in the progress).
    let half_path = part_path(&out, HALF_FILE);
    let split_half = match load_if(resume, &half_path, &identity, |h: &BruteForceMap| {
        h.arms == resolved.arms && h.episodes == resolved.episodes / 2
    })? {
        Some(h) => Some(h),
        None if resolved.episodes >= 2 => {
            let params = BruteForceParams {
                episodes: resolved.episodes,
                max_contacts: resolved.max_contacts,
                seed: resolved.seed,
                fixed_arm: resolved.fixed_arm,
                trajectories: 0,
            };
            let h =
                pool.install(|| brute_force::run_brute_force_half(setup, &resolved.arms, &params))?;
            write_part(&half_path, &identity, &h)?;
            Some(h)
        }
        None => None,
    };
    let params = BlockParams {
        setup,
        map: &brute.map,
        max_contacts: resolved.max_contacts,
        seed: resolved.seed,
        trials: lr.trials,
        repeats: 1,
        final_window: resolved.final_window,
        regret_every: resolved.comparison.regret_every,
    };

    // 2. One learning run (Fig. 6).
    let learning = match learning_done {
        Some(p) => {
            observer.skipped(1, "learning run");
            p
        }
        None => {
            observer.started(1, "learning run");
            let t0 = Instant::now();
            let mut bandit =
                PerceptionBandit::new(setup, &resolved.arms, resolved.max_contacts, resolved.seed)?;
            let trace = run_learner(&mut bandit, &lr.learner, lr.ratio, lr.trials, 0, observer)?;
            let summary = trace.summarise(
                &brute.map,
                lr.ratio,
                resolved.final_window,
                resolved.comparison.regret_every,
                0,
            )?;
            let part = LearningRunPart {
                learner: lr.learner,
                ratio: lr.ratio,
                trace,
                summary,
            };
            write_part(&learning_path, &identity, &part)?;
            let secs = t0.elapsed().as_secs_f64();
            manifest.timings.learning_run_s = Some(secs);
            manifest.timings.parts_s.insert(LEARNING_FILE.into(), secs);
            write_ron(&out.manifest(), &manifest)?;
            observer.finished(1, "learning run", secs);
            part
        }
    };

    // 3-4. Risk sweep (Fig. 7) and learner comparison.
    for (jobs, done) in [(&risk_jobs, &risk_done), (&cmp_jobs, &cmp_done)] {
        for (j, d) in jobs.iter().zip(done.iter()) {
            if *d {
                observer.skipped(j.index, &j.label());
            }
        }
    }
    let ledger = Ledger {
        out: &out,
        identity: &identity,
        manifest: Mutex::new(manifest),
    };
    let risk_s = pool.install(|| run_blocks(&risk_jobs, &risk_done, &params, &ledger, observer))?;
    if let Some(s) = risk_s {
        ledger.update(|t| t.risk_sweep_s = Some(s))?;
    }
    let cmp_s = pool.install(|| run_blocks(&cmp_jobs, &cmp_done, &params, &ledger, observer))?;
    if let Some(s) = cmp_s {
        ledger.update(|t| t.comparison_s = Some(s))?;
    }
    let manifest = ledger
        .manifest
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);

    let load = |jobs: &[BlockJob]| -> Result<Vec<LearningBlock>> {
        jobs.iter()
            .map(|j| load_part(&part_path(&out, &j.file), &identity))
            .collect()
    };
    let results = RlResults {
        brute_force: brute,
        learning_run: learning,
        risk_sweep: load(&risk_jobs)?,
        comparison: load(&cmp_jobs)?,
        split_half,
    };
    let checks = finalize(&out, &manifest, &results)?;
    drop(claim);
    Ok(RlOutcome {
        out: options.out.clone(),
        timings: manifest.timings.clone(),
        results,
        checks,
        skipped,
    })
}

/// Writes the tables, figures and report of a finished RL sweep; returns the checks.
pub fn finalize(out: &OutputDir, manifest: &RlManifest, results: &RlResults) -> Result<Vec<Check>> {
    let config = &manifest.config;
    let space = &manifest.space;
    for (name, bytes) in tables::all(config, results)? {
        write_atomic(&out.file(name), &bytes)?;
    }
    let figures = figures::draw_all(out, space, config, results)?;
    let checks = rl_checks(space, config, results);
    let t = &manifest.timings;
    let secs = |v: Option<f64>| v.map_or("n/a".to_string(), |s| format!("{s:.2} s"));
    let mut report = Report::new(
        "abp RL sweep",
        &format!(
            "Active Bayesian perception and reinforcement learning (paper 001). Dataset {} (checksum {}), \
             {} arms ({} thresholds x {} fixation points), {} episodes per arm in the brute-force map, seed {}, \
             source revision {}. Rewards r = -(alpha/beta) T - e (Eq. 9 with beta = 1), e the identity error in {}.",
            manifest.dataset_dir.display(),
            manifest.dataset_checksum,
            config.arms.len(),
            config.arms.theta_id().len(),
            config.arms.fixation().len(),
            config.episodes,
            config.seed,
            manifest.git_revision.as_deref().unwrap_or("unknown"),
            space.identity().unit.as_deref().unwrap_or("identity units"),
        ),
    );
    report.heading("Findings of paper 001 checked on this run");
    report.checks(&checks);
    report.paragraph(&format!(
        "Timings: prepare {:.2} s, brute-force map {}, learning run {}, risk sweep {}, learner comparison {}.",
        t.prepare_s,
        secs(t.brute_force_s),
        secs(t.learning_run_s),
        secs(t.risk_sweep_s),
        secs(t.comparison_s)
    ));
    report.heading("Figures");
    for (file, caption) in &figures {
        report.figure(file, caption);
    }
    report.heading("Learner comparison");
    let (header, rows) = tables::learner_summary(config, results);
    report.table(&header, &rows);
    report.heading("Brute-force optimum and learnt strategy against alpha/beta (every 10th value)");
    let (header, rows) = tables::risk_summary(results, 10);
    report.table(&header, &rows);
    write_atomic(&out.file("report.html"), report.html().as_bytes())?;
    Ok(checks)
}
