//! The hand sweep on the one runner ([`crate::runner`]): prepare the data set
//! and the model, its parts (environment x policy, and x threshold for
//! intrinsic motivation), its manifest and its outcome; `crate::sweeps::hand`
//! publishes the results.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use abp_data::Dataset;
use abp_sim::{Recipe, Simulator};
use serde::{Deserialize, Serialize};

use super::config::{HandSweepConfig, ResolvedHandSweep};
use super::montecarlo::{
    HandBlock, HandEnvironmentKind, HandSetup, LiveHand, ReplaySplit, run_live, run_simulated,
};
use super::policy::{HandPolicy, PolicyFactory};
use super::predictor::{build_predictor, resimulate};
use super::results::HandResults;
use crate::check::Check;
use crate::observer::SweepObserver;
use crate::parts_manifest::{PartTimings, PartsManifest};
use crate::prepare::resolve_dataset;
use crate::runner::{PartSpec, RunTimes, Sweep, SweepOptions};
use crate::source::DatasetSource;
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

/// `manifest.ron` of a hand sweep folder (kind `"hand"`; the class space is
/// orientation x object).
pub type HandManifest = PartsManifest<ResolvedHandSweep, HandTimings>;

impl PartTimings for HandTimings {
    fn parts_s(&self) -> &BTreeMap<String, f64> {
        &self.parts_s
    }

    fn parts_s_mut(&mut self) -> &mut BTreeMap<String, f64> {
        &mut self.parts_s
    }

    fn cleared(&self) -> Self {
        HandTimings {
            prepare_s: self.prepare_s,
            predictor_s: self.predictor_s,
            ..HandTimings::default()
        }
    }

    fn carried(&self, previous: &Self) -> Self {
        HandTimings {
            prepare_s: self.prepare_s,
            ..previous.clone()
        }
    }

    fn record_run(&mut self, run: &RunTimes) {
        if let Some(s) = run.group(HandEnvironmentKind::Simulated.name()) {
            self.simulated_s = Some(s);
        }
        if let Some(s) = run.group(HandEnvironmentKind::Live.name()) {
            self.live_s = Some(s);
        }
    }
}

/// What a finished hand sweep returns.
#[derive(Debug, Clone)]
pub struct HandOutcome {
    /// The output folder.
    pub out: PathBuf,
    /// All results (`None` when only a shard ran).
    pub results: Option<HandResults>,
    /// The checks of the paper's findings (empty when only a shard ran).
    pub checks: Vec<Check>,
    /// Timings (as in the manifest).
    pub timings: HandTimings,
    /// Parts skipped because `--resume` found them finished.
    pub skipped: usize,
}

/// One part of the sweep: a policy in an environment over some thresholds.
#[derive(Debug, Clone)]
struct Job {
    environment: HandEnvironmentKind,
    policy: HandPolicy,
    theta: Vec<f64>,
    /// Trials per threshold (live: objects x repeats).
    trials: usize,
}

