//! The hand sweep driver: prepare the data set and the model, run every part
//! (environment x policy, and x threshold for intrinsic motivation), write
//! each part atomically for `--resume`, then tables, figures and the report.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use abp_core::ClassSpace;
use abp_data::Dataset;
use abp_sim::{Recipe, Simulator};
use serde::{Deserialize, Serialize};

use super::config::{HandSweepConfig, ResolvedHandSweep};
use super::montecarlo::{
    HandBlock, HandEnvironmentKind, HandSetup, LiveHand, ReplaySplit, run_live, run_simulated,
};
use super::policy::{HandPolicy, PolicyFactory};
use super::predictor::{build_predictor, resimulate};
use crate::config::DatasetSource;
use crate::observer::SweepObserver;
use crate::output::{
    OutputDir, RunIdentity, SweepIdentity, claim_output, load_part, read_part, write_part,
    write_ron,
};
use crate::pool::build_pool;
use crate::prepare::resolve_dataset;
use crate::report::Check;
use crate::solid::SweepOptions;
use crate::{ExperimentError, Result};
use abp_loop::{ActionModel as HandModel, EpisodeLimits};

/// Wall-clock figures of a hand sweep (seconds; `None` where no run of this folder computed it).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandTimings {
    /// Reading the data set, training, scoring the test split.
    pub prepare_s: f64,
    /// Building the information-gain predictor (re-simulation included).
    pub predictor_s: Option<f64>,
    /// The simulated-environment parts computed by the last run that computed any.
    pub simulated_s: Option<f64>,
    /// The live parts (as `simulated_s`).
    pub live_s: Option<f64>,
    /// Seconds per finished part, by part file name.
    pub parts_s: BTreeMap<String, f64>,
}

/// `manifest.ron` of a hand sweep folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandManifest {
    /// Always `"hand"`.
    pub kind: String,
    /// The resolved configuration.
    pub config: ResolvedHandSweep,
    /// The class space of the data set (orientation x object).
    pub space: ClassSpace,
    /// Data set folder used.
    pub dataset_dir: PathBuf,
    /// Data set content checksum.
    pub dataset_checksum: String,
    /// Source revision, when known.
    pub git_revision: Option<String>,
    /// Timings.
    pub timings: HandTimings,
}

impl SweepIdentity for HandManifest {
    fn identity(&self) -> Result<RunIdentity> {
        RunIdentity::new(&self.kind, &self.config, &self.dataset_checksum, None)
    }
}

/// Every block of a finished sweep: one per policy and environment, over all thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct HandResults {
    /// Replay of the test split (Figs. 6-7), in policy order.
    pub simulated: Vec<HandBlock>,
    /// The live hand simulator (Figs. 8-9), in policy order.
    pub live: Vec<HandBlock>,
}

impl HandResults {
    /// The block of `policy` in `environment`.
    pub fn block(
        &self,
        environment: HandEnvironmentKind,
        policy: HandPolicy,
    ) -> Option<&HandBlock> {
        match environment {
            HandEnvironmentKind::Simulated => &self.simulated,
            HandEnvironmentKind::Live => &self.live,
        }
        .iter()
        .find(|b| b.policy == policy)
    }
}

/// What a finished hand sweep returns.
#[derive(Debug, Clone)]
pub struct HandOutcome {
    /// The output folder.
    pub out: PathBuf,
    /// All results.
    pub results: HandResults,
    /// The checks of the paper's findings.
    pub checks: Vec<Check>,
    /// Timings (as in the manifest).
    pub timings: HandTimings,
    /// Parts skipped because `--resume` found them finished.
    pub skipped: usize,
}

/// One part of the sweep: a policy in an environment over some thresholds.
#[derive(Debug, Clone)]
struct Job {
    index: usize,
    file: String,
    environment: HandEnvironmentKind,
    policy: HandPolicy,
    theta: Vec<f64>,
    /// Trials per threshold (live: objects x repeats).
    trials: usize,
}

impl Job {
    fn label(&self) -> String {
        let theta = match self.theta.as_slice() {
            [t] => format!("theta={t}"),
            all => format!("{} thresholds", all.len()),
        };
        format!(
            "#{} {} {} {theta} ({} trials)",
            self.index,
            self.environment.name(),
            self.policy.name(),
            self.trials
        )
    }

    fn done(&self, b: &HandBlock) -> bool {
        b.environment == self.environment
            && b.policy == self.policy
            && b.theta == self.theta
            && b.trials == self.trials
    }

    fn episodes(&self) -> usize {
        self.trials
            * if self.policy.reads_threshold() {
                self.theta.len()
            } else {
                1
            }
    }
}

