//! The one sweep runner: a sweep says what its parts are, how to run one part
//! and how to join all parts into its results ([`Sweep`], implemented by the
//! experiments), and how to publish them (tables, figures, report: [`Publish`],
//! implemented by `crate::sweeps`, above the experiments and the reports); [`run_sweep`] and
//! [`merge_sweep`] do everything around that once, for every sweep: the
//! options, the claim of the output folder (the folder rule of
//! [`crate::output`]), the manifest, one atomic part file per finished part,
//! `--resume`, `--shard I/N`, `sweep merge`, timings and progress.
//!
//! Results do not depend on the shard count or the thread count: every random
//! stream of a part is keyed by the seed and the part's own key path
//! (`abp_core::stream_rng`), never by which process or thread runs it, and a
//! shard owns the parts whose index `i` has `i % N == I` ([`Shard::owns`]).
//! A part another part needs (the RL sweep's brute-force map) is *shared*: every
//! shard computes it (the same bytes everywhere) and merge takes the first copy.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Serialize, de::DeserializeOwned};

use crate::check::Check;
use crate::observer::SweepObserver;
use crate::output::{
    ClaimMode, FolderContent, OutputDir, Shard, SweepIdentity, claim_output, inspect_folder,
    load_part, read_part, read_ron, write_part, write_ron,
};
use crate::pool::build_pool;
use crate::{ExperimentError, Result, error::io_err};

/// How and where a sweep runs (everything that is not the experiment itself).
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Skip parts already finished in `out` (the manifest must match).
    pub resume: bool,
    /// Move whatever else `out` holds aside (to `<out>.old-<n>`) instead of refusing.
    pub force: bool,
    /// Run only this shard of the parts.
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

/// One part of a sweep: the unit that is run, written, resumed and sharded.
#[derive(Debug, Clone, PartialEq)]
pub struct PartSpec {
    /// Its file, relative to the output folder (e.g. `configs/0003.ron`).
    pub file: String,
    /// What it is, for progress lines.
    pub label: String,
    /// Progress units (trials or episodes) it reports through `trial_done`.
    pub episodes: usize,
    /// Parts run in ascending stage order; a part may read the parts of earlier stages.
    pub stage: usize,
    /// The timing group it counts towards (e.g. `risk_sweep`).
    pub group: &'static str,
    /// Run by every shard, because parts of later stages need it.
    pub shared: bool,
    /// Sends no progress events (a by-product, not a part the user counts).
    pub quiet: bool,
}

impl PartSpec {
    /// A part of stage 0 in `group`, reporting `episodes`.
    pub fn new(file: String, label: String, episodes: usize, group: &'static str) -> Self {
        Self {
            file,
            label,
            episodes,
            stage: 0,
            group,
            shared: false,
            quiet: false,
        }
    }

    /// The same part in `stage`.
    pub fn at_stage(self, stage: usize) -> Self {
        Self { stage, ..self }
    }

    /// The same part, run by every shard.
    pub fn shared(self) -> Self {
        Self {
            shared: true,
            ..self
        }
    }

    /// The same part, without progress events.
    pub fn quiet(self) -> Self {
        Self {
            quiet: true,
            episodes: 0,
            ..self
        }
    }
}

/// Wall-clock figures of one run (or one merge) for the manifest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunTimes {
    /// Seconds from the first part started to the last finished.
    pub total_s: f64,
    /// Per timing group that ran any part: seconds (wall time of its parts).
    pub groups: Vec<(&'static str, f64)>,
}

impl RunTimes {
    /// The seconds of `group`, when it ran.
    pub fn group(&self, group: &str) -> Option<f64> {
        self.groups.iter().find(|(g, _)| *g == group).map(|g| g.1)
    }
}

