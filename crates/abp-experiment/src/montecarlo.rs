//! The Monte Carlo engine over the replay virtual environment (paper 000 Sec. IV).
//!
//! For one steering configuration, `trials` episodes are run in parallel
//! (rayon). Trial `k` draws its initial location and identity uniformly from a
//! stream keyed by `(run seed, k)` (common to every configuration, so
//! configurations are compared on the same starts), and its contacts and
//! policy noise from streams keyed by `(run seed, steering parameters, k)`.
//! Outcomes are aggregated in trial order, so results are bit-identical for
//! any number of threads.

use std::sync::Arc;

use abp_core::{ClassSpace, stream_rng};
use abp_filter::Belief;
use abp_loop::{Decision, EpisodeScratch, Step, run_episode};
use abp_policy::{
    ContactPredictor, FixationNoiseParams, FixationParams, FixationPoint, FixationWithNoise,
    InfoGainMoveParams, InfoGainMoves, MoveTargets, Policy,
};
use abp_sim::{ReplayIndex, ReplayTapper};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::environment::ReplayEnvironment;
use crate::likelihood_table::LikelihoodTable;
use crate::stats::MeanSe;
use crate::steering::Steering;
use crate::{ExperimentError, Result};

/// Seed-path key of the per-trial start (initial location and identity).
const START_KEY: u64 = 0x0053_5441_5254;

/// Everything a replay Monte Carlo run shares across trials and threads.
#[derive(Debug, Clone)]
pub struct ReplaySetup {
    /// The class space of the dataset.
    pub space: ClassSpace,
    /// The replayed (test) split, indexed by class.
    pub index: Arc<ReplayIndex>,
    /// Likelihood rows of `split`, one per recorded contact.
    pub table: Arc<LikelihoodTable>,
    /// Predictive rows for information-gain policies (`None` until built).
    pub predictor: Option<ContactPredictor>,
}

impl ReplaySetup {
    /// Adds the contact predictor of the information-gain policies (built by
    /// [`abp_loop::tapper_predictor`], the one construction the online sessions use too).
    pub fn with_predictor(mut self, predictor: ContactPredictor) -> Self {
        self.predictor = Some(predictor);
        self
    }
}

/// Parameters of one Monte Carlo run.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloParams {
    /// Identity thresholds, ascending.
    pub theta_id: Vec<f64>,
    /// Fixation point, physical units.
    pub fixation: Vec<f64>,
    /// Number of trials.
    pub trials: usize,
    /// Run seed.
    pub seed: u64,
    /// Contact cap.
    pub max_contacts: u32,
    /// Number of trajectories (the first trials) to keep.
    pub trajectories: usize,
}

/// Statistics of one (steering, `theta_id`) configuration.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct OutcomeStats {
    /// Decision time (contacts).
    pub taps: MeanSe,
    /// Location error per axis, axis units.
    pub err_loc: Vec<MeanSe>,
    /// Identity error, identity units (or error rate without values).
    pub err_id: MeanSe,
    /// Episodes that hit the contact cap.
    pub capped: u64,
}

impl OutcomeStats {
    fn new(n_axes: usize) -> Self {
        Self {
            err_loc: vec![MeanSe::default(); n_axes],
            ..Self::default()
        }
    }

    fn push(&mut self, space: &ClassSpace, truth_id: usize, d: &Decision) {
        self.taps.push(f64::from(d.contacts));
        let grid = space.location();
        for (a, axis) in grid.axes().iter().enumerate() {
            let diff = grid
                .coord(d.true_location, a)
                .abs_diff(grid.coord(d.location, a));
            self.err_loc[a].push(diff as f64 * axis.step);
        }
        self.err_id
            .push(space.identity().error(truth_id, d.identity));
        self.capped += u64::from(d.capped);
    }
}

/// A recorded trajectory (true location per contact) of one trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// True identity.
    pub identity: usize,
    /// True flat location per contact.
    pub true_location: Vec<usize>,
    /// MAP flat location per contact.
    pub map_location: Vec<usize>,
    /// Largest identity marginal per contact.
    pub max_identity: Vec<f64>,
}

/// Results of one steering configuration over every identity threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteeringResult {
    /// The steering configuration.
    pub steering: Steering,
    /// Identity thresholds, ascending.
    pub theta_id: Vec<f64>,
    /// Statistics per threshold.
    pub overall: Vec<OutcomeStats>,
    /// Statistics per threshold and initial flat location class (`[threshold][location]`).
    pub per_location: Vec<Vec<OutcomeStats>>,
    /// The first recorded trajectories.
    pub trajectories: Vec<Trajectory>,
}

struct TrialOutcome {
    start_location: usize,
    identity: usize,
    decisions: Vec<Decision>,
    trajectory: Option<Vec<Step>>,
}

/// Start of trial `trial`: (flat initial location, identity), uniform.
pub fn trial_start(space: &ClassSpace, seed: u64, trial: u64) -> (usize, usize) {
    let mut rng = stream_rng(seed, &[START_KEY, trial]);
    let location = rng.random_range(0..space.n_loc());
    let identity = rng.random_range(0..space.n_id());
    (location, identity)
}

