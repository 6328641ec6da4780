//! The RL sweep on the one runner ([`crate::runner`]): its parts (the
//! brute-force map and its first half, shared by every shard; the learning run;
//! one block per (learner, ratio) of the risk sweep and the learner
//! comparison), its manifest and its outcome.

use std::collections::BTreeMap;
use std::path::PathBuf;

use abp_bandit::LearnerSpec;
use serde::{Deserialize, Serialize};

use super::brute_force::{self, BruteForce, BruteForceMap, BruteForceParams, run_brute_force};
use super::config::{ResolvedRlSweep, RlSweepConfig};
use super::learning::{
    BlockParams, LearningBlock, PerceptionBandit, RunSummary, Trace, run_block, run_learner,
};
use crate::check::Check;
use crate::montecarlo::ReplaySetup;
use crate::observer::SweepObserver;
use crate::parts_manifest::{PartTimings, PartsManifest};
use crate::prepare::{prepare_replay, resolve_dataset};
use crate::runner::{PartSpec, RunTimes, Sweep, SweepOptions};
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

/// `manifest.ron` of an RL sweep folder (kind `"rl"`).
pub type RlManifest = PartsManifest<ResolvedRlSweep, RlTimings>;

impl PartTimings for RlTimings {
    fn parts_s(&self) -> &BTreeMap<String, f64> {
        &self.parts_s
    }

    fn parts_s_mut(&mut self) -> &mut BTreeMap<String, f64> {
        &mut self.parts_s
    }

    fn cleared(&self) -> Self {
        RlTimings {
            prepare_s: self.prepare_s,
            ..RlTimings::default()
        }
    }

    fn carried(&self, previous: &Self) -> Self {
        RlTimings {
            prepare_s: self.prepare_s,
            ..previous.clone()
        }
    }

    fn record_group(&mut self, group: &str, seconds: f64) {
        match group {
            BRUTE_GROUP => self.brute_force_s = Some(seconds),
            LEARNING_GROUP => self.learning_run_s = Some(seconds),
            _ => {}
        }
    }

    fn record_run(&mut self, run: &RunTimes) {
        if let Some(s) = run.group(RISK_GROUP) {
            self.risk_sweep_s = Some(s);
        }
        if let Some(s) = run.group(COMPARISON_GROUP) {
            self.comparison_s = Some(s);
        }
    }
}

/// One part file of an RL sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RlPart {
    /// The brute-force map and the fixed-arm run (Figs. 4-5).
    BruteForce(BruteForce),
    /// The map of the first half of the brute-force episodes (split-half optimum).
    Half(BruteForceMap),
    /// The learning run (Fig. 6).
    LearningRun(LearningRunPart),
    /// One (learner, ratio) block of the risk sweep or the comparison.
    Block(LearningBlock),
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
    /// All results (`None` when only a shard ran).
    pub results: Option<RlResults>,
    /// The checks of the paper's findings (empty when only a shard ran).
    pub checks: Vec<Check>,
    /// Timings (as in the manifest).
    pub timings: RlTimings,
    /// Parts skipped because `--resume` found them finished.
    pub skipped: usize,
}

const BRUTE_GROUP: &str = "brute_force";
const HALF_GROUP: &str = "brute_force_half";
const LEARNING_GROUP: &str = "learning_run";
const RISK_GROUP: &str = "risk_sweep";
const COMPARISON_GROUP: &str = "comparison";

/// A learning block to run: its learner, ratio and size.
struct BlockJob {
    spec: LearnerSpec,
    ratio: f64,
    trials: usize,
    repeats: usize,
}

impl BlockJob {
    fn done(&self, block: &LearningBlock) -> bool {
        block.learner == self.spec
            && block.ratio == self.ratio
            && block.trials == self.trials
            && block.runs.len() == self.repeats
    }
}

/// What a part is: part 0 the brute-force map, 1 the learning run, then the
/// risk-sweep blocks, then the comparison blocks, last (for maps of 2 or more
/// episodes) the first half of the map.
enum PartKind {
    BruteForce,
    LearningRun,
    Block(BlockJob),
    Half,
}

