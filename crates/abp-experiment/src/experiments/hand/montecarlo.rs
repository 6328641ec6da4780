//! Monte Carlo over the hand's exploration loop, in the replay "simulated
//! environment" (paper 002 Figs. 6-7) and on a live hand simulator (Figs. 8-9).
//!
//! Trials run in parallel (rayon) and are aggregated in trial order; every
//! stream is keyed by the run seed and the trial, so results are bit-identical
//! for any number of threads. Replay trial `k` draws its object from
//! `(seed, START, k)` and its recorded grasps from `(seed, REPLAY, k)` (shared by
//! every policy and threshold); live trial `k` explores object `k % N` for the
//! `k / N`-th time with simulator noise from `(seed, LIVE, object, repeat)`;
//! a policy's own randomness comes from `(seed, policy[, threshold], k)`, the
//! threshold only for policies that read it.

use std::sync::Arc;

use abp_core::{ClassSpace, ContactSet, Identity, derive_seed, stream_rng};
use abp_filter::Belief;
use abp_policy::ActionPolicy;
use abp_sim::{HandSim, ReplayIndex};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::environment::ReplayHandEnvironment;
use super::policy::{HandPolicy, PolicyFactory};
use crate::likelihood_table::LikelihoodTable;
use crate::observer::SweepObserver;
use crate::stats::MeanSe;
use crate::{ExperimentError, Result};
use abp_loop::{
    ActionDecision as HandDecision, ActionEnvironment as HandEnvironment, ActionModel as HandModel,
    ActionScratch, EpisodeLimits, LiveHandEnvironment, run_action_episode,
};

/// Seed-path key of a replay trial's object.
const START_KEY: u64 = 0x4841_4E44_5354;
/// Seed-path key of a replay trial's recorded-grasp draws.
const REPLAY_KEY: u64 = 0x4841_4E44_5250;
/// Seed-path key of a live trial's simulator noise.
const LIVE_KEY: u64 = 0x4841_4E44_4C56;
/// Seed-path key of a trial's policy randomness.
const POLICY_KEY: u64 = 0x4841_4E44_504F;

/// Where a block of trials ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum HandEnvironmentKind {
    /// Replay of the recorded test split (paper 002 "simulated environment").
    Simulated,
    /// New grasps synthesised by the hand simulator (paper 002 "real environment").
    Live,
}

impl HandEnvironmentKind {
    /// Short name: `simulated` or `live`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Simulated => "simulated",
            Self::Live => "live",
        }
    }
}

/// Outcome statistics of one (environment, policy, threshold).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandStats {
    /// Reaction time (grasps).
    pub contacts: MeanSe,
    /// Misclassification (0-1 loss; the identity error of `abp_core::Identity::error`).
    pub error: MeanSe,
    /// Trials that hit the contact cap.
    pub capped: u64,
    /// Counts `[true object][decided object]`, row-major.
    pub confusion: Vec<u64>,
}

impl HandStats {
    fn new(n_id: usize) -> Self {
        Self {
            confusion: vec![0; n_id * n_id],
            ..Self::default()
        }
    }

    fn push(&mut self, identity: &Identity, truth: usize, d: &HandDecision) {
        let n = identity.len();
        self.contacts.push(f64::from(d.contacts));
        self.error.push(identity.error(truth, d.object));
        self.capped += u64::from(d.capped);
        self.confusion[truth * n + d.object] += 1;
    }

    /// Number of objects (side of the confusion matrix).
    pub fn n_objects(&self) -> usize {
        self.confusion.len().isqrt()
    }

    /// Fraction of trials of true object `truth` decided as `decided` (0 without trials).
    pub fn confusion_rate(&self, truth: usize, decided: usize) -> f64 {
        let n = self.n_objects();
        let row = &self.confusion[truth * n..(truth + 1) * n];
        let total: u64 = row.iter().sum();
        if total == 0 {
            0.0
        } else {
            row[decided] as f64 / total as f64
        }
    }
}

/// Results of one policy in one environment, one entry per threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandBlock {
    /// The environment.
    pub environment: HandEnvironmentKind,
    /// The policy.
    pub policy: HandPolicy,
    /// Thresholds, ascending.
    pub theta: Vec<f64>,
    /// Trials per threshold.
    pub trials: usize,
    /// Statistics per threshold.
    pub stats: Vec<HandStats>,
}