/// Builds the policy of a steering configuration. Information gain needs
/// `setup.predictor` (see [`ReplaySetup::with_predictor`]).
pub fn build_policy(
    setup: &ReplaySetup,
    steering: &Steering,
    fixation: &[f64],
) -> Result<Box<dyn Policy>> {
    let space = &setup.space;
    Ok(match *steering {
        Steering::Fixation { theta_loc, sigma } if sigma > 0.0 => {
            let sigmas = vec![sigma; space.location().n_axes()];
            let params = FixationNoiseParams::new(fixation, theta_loc, sigmas);
            Box::new(FixationWithNoise::new(space.location(), &params)?)
        }
        Steering::Fixation { theta_loc, .. } => Box::new(FixationPoint::new(
            space.location(),
            &FixationParams::new(fixation, theta_loc),
        )?),
        Steering::InfoGain => {
            let Some(predictor) = &setup.predictor else {
                return Err(ExperimentError::Internal {
                    what: "information-gain steering without a contact predictor".into(),
                });
            };
            Box::new(InfoGainMoves::new(
                space,
                predictor.clone(),
                &info_gain_params(space),
            )?)
        }
    })
}

/// Information-gain parameters of the SOLID sweep: candidate targets every
/// second class on each axis (plus staying put), default pruning.
pub fn info_gain_params(space: &ClassSpace) -> InfoGainMoveParams {
    InfoGainMoveParams::new(MoveTargets::Stride(vec![2; space.location().n_axes()]))
}

/// Runs one steering configuration.
pub fn run_steering(
    setup: &ReplaySetup,
    steering: &Steering,
    params: &MonteCarloParams,
) -> Result<SteeringResult> {
    run_steering_observed(setup, steering, params, &crate::observer::Silent)
}

/// Runs one steering configuration, reporting each finished trial to `observer`.
pub fn run_steering_observed(
    setup: &ReplaySetup,
    steering: &Steering,
    params: &MonteCarloParams,
    observer: &dyn crate::observer::SweepObserver,
) -> Result<SteeringResult> {
    let space = &setup.space;
    let n_thr = params.theta_id.len();
    let key = steering.seed_key();
    // Fail early (and once) on a bad configuration rather than in every worker.
    build_policy(setup, steering, &params.fixation)?;
    let replay = ReplayTapper::new(Arc::clone(&setup.index), 0)?;
    let outcomes: Vec<Result<TrialOutcome>> = (0..params.trials as u64)
        .into_par_iter()
        .map_init(
            || {
                let env = ReplayEnvironment::new(replay.clone(), &setup.table, space.location());
                let scratch = EpisodeScratch::new(Belief::uniform(space));
                (
                    build_policy(setup, steering, &params.fixation).ok(),
                    env,
                    scratch,
                )
            },
            |(policy, env, scratch), trial| {
                let policy = policy.as_mut().ok_or_else(|| ExperimentError::Internal {
                    what: "a policy that fails to build on a worker".into(),
                })?;
                let (start_location, identity) = trial_start(space, params.seed, trial);
                env.start(
                    identity,
                    start_location,
                    abp_core::derive_seed(params.seed, &[key, trial, 0]),
                )?;
                let mut rng = stream_rng(params.seed, &[key, trial, 1]);
                let mut decisions = vec![Decision::default(); n_thr];
                let mut traj = ((trial as usize) < params.trajectories).then(Vec::new);
                run_episode(
                    env,
                    policy.as_mut(),
                    scratch,
                    &params.theta_id,
                    params.max_contacts,
                    &mut rng,
                    &mut decisions,
                    traj.as_mut(),
                )?;
                observer.trial_done();
                Ok(TrialOutcome {
                    start_location,
                    identity,
                    decisions,
                    trajectory: traj,
                })
            },
        )
        .collect();
    // The first error in trial order, whatever the thread schedule.
    let outcomes = outcomes
        .into_iter()
        .collect::<Result<Vec<TrialOutcome>>>()?;
    // Thresholds are independent: each one's statistics are summed in trial order
    // (so bit-identical for any thread count), thresholds in parallel.
    let n_axes = space.location().n_axes();
    let (overall, per_location): (Vec<OutcomeStats>, Vec<Vec<OutcomeStats>>) = (0..n_thr)
        .into_par_iter()
        .map(|j| {
            let mut all = OutcomeStats::new(n_axes);
            let mut per = vec![OutcomeStats::new(n_axes); space.n_loc()];
            for o in &outcomes {
                let d = &o.decisions[j];
                all.push(space, o.identity, d);
                per[o.start_location].push(space, o.identity, d);
            }
            (all, per)
        })
        .unzip();
    let trajectories = outcomes
        .into_iter()
        .filter_map(|o| {
            o.trajectory.map(|steps| Trajectory {
                identity: o.identity,
                true_location: steps.iter().map(|s| s.true_location).collect(),
                map_location: steps.iter().map(|s| s.map_location).collect(),
                max_identity: steps.iter().map(|s| s.max_identity).collect(),
            })
        })
        .collect();
    Ok(SteeringResult {
        steering: *steering,
        theta_id: params.theta_id.clone(),
        overall,
        per_location,
        trajectories,
    })
}
