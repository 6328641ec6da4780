//! The Monte Carlo of the exploration experiment: the policies and the trials.

use abp_core::{SeedStream, stream_rng};
use abp_filter::Belief;
use abp_loop::{ActionDecision, ActionScratch, EpisodeLimits, run_action_episode};
use abp_policy::{
    ActionPolicy, ContactPredictor, ExplorationParams, InfoGainActionParams, InfoGainActions,
    InfoGainConfirmed, InfoGainParams, InfoGainReliable, InfoGainRobust, InfoGainSpread,
    IntrinsicMotivation, IntrinsicParams, IntrinsicProgress, LogLossActions, Objective,
    RandomExploration,
};
use rand::{Rng, RngExt};

use super::setup::{ENV_KEY, OBJECT_KEY, POLICY_KEY, Setup, TestEnv, invalid};
use super::{ExploreConfig, ExplorePolicy};
use crate::{MeanSe, Result};

/// One (policy, threshold) result.
#[derive(Debug, Clone, PartialEq)]
pub struct ExploreRow {
    /// The policy.
    pub policy: ExplorePolicy,
    /// The threshold.
    pub theta: f64,
    /// Contacts per trial.
    pub contacts: MeanSe,
    /// Misclassification per trial (0/1).
    pub error: MeanSe,
    /// Trials stopped by the cap.
    pub capped: u64,
}

/// The non-adaptive baseline: the initial exploration, then one action repeated.
struct Fixed {
    initial: abp_policy::InitialExploration,
    action: usize,
    step: usize,
}

impl ActionPolicy for Fixed {
    fn name(&self) -> &str {
        "best_fixed"
    }

    fn n_actions(&self) -> usize {
        self.initial.n_actions()
    }

    fn choose(&mut self, _belief: &Belief, _rng: &mut dyn Rng) -> abp_policy::Result<usize> {
        let step = self.step;
        self.step += 1;
        Ok(self.initial.at(step).unwrap_or(self.action))
    }

    fn reset(&mut self) {
        self.step = 0;
    }
}

pub(super) fn info_params(n_id: usize) -> InfoGainParams {
    InfoGainParams {
        objective: Objective::Entropy,
        max_hypotheses: n_id,
        mass_fraction: 1.0,
    }
}

/// The predictor policy `p` ranks by: the tempered one, the session one, else the held-out training rows.
pub(super) fn predictor_of(s: &Setup, p: ExplorePolicy) -> Result<&ContactPredictor> {
    if p.is_tempered() {
        Ok(&s.tempered)
    } else if p.is_session() {
        s.session
            .as_ref()
            .map(|x| &x.predictor)
            .ok_or_else(|| invalid("policies", format!("{} needs split: Session", p.name())))
    } else {
        Ok(&s.predictor)
    }
}

pub(super) fn build(s: &Setup, p: ExplorePolicy, theta: f64) -> Result<Box<dyn ActionPolicy>> {
    let init = || ExplorationParams::new(s.initial.clone()).check(s.n_act);
    let predictor = predictor_of(s, p)?;
    let session_candidates = s.session.as_ref().map_or(1, |x| x.summary.candidates);
    let gain = |initial: Vec<usize>| {
        InfoGainActions::new(
            &s.belief_space,
            predictor.clone(),
            &InfoGainActionParams::new(initial, info_params(s.n_id)),
        )
    };
    Ok(match p {
        ExplorePolicy::Random => Box::new(RandomExploration::from_valid(init()?)),
        ExplorePolicy::Intrinsic => Box::new(IntrinsicMotivation::new(
            s.n_act,
            &IntrinsicParams::new(s.initial.clone(), theta),
        )?),
        ExplorePolicy::IntrinsicProgress => Box::new(IntrinsicProgress::new(init()?, theta)?),
        ExplorePolicy::InfoGain
        | ExplorePolicy::InfoGainTempered
        | ExplorePolicy::InfoGainSession => Box::new(gain(s.initial.clone())?),
        ExplorePolicy::InfoGainSpread
        | ExplorePolicy::InfoGainTemperedSpread
        | ExplorePolicy::InfoGainSessionSpread => {
            Box::new(InfoGainSpread::new(gain(Vec::new())?, init()?)?)
        }
        ExplorePolicy::InfoGainSessionRobust => Box::new(InfoGainRobust::new(
            gain(Vec::new())?,
            init()?,
            session_candidates,
        )?),
        ExplorePolicy::InfoGainRobust | ExplorePolicy::InfoGainTemperedRobust => Box::new(
            InfoGainRobust::new(gain(Vec::new())?, init()?, s.candidates)?,
        ),
        ExplorePolicy::LogLoss => Box::new(LogLossActions::new(
            &s.belief_space,
            predictor.clone(),
            init()?,
            1,
        )?),
        ExplorePolicy::LogLossRobust => Box::new(LogLossActions::new(
            &s.belief_space,
            predictor.clone(),
            init()?,
            s.candidates,
        )?),
        ExplorePolicy::LogLossMixed => Box::new(
            LogLossActions::new(&s.belief_space, predictor.clone(), init()?, 1)?.alternating(),
        ),
        ExplorePolicy::InfoGainBlocked => Box::new(InfoGainRobust::new(
            gain(Vec::new())?,
            init()?,
            s.blocked_candidates,
        )?),
        ExplorePolicy::InfoGainConfirmed => {
            Box::new(InfoGainConfirmed::new(gain(Vec::new())?, init()?, 1)?)
        }
        ExplorePolicy::InfoGainConfirmedRobust => Box::new(InfoGainConfirmed::new(
            gain(Vec::new())?,
            init()?,
            s.candidates,
        )?),
        ExplorePolicy::InfoGainReliable => {
            Box::new(InfoGainReliable::new(gain(Vec::new())?, init()?, 1)?)
        }
        ExplorePolicy::InfoGainReliableRobust => Box::new(InfoGainReliable::new(
            gain(Vec::new())?,
            init()?,
            s.candidates,
        )?),
        ExplorePolicy::BestFixed => Box::new(Fixed {
            initial: init()?,
            action: s.best_fixed,
            step: 0,
        }),
    })
}