/// Everything trials share: the model, the policies' ingredients, the limits.
#[derive(Debug, Clone)]
pub struct HandSetup {
    /// The object model.
    pub model: Arc<HandModel>,
    /// Builds the policies.
    pub factory: PolicyFactory,
    /// Stop-rule limits of every trial.
    pub limits: EpisodeLimits,
    /// Run seed.
    pub seed: u64,
}

/// The replay environment's shared state: the test split and its object rows.
#[derive(Debug, Clone)]
pub struct ReplaySplit {
    index: Arc<ReplayIndex>,
    table: Arc<LikelihoodTable>,
}

impl ReplaySplit {
    /// Indexes the test split `test` of space `space` and scores every grasp
    /// with `model` at its own orientation.
    ///
    /// Errors: a test split whose objects or orientations are not the model's
    /// (naming what differs), or an (orientation, object) class without test grasps.
    pub fn new(model: &HandModel, space: &ClassSpace, test: Arc<ContactSet>) -> Result<Self> {
        model.check_objects(&space.identity().labels, "the test data")?;
        if space.location() != model.data_space().location() {
            return Err(ExperimentError::InvalidConfig {
                field: "dataset",
                reason: format!(
                    "the test data's orientations {:?} are not the model's {:?}",
                    space.location().axes(),
                    model.data_space().location().axes()
                ),
            });
        }
        let index = Arc::new(ReplayIndex::new(space.clone(), test)?);
        let missing: Vec<usize> = (0..space.len())
            .filter(|&n| index.contacts_of(abp_core::JointClass(n)).is_empty())
            .collect();
        if let Some(&n) = missing.first() {
            let c = abp_core::JointClass(n);
            return Err(ExperimentError::ClassesWithoutContacts {
                what: "the replayed test split".into(),
                count: missing.len(),
                example: format!(
                    "orientation {} deg, object {:?}",
                    model.action_value(space.loc_of(c)),
                    space.identity().labels[space.id_of(c)]
                ),
            });
        }
        let rows = model.object_rows(index.set())?;
        let table = LikelihoodTable::from_log(&rows)?;
        Ok(Self {
            index,
            table: Arc::new(table),
        })
    }

    /// Number of recorded test grasps.
    pub fn len(&self) -> usize {
        self.index.set().len()
    }