impl Job {
    fn label(&self, index: usize) -> String {
        let theta = match self.theta.as_slice() {
            [t] => format!("theta={t}"),
            all => format!("{} thresholds", all.len()),
        };
        format!(
            "#{index} {} {} {theta} ({} trials)",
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

fn jobs(config: &ResolvedHandSweep, n_objects: usize) -> Vec<(PartSpec, Job)> {
    let mut jobs = Vec::new();
    let mut environments = vec![(HandEnvironmentKind::Simulated, &config.theta, config.trials)];
    if config.live_simulator.is_some() {
        environments.push((
            HandEnvironmentKind::Live,
            &config.live_theta,
            config.live_repeats * n_objects,
        ));
    }
    for (environment, theta, trials) in environments {
        for &policy in &config.policies {
            let mut push = |file: String, theta: Vec<f64>| {
                let job = Job {
                    environment,
                    policy,
                    theta,
                    trials,
                };
                let spec = PartSpec::new(
                    format!("parts/{file}"),
                    job.label(jobs.len()),
                    job.episodes(),
                    environment.name(),
                );
                jobs.push((spec, job));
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
    let resimulated = c.info_gain.resimulated.unwrap_or(0);
    let extra = match &c.live_simulator {
        Some(sim) if resimulated > 0 => Some(resimulate(
            sim,
            &prepared.dataset.space,
            resimulated,
            c.seed,
        )?),
        _ => None,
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

/// The hand sweep on the runner: one part per (environment, policy), and per
/// threshold for the policies that read it.
pub(crate) struct HandSweep {
    prepared: PreparedHand,
    jobs: Vec<Job>,
    /// Built by [`Sweep::begin`] for the parts that run.
    setup: Option<HandSetup>,
    live: Option<LiveHand>,
}

impl Sweep for HandSweep {
    const KIND: &'static str = "hand";
    type Manifest = HandManifest;
    type Part = HandBlock;
    type Results = HandResults;

    fn parts(manifest: &HandManifest) -> Vec<PartSpec> {
        jobs(&manifest.config, manifest.space.n_id())
            .into_iter()
            .map(|(spec, _)| spec)
            .collect()
    }

    fn accepts(&self, index: usize, part: &HandBlock) -> bool {
        self.jobs.get(index).is_some_and(|j| j.done(part))
    }

    fn begin(&mut self, pending: &[usize], manifest: &mut HandManifest) -> Result<()> {
        let pending: Vec<&Job> = pending.iter().filter_map(|&i| self.jobs.get(i)).collect();
        let predictor = if pending.iter().any(|j| j.policy == HandPolicy::InfoGain) {
            let t0 = Instant::now();
            let p = hand_predictor(&self.prepared)?;
            manifest.timings.predictor_s = Some(t0.elapsed().as_secs_f64());
            Some(p)
        } else {
            None
        };
        self.setup = Some(hand_setup(&self.prepared, predictor));
        self.live = pending
            .iter()
            .any(|j| j.environment == HandEnvironmentKind::Live)
            .then(|| {
                let sim = self.prepared.config.live_simulator.as_ref();
                LiveHand::new(sim.ok_or_else(|| ExperimentError::Internal {
                    what: "a live part without a live simulator".into(),
                })?)
            })
            .transpose()?;
        Ok(())
    }

    fn run_part(
        &self,
        index: usize,
        _done: &[Option<HandBlock>],
        observer: &dyn SweepObserver,
    ) -> Result<HandBlock> {
        let bug = |what: &str| ExperimentError::Internal { what: what.into() };
        let job = self
            .jobs
            .get(index)
            .ok_or_else(|| bug("a hand part index out of range"))?;
        let setup = self
            .setup
            .as_ref()
            .ok_or_else(|| bug("a hand part run before the sweep began"))?;
        match job.environment {
            HandEnvironmentKind::Simulated => run_simulated(
                setup,
                &self.prepared.split,
                job.policy,
                &job.theta,
                job.trials,
                observer,
            ),
            HandEnvironmentKind::Live => {
                let hand = self
                    .live
                    .as_ref()
                    .ok_or_else(|| bug("a live part without a live hand"))?;
                run_live(
                    setup,
                    hand,
                    job.policy,
                    &job.theta,
                    self.prepared.config.live_repeats,
                    observer,
                )
            }
        }
    }

    fn join(manifest: &HandManifest, parts: Vec<HandBlock>) -> Result<HandResults> {
        let jobs: Vec<Job> = jobs(&manifest.config, manifest.space.n_id())
            .into_iter()
            .map(|(_, j)| j)
            .collect();
        Ok(join_parts(&jobs, &manifest.config, parts))
    }
}

/// Prepares the hand sweep of paper 002 for the runner: reads the data set,
/// trains the model and builds the manifest (the predictor and the live hand
/// are built by [`Sweep::begin`], for the parts that run).
pub(crate) fn prepare_hand_sweep(
    config: &HandSweepConfig,
    options: &SweepOptions,
) -> Result<(HandSweep, HandManifest)> {
    let prepared = prepare_hand(config, &options.datasets_root)?;
    let manifest = HandManifest {
        kind: "hand".into(),
        config: prepared.config.clone(),
        space: prepared.dataset.space.clone(),
        dataset_dir: prepared.dir.clone(),
        dataset_checksum: prepared.checksum.clone(),
        git_revision: options.git_revision.clone(),
        shard: options.shard,
        timings: HandTimings {
            prepare_s: prepared.seconds,
            ..HandTimings::default()
        },
    };
    let sweep = HandSweep {
        jobs: jobs(&prepared.config, prepared.model.n_objects())
            .into_iter()
            .map(|(_, j)| j)
            .collect(),
        prepared,
        setup: None,
        live: None,
    };
    Ok((sweep, manifest))
}

/// Joins the per-threshold parts into one block per policy and environment.
fn join_parts(jobs: &[Job], config: &ResolvedHandSweep, parts: Vec<HandBlock>) -> HandResults {
    let mut simulated = Vec::new();
    let mut live = Vec::new();
    let mut parts: Vec<Option<HandBlock>> = parts.into_iter().map(Some).collect();
    for environment in [HandEnvironmentKind::Simulated, HandEnvironmentKind::Live] {
        for &policy in &config.policies {
            let mut block: Option<HandBlock> = None;
            for (i, _) in jobs
                .iter()
                .enumerate()
                .filter(|(_, j)| j.environment == environment && j.policy == policy)
            {
                let Some(part) = parts.get_mut(i).and_then(Option::take) else {
                    continue;
                };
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
    HandResults { simulated, live }
}