fn part_kinds(config: &ResolvedRlSweep) -> Vec<(PartSpec, PartKind)> {
    let parts = |name: String| format!("parts/{name}");
    let mut all = vec![
        (
            PartSpec::new(
                parts("brute_force.ron".into()),
                "brute-force map".into(),
                config.episodes * config.arms.fixation().len(),
                BRUTE_GROUP,
            )
            .shared(),
            PartKind::BruteForce,
        ),
        (
            PartSpec::new(
                parts("learning_run.ron".into()),
                "learning run".into(),
                config.learning_run.trials,
                LEARNING_GROUP,
            )
            .at_stage(1),
            PartKind::LearningRun,
        ),
    ];
    let rs = &config.risk_sweep;
    let cmp = &config.comparison;
    let mut blocks: Vec<(String, &'static str, usize, BlockJob)> = rs
        .ratios
        .iter()
        .enumerate()
        .map(|(j, &ratio)| {
            let job = BlockJob {
                spec: rs.learners[0],
                ratio,
                trials: rs.trials,
                repeats: rs.repeats,
            };
            (format!("risk-{j:03}.ron"), RISK_GROUP, 2, job)
        })
        .collect();
    for (k, spec) in cmp.learners.iter().enumerate() {
        for (j, &ratio) in cmp.ratios.iter().enumerate() {
            let job = BlockJob {
                spec: *spec,
                ratio,
                trials: cmp.trials,
                repeats: cmp.repeats,
            };
            blocks.push((
                format!("compare-{k:02}-{}-{j:02}.ron", spec.name()),
                COMPARISON_GROUP,
                3,
                job,
            ));
        }
    }
    for (file, group, stage, job) in blocks {
        let index = all.len();
        let label = format!(
            "#{index} {} alpha/beta={:.4} ({} x {} trials)",
            job.spec.name(),
            job.ratio,
            job.repeats,
            job.trials
        );
        let spec = PartSpec::new(parts(file), label, job.trials * job.repeats, group);
        all.push((spec.at_stage(stage), PartKind::Block(job)));
    }
    if config.episodes >= 2 {
        // The first half of the map's episodes, for the optimum chosen on one half
        // and scored on the other (silent: not counted in the progress).
        let spec = PartSpec::new(
            parts("brute_force_half.ron".into()),
            "brute-force map, first half".into(),
            0,
            HALF_GROUP,
        );
        all.push((spec.shared().quiet(), PartKind::Half));
    }
    all
}

/// The RL sweep on the runner.
pub(crate) struct RlSweep {
    setup: ReplaySetup,
    config: ResolvedRlSweep,
    kinds: Vec<PartKind>,
}

fn wrong_part(index: usize) -> ExperimentError {
    ExperimentError::Internal {
        what: format!("RL part {index} holds another kind of part than its index says"),
    }
}

impl RlSweep {
    fn brute_params(&self, trajectories: usize) -> BruteForceParams {
        let c = &self.config;
        BruteForceParams {
            episodes: c.episodes,
            max_contacts: c.max_contacts,
            seed: c.seed,
            fixed_arm: c.fixed_arm,
            trajectories,
        }
    }
}

impl Sweep for RlSweep {
    const KIND: &'static str = "rl";
    type Manifest = RlManifest;
    type Part = RlPart;
    type Results = RlResults;

    fn parts(manifest: &RlManifest) -> Vec<PartSpec> {
        part_kinds(&manifest.config)
            .into_iter()
            .map(|(spec, _)| spec)
            .collect()
    }

    fn accepts(&self, index: usize, part: &RlPart) -> bool {
        let c = &self.config;
        let lr = &c.learning_run;
        match (self.kinds.get(index), part) {
            (Some(PartKind::BruteForce), RlPart::BruteForce(b)) => {
                b.map.arms == c.arms && b.map.episodes == c.episodes
            }
            (Some(PartKind::Half), RlPart::Half(h)) => {
                h.arms == c.arms && h.episodes == c.episodes / 2
            }
            (Some(PartKind::LearningRun), RlPart::LearningRun(p)) => {
                p.learner == lr.learner && p.ratio == lr.ratio && p.trace.arms.len() == lr.trials
            }
            (Some(PartKind::Block(job)), RlPart::Block(b)) => job.done(b),
            _ => false,
        }
    }

    fn parallel_parts(&self) -> bool {
        true
    }

    fn run_part(
        &self,
        index: usize,
        done: &[Option<RlPart>],
        observer: &dyn SweepObserver,
    ) -> Result<RlPart> {
        let c = &self.config;
        let setup = &self.setup;
        let map = || match done.first() {
            Some(Some(RlPart::BruteForce(b))) => Ok(&b.map),
            _ => Err(wrong_part(0)),
        };
        Ok(
            match self.kinds.get(index).ok_or_else(|| wrong_part(index))? {
                PartKind::BruteForce => RlPart::BruteForce(run_brute_force(
                    setup,
                    &c.arms,
                    &self.brute_params(c.trajectories),
                    observer,
                )?),
                PartKind::Half => RlPart::Half(brute_force::run_brute_force_half(
                    setup,
                    &c.arms,
                    &self.brute_params(0),
                )?),
                PartKind::LearningRun => {
                    let lr = &c.learning_run;
                    let mut bandit = PerceptionBandit::new(setup, &c.arms, c.max_contacts, c.seed)?;
                    let trace =
                        run_learner(&mut bandit, &lr.learner, lr.ratio, lr.trials, 0, observer)?;
                    let summary = trace.summarise(
                        map()?,
                        lr.ratio,
                        c.final_window,
                        c.comparison.regret_every,
                        0,
                    )?;
                    RlPart::LearningRun(LearningRunPart {
                        learner: lr.learner,
                        ratio: lr.ratio,
                        trace,
                        summary,
                    })
                }
                PartKind::Block(job) => {
                    let params = BlockParams {
                        setup,
                        map: map()?,
                        max_contacts: c.max_contacts,
                        seed: c.seed,
                        trials: job.trials,
                        repeats: job.repeats,
                        final_window: c.final_window,
                        regret_every: c.comparison.regret_every,
                    };
                    RlPart::Block(run_block(&params, &job.spec, job.ratio, observer)?)
                }
            },
        )
    }

    fn join(manifest: &RlManifest, parts: Vec<RlPart>) -> Result<RlResults> {
        let kinds = part_kinds(&manifest.config);
        let mut brute = None;
        let mut learning = None;
        let mut split_half = None;
        let (mut risk_sweep, mut comparison) = (Vec::new(), Vec::new());
        for (index, ((spec, _), part)) in kinds.iter().zip(parts).enumerate() {
            match part {
                RlPart::BruteForce(b) => brute = Some(b),
                RlPart::Half(h) => split_half = Some(h),
                RlPart::LearningRun(l) => learning = Some(l),
                RlPart::Block(b) if spec.group == RISK_GROUP => risk_sweep.push(b),
                RlPart::Block(b) if spec.group == COMPARISON_GROUP => comparison.push(b),
                RlPart::Block(_) => return Err(wrong_part(index)),
            }
        }
        let results = RlResults {
            brute_force: brute.ok_or_else(|| wrong_part(0))?,
            learning_run: learning.ok_or_else(|| wrong_part(1))?,
            risk_sweep,
            comparison,
            split_half,
        };
        Ok(results)
    }
}

/// Prepares the RL sweep of paper 001 for the runner: resolves and reads the
/// dataset, trains the model and builds the manifest.
pub(crate) fn prepare_rl(
    config: &RlSweepConfig,
    options: &SweepOptions,
) -> Result<(RlSweep, RlManifest)> {
    let dir = resolve_dataset(&config.dataset, &options.datasets_root)?;
    let prepared = prepare_replay(&dir, &config.model)?;
    let resolved = config.resolve(&prepared.setup.space)?;
    let manifest = RlManifest {
        kind: "rl".into(),
        config: resolved.clone(),
        space: prepared.setup.space.clone(),
        dataset_dir: dir.clone(),
        dataset_checksum: prepared.checksum.clone(),
        git_revision: options.git_revision.clone(),
        shard: options.shard,
        timings: RlTimings {
            prepare_s: prepared.seconds,
            ..RlTimings::default()
        },
    };
    let sweep = RlSweep {
        setup: prepared.setup,
        kinds: part_kinds(&resolved).into_iter().map(|(_, k)| k).collect(),
        config: resolved,
    };
    Ok((sweep, manifest))
}