fn jobs(config: &ResolvedHandSweep, n_objects: usize) -> Vec<Job> {
    let mut jobs = Vec::new();
    for (environment, theta, trials) in [
        (HandEnvironmentKind::Simulated, &config.theta, config.trials),
        (
            HandEnvironmentKind::Live,
            &config.live_theta,
            config.live_repeats * n_objects,
        ),
    ] {
        for &policy in &config.policies {
            let mut push = |file: String, theta: Vec<f64>| {
                jobs.push(Job {
                    index: jobs.len(),
                    file,
                    environment,
                    policy,
                    theta,
                    trials,
                });
            };
            if policy.reads_threshold() {
                for (j, &t) in theta.iter().enumerate() {
                    push(
                        format!("{}-{}-{j:02}.ron", environment.name(), policy.name()),
                        vec![t],
                    );
                }
            } else {
                push(
                    format!("{}-{}.ron", environment.name(), policy.name()),
                    theta.clone(),
                );
            }
        }
    }
    jobs
}

fn part_path(out: &OutputDir, name: &str) -> PathBuf {
    out.file("parts").join(name)
}

/// The hand simulator a builtin recipe was built with (`None` for a data set folder).
fn recipe_simulator(source: &DatasetSource) -> Result<Option<abp_sim::HandSimParams>> {
    Ok(match source {
        DatasetSource::Builtin(name) => match Recipe::builtin(name)?.simulator {
            Simulator::Hand(p) => Some(p),
            Simulator::Tapper(_) => None,
        },
        DatasetSource::Dir(_) => None,
    })
}

/// A prepared hand experiment: the data set, its model and the replay split.
#[derive(Debug, Clone)]
pub struct PreparedHand {
    /// Data set folder.
    pub dir: PathBuf,
    /// The data set.
    pub dataset: Dataset,
    /// Content checksum of the folder.
    pub checksum: String,
    /// The resolved configuration.
    pub config: ResolvedHandSweep,
    /// The object model, trained on the training split.
    pub model: Arc<HandModel>,
    /// The test split, scored.
    pub split: ReplaySplit,
    /// Seconds spent.
    pub seconds: f64,
}