    /// Whether the split is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Object of replay trial `trial`: uniform over the objects.
pub fn replay_object(seed: u64, trial: u64, n_objects: usize) -> usize {
    stream_rng(seed, &[START_KEY, trial]).random_range(0..n_objects)
}

struct TrialOutcome {
    truth: usize,
    decisions: Vec<HandDecision>,
}

/// The per-threshold runs a policy needs: one run over all thresholds, or one per threshold.
fn threshold_groups(policy: HandPolicy, theta: &[f64]) -> Vec<Vec<f64>> {
    if policy.reads_threshold() {
        theta.iter().map(|&t| vec![t]).collect()
    } else {
        vec![theta.to_vec()]
    }
}

/// Runs `n_trials` trials of one threshold group in parallel and aggregates them in order.
#[allow(clippy::too_many_arguments)] // the block's collaborators are distinct; a struct would only rename them
fn run_group<E, Mk, St>(
    setup: &HandSetup,
    policy: HandPolicy,
    thresholds: &[f64],
    n_trials: usize,
    make_env: Mk,
    start: St,
    observer: &dyn SweepObserver,
) -> Result<Vec<HandStats>>
where
    E: HandEnvironment,
    Mk: Fn() -> Result<E> + Sync,
    St: Fn(&mut E, u64) -> Result<usize> + Sync,
{
    let theta = policy.reads_threshold().then(|| thresholds[0]);
    let key = policy.config_key(theta);
    let space = setup.model.belief_space();
    // Fail early (and once) on a bad configuration rather than in every worker.
    setup.factory.build(policy, theta)?;
    make_env()?;
    let outcomes: Vec<Result<TrialOutcome>> = (0..n_trials as u64)
        .into_par_iter()
        .map_init(
            || {
                (
                    setup.factory.build(policy, theta).ok(),
                    make_env().ok(),
                    ActionScratch::new(Belief::uniform(space)),
                )
            },
            |(policy, env, scratch), trial| {
                let (Some(policy), Some(env)) = (policy.as_mut(), env.as_mut()) else {
                    return Err(ExperimentError::Internal {
                        what: "a policy or environment that fails to build on a worker".into(),
                    });
                };
                let truth = start(env, trial)?;
                let mut rng = stream_rng(setup.seed, &[POLICY_KEY, key, trial]);
                let mut decisions = vec![HandDecision::default(); thresholds.len()];
                run_action_episode(
                    env,
                    policy.as_mut() as &mut dyn ActionPolicy,
                    scratch,
                    thresholds,
                    setup.limits,
                    &mut rng,
                    &mut decisions,
                )?;
                observer.trial_done();
                Ok(TrialOutcome { truth, decisions })
            },
        )
        .collect();
    let identity = setup.model.identity();
    let mut stats = vec![HandStats::new(identity.len()); thresholds.len()];
    for outcome in outcomes {
        let o = outcome?;
        for (s, d) in stats.iter_mut().zip(&o.decisions) {
            s.push(identity, o.truth, d);
        }
    }
    Ok(stats)
}

/// Runs `policy` in the replay environment: `trials` trials per threshold of
/// `theta` (ascending), one shared trial for every threshold when the policy
/// does not read it, else one run per threshold.
pub fn run_simulated(
    setup: &HandSetup,
    split: &ReplaySplit,
    policy: HandPolicy,
    theta: &[f64],
    trials: usize,
    observer: &dyn SweepObserver,
) -> Result<HandBlock> {
    let n_id = setup.model.n_objects();
    let make_env = || ReplayHandEnvironment::new(Arc::clone(&split.index), &split.table);
    let start = |env: &mut ReplayHandEnvironment<'_>, trial: u64| -> Result<usize> {
        let object = replay_object(setup.seed, trial, n_id);
        env.start(object, derive_seed(setup.seed, &[REPLAY_KEY, trial]))?;
        Ok(object)
    };
    let mut stats = Vec::with_capacity(theta.len());
    for group in threshold_groups(policy, theta) {
        stats.extend(run_group(
            setup, policy, &group, trials, make_env, start, observer,
        )?);
    }
    Ok(HandBlock {
        environment: HandEnvironmentKind::Simulated,
        policy,
        theta: theta.to_vec(),
        trials,
        stats,
    })
}

/// The live hand simulator of the closed-loop runs, with its object labels.
#[derive(Debug, Clone)]
pub struct LiveHand {
    sim: HandSim,
    objects: Vec<String>,
}

impl LiveHand {
    /// A live simulator on `params` (its noise is re-seeded per trial).
    pub fn new(params: &abp_sim::HandSimParams) -> Result<Self> {
        Ok(Self {
            sim: HandSim::new(params, 0)?,
            objects: params.objects.iter().map(|o| o.label.clone()).collect(),
        })
    }

    /// The object labels.
    pub fn objects(&self) -> &[String] {
        &self.objects
    }
}

/// Runs `policy` in closed loop on the live hand: every object explored
/// `repeats` times per threshold of `theta`, every grasp synthesised anew.
pub fn run_live(
    setup: &HandSetup,
    hand: &LiveHand,
    policy: HandPolicy,
    theta: &[f64],
    repeats: usize,
    observer: &dyn SweepObserver,
) -> Result<HandBlock> {
    let model = &*setup.model;
    let n_id = model.n_objects();
    let make_env = || {
        Ok(LiveHandEnvironment::new(
            hand.sim.clone(),
            model,
            &hand.objects,
        )?)
    };
    let start = |env: &mut LiveHandEnvironment<'_, HandSim>, trial: u64| -> Result<usize> {
        let object = (trial % n_id as u64) as usize;
        let repeat = trial / n_id as u64;
        let sim = env.hand_mut();
        sim.set_object(object)?;
        sim.reseed(derive_seed(setup.seed, &[LIVE_KEY, object as u64, repeat]));
        Ok(object)
    };
    let trials = n_id * repeats;
    let mut stats = Vec::with_capacity(theta.len());
    for group in threshold_groups(policy, theta) {
        stats.extend(run_group(
            setup, policy, &group, trials, make_env, start, observer,
        )?);
    }
    Ok(HandBlock {
        environment: HandEnvironmentKind::Live,
        policy,
        theta: theta.to_vec(),
        trials,
        stats,
    })
}