fn theta_key(p: ExplorePolicy, theta: f64) -> u64 {
    if p.reads_threshold() {
        SeedStream::key_f64(theta)
    } else {
        u64::MAX
    }
}

/// The Monte Carlo: every (policy, threshold group) is one job with its own
/// streams (policy and environment keyed by run seed, policy and threshold; the
/// true classes from one stream, the same sequence for every job), so the jobs
/// run on the rayon pool in any order and the rows are identical for any
/// thread count.
pub(super) fn monte_carlo(config: &ExploreConfig, s: &Setup) -> Result<Vec<ExploreRow>> {
    use rayon::prelude::*;
    let mut theta = config.theta.clone();
    theta.sort_by(f64::total_cmp);
    theta.dedup();
    let mut jobs: Vec<(ExplorePolicy, Vec<f64>)> = Vec::new();
    for &p in &config.policies {
        if p.reads_threshold() {
            jobs.extend(theta.iter().map(|&t| (p, vec![t])));
        } else {
            jobs.push((p, theta.clone()));
        }
    }
    let rows: Vec<Vec<ExploreRow>> = jobs
        .par_iter()
        .map(|(p, g)| run_group(config, s, *p, g))
        .collect::<Result<_>>()?;
    Ok(rows.into_iter().flatten().collect())
}

/// The trials of policy `p` for the thresholds `g` (one trial serves them all).
fn run_group(
    config: &ExploreConfig,
    s: &Setup,
    p: ExplorePolicy,
    g: &[f64],
) -> Result<Vec<ExploreRow>> {
    let limits = EpisodeLimits {
        min_contacts: s.initial.len().max(1) as u32,
        max_contacts: s.max_contacts,
    };
    let tk = theta_key(p, g[0]);
    let mut policy = build(s, p, g[0])?;
    let mut rng = stream_rng(config.seed, &[POLICY_KEY, p.key(), tk]);
    // The same sequence of true classes for every policy and threshold.
    let mut objects = stream_rng(config.seed, &[OBJECT_KEY]);
    let mut env = TestEnv {
        setup: s,
        object: 0,
        rng: stream_rng(config.seed, &[ENV_KEY, p.key(), tk]),
    };
    let mut scratch = ActionScratch::new(Belief::uniform(&s.belief_space));
    let mut decisions = vec![ActionDecision::default(); g.len()];
    let mut acc: Vec<ExploreRow> = g
        .iter()
        .map(|&t| ExploreRow {
            policy: p,
            theta: t,
            contacts: MeanSe::default(),
            error: MeanSe::default(),
            capped: 0,
        })
        .collect();
    for _ in 0..config.trials {
        env.object = objects.random_range(0..s.n_id);
        let truth = env.object;
        run_action_episode(
            &mut env,
            policy.as_mut(),
            &mut scratch,
            g,
            limits,
            &mut rng,
            &mut decisions,
        )?;
        for (r, d) in acc.iter_mut().zip(&decisions) {
            r.contacts.push(f64::from(d.contacts));
            r.error.push(f64::from(u8::from(d.object != truth)));
            r.capped += u64::from(d.capped);
        }
    }
    Ok(acc)
}