/// Reads the data set of `config`, resolves the configuration, trains the
/// object model and scores the test split.
pub fn prepare_hand(config: &HandSweepConfig, datasets_root: &Path) -> Result<PreparedHand> {
    let start = Instant::now();
    let dir = resolve_dataset(&config.dataset, datasets_root)?;
    let dataset = Dataset::read(&dir)?;
    let resolved = config.resolve(&dataset.space, recipe_simulator(&config.dataset)?.as_ref())?;
    let model = HandModel::train(
        &dataset.space,
        &dataset.train,
        &resolved.model,
        resolved.object_model,
    )?;
    let split = ReplaySplit::new(&model, &dataset.space, Arc::new(dataset.test.clone()))?;
    Ok(PreparedHand {
        checksum: abp_data::checksum(&dir)?,
        dir,
        dataset,
        config: resolved,
        model: Arc::new(model),
        split,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The information-gain predictor of a prepared experiment (training rows and
/// re-simulated grasps as configured).
pub fn hand_predictor(prepared: &PreparedHand) -> Result<abp_policy::ContactPredictor> {
    let c = &prepared.config;
    let extra = if c.info_gain.resimulated > 0 {
        Some(resimulate(
            &c.live_simulator,
            &prepared.dataset.space,
            c.info_gain.resimulated,
            c.seed,
        )?)
    } else {
        None
    };
    let mut sets = Vec::new();
    if c.info_gain.training_rows {
        sets.push(&prepared.dataset.train);
    }
    sets.extend(extra.as_ref());
    build_predictor(&prepared.model, &sets)
}

/// The shared trial setup of a prepared experiment (`predictor` for information gain).
pub fn hand_setup(
    prepared: &PreparedHand,
    predictor: Option<abp_policy::ContactPredictor>,
) -> HandSetup {
    let c = &prepared.config;
    HandSetup {
        factory: PolicyFactory {
            belief_space: prepared.model.belief_space().clone(),
            n_actions: prepared.model.n_actions(),
            initial: c.initial.clone(),
            unvisited: c.unvisited,
            info_gain: c.info_gain.params(),
            predictor,
        },
        limits: EpisodeLimits {
            min_contacts: c.min_contacts(),
            max_contacts: c.max_contacts,
        },
        seed: c.seed,
        model: Arc::clone(&prepared.model),
    }
}

/// Runs (or resumes) the hand sweep of paper 002 and writes its output folder.
///
/// Progress: `observer.planned(1, n)` announces the `n` trials still to run,
/// `trial_done` fires once per trial, `started` / `skipped` / `finished` once per
/// part. Shards are not supported.
pub fn run_hand_sweep(
    config: &HandSweepConfig,
    options: &SweepOptions,
    observer: &dyn SweepObserver,
) -> Result<HandOutcome> {
    if options.shard.is_some() {
        return Err(ExperimentError::Unsupported {
            what: "--shard for the hand sweep".into(),
        });
    }
    options.check()?;
    let prepared = prepare_hand(config, &options.datasets_root)?;
    let resolved = prepared.config.clone();
    let out = OutputDir::new(&options.out);
    let mut manifest = HandManifest {
        kind: "hand".into(),
        config: resolved.clone(),
        space: prepared.dataset.space.clone(),
        dataset_dir: prepared.dir.clone(),
        dataset_checksum: prepared.checksum.clone(),
        git_revision: options.git_revision.clone(),
        timings: HandTimings {
            prepare_s: prepared.seconds,
            ..HandTimings::default()
        },
    };
    let pool = build_pool(options.threads)?;
    let identity = manifest.identity()?;
    let claim = claim_output(&out, &manifest, options.claim_mode())?;
    if let Some(previous) = claim.previous.clone() {
        manifest.timings = HandTimings {
            prepare_s: prepared.seconds,
            ..previous.timings
        };
    }
    let parts = out.file("parts");
    std::fs::create_dir_all(&parts).map_err(crate::error::io_err(&parts))?;
    write_ron(&out.manifest(), &manifest)?;

    let jobs = jobs(&resolved, prepared.model.n_objects());
    let done: Vec<bool> = jobs
        .iter()
        .map(|j| -> Result<bool> {
            Ok(options.resume
                && read_part::<HandBlock>(&part_path(&out, &j.file), &identity)?
                    .is_some_and(|b| j.done(&b)))
        })
        .collect::<Result<_>>()?;
    let pending: Vec<&Job> = jobs
        .iter()
        .zip(&done)
        .filter(|(_, d)| !**d)
        .map(|(j, _)| j)
        .collect();
    observer.planned(1, pending.iter().map(|j| j.episodes()).sum());
    for (j, d) in jobs.iter().zip(&done) {
        if *d {
            observer.skipped(j.index, &j.label());
        }
    }
    let needs_predictor = pending.iter().any(|j| j.policy == HandPolicy::InfoGain);
    let predictor = if needs_predictor {
        let t0 = Instant::now();
        let p = hand_predictor(&prepared)?;
        manifest.timings.predictor_s = Some(t0.elapsed().as_secs_f64());
        Some(p)
    } else {
        None
    };
    let setup = hand_setup(&prepared, predictor);
    let live = pending
        .iter()
        .any(|j| j.environment == HandEnvironmentKind::Live)
        .then(|| LiveHand::new(&resolved.live_simulator))
        .transpose()?;
    let mut env_seconds: BTreeMap<&'static str, f64> = BTreeMap::new();
    for job in &pending {
        let label = job.label();
        observer.started(job.index, &label);
        let t0 = Instant::now();
        let block = pool.install(|| match job.environment {
            HandEnvironmentKind::Simulated => run_simulated(
                &setup,
                &prepared.split,
                job.policy,
                &job.theta,
                job.trials,
                observer,
            ),
            HandEnvironmentKind::Live => {
                let hand = live.as_ref().ok_or_else(|| ExperimentError::Internal {
                    what: "a live part without a live hand".into(),
                })?;
                run_live(
                    &setup,
                    hand,
                    job.policy,
                    &job.theta,
                    resolved.live_repeats,
                    observer,
                )
            }
        })?;
        write_part(&part_path(&out, &job.file), &identity, &block)?;
        let secs = t0.elapsed().as_secs_f64();
        *env_seconds.entry(job.environment.name()).or_default() += secs;
        manifest.timings.parts_s.insert(job.file.clone(), secs);
        write_ron(&out.manifest(), &manifest)?;
        observer.finished(job.index, &label, secs);
    }
    if let Some(&s) = env_seconds.get("simulated") {
        manifest.timings.simulated_s = Some(s);
    }
    if let Some(&s) = env_seconds.get("live") {
        manifest.timings.live_s = Some(s);
    }
    write_ron(&out.manifest(), &manifest)?;

    let results = load_results(&out, &jobs, &resolved, &identity)?;
    let checks = super::finalize(&out, &manifest, &results)?;
    drop(claim);
    Ok(HandOutcome {
        out: options.out.clone(),
        timings: manifest.timings.clone(),
        results,
        checks,
        skipped: done.iter().filter(|d| **d).count(),
    })
}

/// Reads every part and joins the per-threshold parts into one block per policy.
fn load_results(
    out: &OutputDir,
    jobs: &[Job],
    config: &ResolvedHandSweep,
    identity: &RunIdentity,
) -> Result<HandResults> {
    let mut simulated = Vec::new();
    let mut live = Vec::new();
    for environment in [HandEnvironmentKind::Simulated, HandEnvironmentKind::Live] {
        for &policy in &config.policies {
            let mut block: Option<HandBlock> = None;
            for job in jobs
                .iter()
                .filter(|j| j.environment == environment && j.policy == policy)
            {
                let part: HandBlock = load_part(&part_path(out, &job.file), identity)?;
                match &mut block {
                    None => block = Some(part),
                    Some(b) => {
                        b.theta.extend(part.theta);
                        b.stats.extend(part.stats);
                    }
                }
            }
            if let Some(b) = block {
                match environment {
                    HandEnvironmentKind::Simulated => simulated.push(b),
                    HandEnvironmentKind::Live => live.push(b),
                }
            }
        }
    }
    Ok(HandResults { simulated, live })
}