/// The manifest of a sweep folder, as the runner needs it.
pub trait SweepManifest:
    SweepIdentity + Serialize + DeserializeOwned + Clone + Send + Sync
{
    /// The shard this folder holds (`None`: all parts).
    fn shard(&self) -> Option<Shard>;
    /// Sets the shard (merge writes `None`).
    fn set_shard(&mut self, shard: Option<Shard>);
    /// Keeps the part timings of an earlier run of this folder (`--resume`).
    fn carry_timings(&mut self, previous: &Self);
    /// Forgets every part timing (merge collects them from the shards).
    fn clear_timings(&mut self);
    /// Seconds a run of this folder spent on part `index`, when recorded.
    fn part_seconds(&self, index: usize, part: &PartSpec) -> Option<f64>;
    /// Records that part `index` took `seconds`.
    fn record_part(&mut self, index: usize, part: &PartSpec, seconds: f64);
    /// Records the wall time of the run (groups that ran, total).
    fn record_run(&mut self, run: &RunTimes);
}

/// A finished (unsharded) sweep: its results and the checks of the paper's findings.
#[derive(Debug, Clone)]
pub struct Finished<R> {
    /// The results.
    pub results: R,
    /// The checks.
    pub checks: Vec<Check>,
}

/// A sweep: its parts, how to run one, how to finalise from all of them.
pub trait Sweep: Send + Sync {
    /// The kind written to the manifest (`solid`, `rl`, `hand`).
    const KIND: &'static str;
    /// Its manifest.
    type Manifest: SweepManifest;
    /// One part's result, as written to its part file.
    type Part: Serialize + DeserializeOwned + Send + Sync;
    /// The results of a finished sweep.
    type Results;

    /// The parts of the sweep a manifest describes, in index order.
    fn parts(manifest: &Self::Manifest) -> Vec<PartSpec>;

    /// Whether `part` found in a folder is the finished part `index` of this run.
    fn accepts(&self, index: usize, part: &Self::Part) -> bool;

    /// Called once before parts run, with the indices of those that will:
    /// expensive shared setup that only some parts need goes here.
    fn begin(&mut self, _pending: &[usize], _manifest: &mut Self::Manifest) -> Result<()> {
        Ok(())
    }

    /// Whether the parts of one stage run in parallel (each part is parallel inside anyway).
    fn parallel_parts(&self) -> bool {
        false
    }

    /// Runs part `index`; `done` holds every part of earlier stages (and any
    /// finished before).
    fn run_part(
        &self,
        index: usize,
        done: &[Option<Self::Part>],
        observer: &dyn SweepObserver,
    ) -> Result<Self::Part>;

    /// Joins every part of a complete sweep (in index order) into its results.
    fn join(manifest: &Self::Manifest, parts: Vec<Self::Part>) -> Result<Self::Results>;
}

/// How a complete sweep is published: its tables, figures and report (and the
/// checks of the paper's findings). Implemented above both the experiments and
/// the reports (`crate::sweeps`), so an experiment never knows how it is drawn.
pub trait Publish: Sweep {
    /// Writes the tables, figures and report of `results` into `out`; returns
    /// the checks. Appends the time of each step to `phases`.
    fn publish(
        out: &OutputDir,
        manifest: &Self::Manifest,
        results: &Self::Results,
        phases: &mut Vec<(&'static str, f64)>,
    ) -> Result<Vec<Check>>;

    /// [`Sweep::join`], then [`Publish::publish`].
    fn finalise(
        out: &OutputDir,
        manifest: &Self::Manifest,
        parts: Vec<Self::Part>,
        phases: &mut Vec<(&'static str, f64)>,
    ) -> Result<Finished<Self::Results>> {
        let results = Self::join(manifest, parts)?;
        let checks = Self::publish(out, manifest, &results, phases)?;
        Ok(Finished { results, checks })
    }
}

/// What [`run_sweep`] returns.
#[derive(Debug)]
pub struct RunOutput<S: Sweep> {
    /// The manifest as written at the end.
    pub manifest: S::Manifest,
    /// Results and checks; `None` when only a shard ran.
    pub finished: Option<Finished<S::Results>>,
    /// Parts skipped because `--resume` found them finished (quiet ones not counted).
    pub skipped: usize,
    /// Seconds spent running parts in this run.
    pub run_s: f64,
    /// Where this run's time went: (step, seconds) in order.
    pub phases: Vec<(&'static str, f64)>,
}

/// Creates the output folder and the folders of every part file.
fn create_folders(out: &OutputDir, parts: &[PartSpec]) -> Result<()> {
    let root = out.root();
    std::fs::create_dir_all(root).map_err(io_err(root))?;
    let dirs: BTreeSet<PathBuf> = parts
        .iter()
        .filter_map(|p| root.join(&p.file).parent().map(Path::to_path_buf))
        .collect();
    for d in dirs {
        std::fs::create_dir_all(&d).map_err(io_err(&d))?;
    }
    Ok(())
}

/// A written part: (index, part, seconds), from the thread that wrote it.
type SavedPart<S> = Result<(usize, <S as Sweep>::Part, f64)>;

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Runs (or resumes, or runs one shard of) `sweep` into `options.out`, whose
/// manifest is `manifest` (its shard must be `options.shard`). `phases` holds
/// the preparation steps already timed; the runner appends its own.
pub fn run_sweep<S: Publish>(
    mut sweep: S,
    mut manifest: S::Manifest,
    options: &SweepOptions,
    observer: &dyn SweepObserver,
    mut phases: Vec<(&'static str, f64)>,
) -> Result<RunOutput<S>> {
    let begun = Instant::now();
    options.check()?;
    if manifest.shard() != options.shard {
        return Err(ExperimentError::Internal {
            what: "a manifest of another shard than the options".into(),
        });
    }
    let out = OutputDir::new(&options.out);
    let pool = build_pool(options.threads)?;
    let identity = manifest.identity()?;
    let claim = claim_output(&out, &manifest, options.claim_mode())?;
    if let Some(previous) = &claim.previous {
        manifest.carry_timings(previous);
    }
    let specs = S::parts(&manifest);
    create_folders(&out, &specs)?;
    write_ron(&out.manifest(), &manifest)?;
    let path = |i: usize| out.root().join(&specs[i].file);

    phases.push((
        "thread pool, output folder, manifest",
        begun.elapsed().as_secs_f64(),
    ));
    let lap = Instant::now();
    let owned: Vec<usize> = (0..specs.len())
        .filter(|&i| specs[i].shared || options.shard.is_none_or(|s| s.owns(i)))
        .collect();
    let mut done: Vec<Option<S::Part>> = (0..specs.len()).map(|_| None).collect();
    if options.resume {
        for &i in &owned {
            done[i] = read_part::<S::Part>(&path(i), &identity)?.filter(|p| sweep.accepts(i, p));
        }
    }
    phases.push(("load resumed results", lap.elapsed().as_secs_f64()));
    let pending: Vec<usize> = owned
        .iter()
        .copied()
        .filter(|&i| done[i].is_none())
        .collect();
    let loud = |i: &usize| !specs[*i].quiet;
    observer.planned(
        1,
        pending
            .iter()
            .filter(|i| loud(i))
            .map(|&i| specs[i].episodes)
            .sum(),
    );
    let skipped: Vec<usize> = owned
        .iter()
        .copied()
        .filter(|i| done[*i].is_some() && loud(i))
        .collect();
    for &i in &skipped {
        observer.skipped(i, &specs[i].label);
    }
    sweep.begin(&pending, &mut manifest)?;

    let start = Instant::now();
    let manifest = Mutex::new(manifest);
    let saving = Mutex::new(0.0);
    // Seconds the run waited for part files to be written (not overlapped with a part).
    let mut waited = 0.0;
    let mut groups: Vec<(&'static str, f64)> = Vec::new();
    let stages: BTreeSet<usize> = pending.iter().map(|&i| specs[i].stage).collect();
    for stage in stages {
        let here: Vec<usize> = pending
            .iter()
            .copied()
            .filter(|&i| specs[i].stage == stage)
            .collect();
        let stage_start = Instant::now();
        // Runs part `i` (its Monte Carlo); returns it and when it started.
        let run = |i: usize| -> Result<(S::Part, Instant)> {
            let spec = &specs[i];
            if !spec.quiet {
                observer.started(i, &spec.label);
            }
            let t0 = Instant::now();
            Ok((sweep.run_part(i, &done, observer)?, t0))
        };
        // Writes part `i` and records it in the manifest; returns the part's seconds
        // (run and save).
        let save = |i: usize, part: &S::Part, t0: Instant| -> Result<f64> {
            let spec = &specs[i];
            let save = Instant::now();
            write_part(&path(i), &identity, part)?;
            let secs = t0.elapsed().as_secs_f64();
            {
                let mut m = lock(&manifest);
                m.record_part(i, spec, secs);
                write_ron(&out.manifest(), &*m)?;
            }
            *lock(&saving) += save.elapsed().as_secs_f64();
            if !spec.quiet {
                observer.finished(i, &spec.label, secs);
            }
            Ok(secs)
        };
        let finished: Vec<(usize, S::Part, f64)> = if sweep.parallel_parts() {
            let run_one = |i: usize| -> Result<(usize, S::Part, f64)> {
                let (part, t0) = run(i)?;
                let secs = save(i, &part, t0)?;
                Ok((i, part, secs))
            };
            let before = *lock(&saving);
            let finished =
                pool.install(|| here.par_iter().map(|&i| run_one(i)).collect::<Result<_>>())?;
            waited += *lock(&saving) - before;
            finished
        } else {
            // A pipeline: part `i` is written (serialised, written, synced) on a
            // thread of its own while part `i + 1` runs on the pool; one save at a
            // time, in part order, so the manifest records the parts in order.
            std::thread::scope(|scope| -> Result<Vec<(usize, S::Part, f64)>> {
                let (run, save) = (&run, &save);
                let mut finished = Vec::with_capacity(here.len());
                let mut writing: Option<std::thread::ScopedJoinHandle<'_, SavedPart<S>>> = None;
                let mut wait = |h: std::thread::ScopedJoinHandle<'_, SavedPart<S>>| {
                    let lap = Instant::now();
                    let joined = h.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
                    waited += lap.elapsed().as_secs_f64();
                    joined
                };
                for &i in &here {
                    let ran = pool.install(|| run(i));
                    if let Some(h) = writing.take() {
                        finished.push(wait(h)?);
                    }
                    let (part, t0) = ran?;
                    writing = Some(scope.spawn(move || {
                        let secs = save(i, &part, t0)?;
                        Ok((i, part, secs))
                    }));
                }
                if let Some(h) = writing.take() {
                    finished.push(wait(h)?);
                }
                Ok(finished)
            })?
        };
        let stage_s = stage_start.elapsed().as_secs_f64();
        for (i, part, secs) in finished {
            let g = specs[i].group;
            // Parallel stages count wall time, sequential ones the sum of their parts.
            let add = if sweep.parallel_parts() { 0.0 } else { secs };
            match groups.iter_mut().find(|(name, _)| *name == g) {
                Some(entry) => entry.1 += add,
                None => groups.push((g, if sweep.parallel_parts() { stage_s } else { add })),
            }
            done[i] = Some(part);
        }
    }
    let run_s = start.elapsed().as_secs_f64();
    let lap = Instant::now();
    let mut manifest = manifest
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    manifest.record_run(&RunTimes {
        total_s: run_s,
        groups,
    });
    write_ron(&out.manifest(), &manifest)?;
    phases.push(("Monte Carlo (without saving)", run_s - waited));
    phases.push(("save configuration results (RON, not overlapped)", waited));
    phases.push(("final manifest", lap.elapsed().as_secs_f64()));
    // The sweep's state (for SOLID: the likelihood table and the replayed split,
    // ~90 MB) is not needed to publish: it is freed on another thread meanwhile.
    let finished = std::thread::scope(|scope| -> Result<_> {
        scope.spawn(move || drop(sweep));
        if options.shard.is_some() {
            return Ok(None);
        }
        let parts = done
            .into_iter()
            .enumerate()
            .map(|(i, p)| {
                p.ok_or_else(|| ExperimentError::Internal {
                    what: format!("part {i} ({}) neither run nor resumed", specs[i].file),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Some(S::finalise(&out, &manifest, parts, &mut phases)?))
    })?;
    drop(claim);
    Ok(RunOutput {
        manifest,
        finished,
        skipped: skipped.len(),
        run_s,
        phases,
    })
}

/// The manifest of the `S` sweep folder `dir` (for merge).
fn read_shard<S: Sweep>(dir: &Path) -> Result<S::Manifest> {
    match inspect_folder(dir)? {
        FolderContent::Sweep { kind } if kind == S::KIND => {
            read_ron(&OutputDir::new(dir).manifest())
        }
        other => Err(ExperimentError::Merge {
            reason: format!(
                "{} is not a shard folder of a {} sweep: it {}",
                dir.display(),
                S::KIND,
                other.describe()
            ),
        }),
    }
}

/// What [`merge_sweep`] returns.
#[derive(Debug)]
pub struct MergeOutput<S: Sweep> {
    /// The merged manifest.
    pub manifest: S::Manifest,
    /// Results and checks of the merged sweep.
    pub finished: Finished<S::Results>,
}

/// Merges shard folders of one `S` sweep into `out`, giving the same tables
/// and figures as an unsharded run. `out` follows the folder rule of
/// [`crate::output`]: it may be absent, empty or hold this very merged sweep;
/// anything else is refused unless `force` moves it aside.
pub fn merge_sweep<S: Publish>(
    shards: &[PathBuf],
    out: &Path,
    force: bool,
) -> Result<MergeOutput<S>> {
    let Some(first) = shards.first() else {
        return Err(ExperimentError::Merge {
            reason: "no shard folders given".into(),
        });
    };
    let base = read_shard::<S>(first)?;
    let base_id = base.identity()?;
    let specs = S::parts(&base);
    let mut manifests = Vec::with_capacity(shards.len());
    for dir in shards {
        let m = read_shard::<S>(dir)?;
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
        manifests.push((m, id));
    }
    // Each part from the first folder that holds it.
    let mut owner: Vec<usize> = Vec::with_capacity(specs.len());
    for (i, spec) in specs.iter().enumerate() {
        match shards.iter().position(|d| d.join(&spec.file).exists()) {
            Some(k) => owner.push(k),
            None => {
                return Err(ExperimentError::Merge {
                    reason: format!(
                        "configuration {i} of the sweep ({}, file {}) is in none of the shard folders",
                        spec.label, spec.file
                    ),
                });
            }
        }
    }
    let mut manifest = base;
    manifest.set_shard(None);
    manifest.clear_timings();
    let mut groups: Vec<(&'static str, f64)> = Vec::new();
    let mut total_s = 0.0;
    for (i, spec) in specs.iter().enumerate() {
        if let Some(s) = manifests[owner[i]].0.part_seconds(i, spec) {
            manifest.record_part(i, spec, s);
            total_s += s;
            match groups.iter_mut().find(|(g, _)| *g == spec.group) {
                Some(e) => e.1 += s,
                None => groups.push((spec.group, s)),
            }
        }
    }
    manifest.record_run(&RunTimes { total_s, groups });
    let merged_id = manifest.identity()?;
    let parts = specs
        .iter()
        .zip(&owner)
        .map(|(spec, &k)| load_part::<S::Part>(&shards[k].join(&spec.file), &manifests[k].1))
        .collect::<Result<Vec<_>>>()?;
    let out_dir = OutputDir::new(out);
    let claim = claim_output(
        &out_dir,
        &manifest,
        ClaimMode {
            resume: true,
            force,
        },
    )?;
    create_folders(&out_dir, &specs)?;
    for (spec, part) in specs.iter().zip(&parts) {
        write_part(&out.join(&spec.file), &merged_id, part)?;
    }
    write_ron(&out_dir.manifest(), &manifest)?;
    let finished = S::finalise(&out_dir, &manifest, parts, &mut Vec::new())?;
    drop(claim);
    Ok(MergeOutput { manifest, finished })
}
