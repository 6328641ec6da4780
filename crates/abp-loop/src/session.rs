//! Online sessions: the robot's own event loop drives the perception loop one
//! contact at a time. No thread pool, no Monte Carlo; the same parts as
//! [`crate::run_episode`] and [`crate::run_action_episode`].
//!
//! A location-steered session ([`TapperSession`], paper 000):
//!
//! 1. the robot taps and calls [`TapperSession::observe`] with the contact;
//! 2. the returned [`TapperStep`] carries the marginals, any decision, and the
//!    policy's `next_move` (classes per axis);
//! 3. the robot executes the move (clamped to its reach) and reports what it
//!    executed with [`TapperSession::moved`]; the belief is shifted by it
//!    ([P000 Eq. 10]); then back to 1.
//!
//! An action-chosen session ([`ActionSession`], paper 002): the robot takes the
//! contact of [`ActionSession::next_action`] and calls
//! [`ActionSession::observe`]; the step names the next action.

use std::sync::Arc;

use abp_core::{ClassMove, ContactRef, stream_rng};
use abp_filter::Belief;
use abp_model::HistogramModel;
use abp_policy::{ActionPolicy, Policy};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

use crate::episode::{ActionScratch, EpisodeLimits, EpisodeScratch, check_policy_actions};
use crate::error::check_len;
use crate::thresholds::check_thresholds;
use crate::{ActionModel, Evidence, LoopError, Result};

/// Seed-path key of a session's policy stream.
const SESSION_KEY: u64 = 0x0053_4553_5349_4f4e;

/// How a session decides and when it gives up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionParams {
    /// Identity thresholds, ascending, each in (0, 1); one session decides them all.
    pub thresholds: Vec<f64>,
    /// Contact cap (at least 1): undecided thresholds get the MAP decision here.
    pub max_contacts: u32,
    /// Action sessions: the stop rule applies from this contact on (at least 1).
    pub min_contacts: u32,
    /// Seed of the policy's random stream (`abp_core::stream_rng(seed, [SESSION_KEY])`).
    pub seed: u64,
}

impl SessionParams {
    /// `thresholds` with a cap of 100 contacts, the stop rule from the first
    /// contact on, and seed 0.
    pub fn new(thresholds: impl Into<Vec<f64>>) -> Self {
        Self {
            thresholds: thresholds.into(),
            max_contacts: 100,
            min_contacts: 1,
            seed: 0,
        }
    }

    /// Errors naming the field when a parameter is out of its range.
    pub fn check(&self) -> Result<()> {
        check_thresholds(&self.thresholds)?;
        if self.max_contacts == 0 {
            return Err(LoopError::InvalidParams {
                field: "max_contacts",
                reason: "must be at least 1".into(),
            });
        }
        if self.min_contacts == 0 || self.min_contacts > self.max_contacts {
            return Err(LoopError::InvalidParams {
                field: "min_contacts",
                reason: format!(
                    "{} is outside 1..={} (max_contacts)",
                    self.min_contacts, self.max_contacts
                ),
            });
        }
        Ok(())
    }

    /// The policy's random stream of a session with these parameters (also what
    /// [`crate::run_episode`] must be given to repeat a session exactly).
    pub fn policy_rng(&self) -> Pcg64Mcg {
        stream_rng(self.seed, &[SESSION_KEY])
    }
}

/// A threshold decided by a session.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThresholdDecision {
    /// The threshold.
    pub threshold: f64,
    /// Contacts used.
    pub contacts: u32,
    /// The MAP identity (object) decided.
    pub identity: usize,
    /// The MAP flat location at the decision (location-steered sessions only).
    pub location: Option<usize>,
    /// Whether the contact cap was hit before the threshold was crossed.
    pub capped: bool,
}

fn decisions_for(
    thresholds: &[f64],
    range: std::ops::Range<usize>,
    contacts: u32,
    identity: usize,
    location: Option<usize>,
    capped: bool,
) -> Vec<ThresholdDecision> {
    thresholds[range]
        .iter()
        .map(|&threshold| ThresholdDecision {
            threshold,
            contacts,
            identity,
            location,
            capped,
        })
        .collect()
}

/// What one contact of a location-steered session gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TapperStep {
    /// Contacts so far.
    pub contacts: u32,
    /// `P(w_i | z_1:t)`, one entry per identity ([P000 Eq. 6]).
    pub identity_marginal: Vec<f64>,
    /// `P(x_l | z_1:t)`, one entry per flat location ([P000 Eq. 5]).
    pub location_marginal: Vec<f64>,
    /// MAP identity.
    pub map_identity: usize,
    /// MAP flat location.
    pub map_location: usize,
    /// Largest identity marginal.
    pub max_identity: f64,
    /// Thresholds decided at this contact (or all undecided ones, capped, at the cap).
    pub decisions: Vec<ThresholdDecision>,
    /// Every threshold decided, or the contact cap reached.
    pub done: bool,
    /// The move the policy asks for before the next contact (`None` when done
    /// or when it asks to stay): execute it and report it with [`TapperSession::moved`].
    pub next_move: Option<ClassMove>,
}

/// A location-steered online session over a trained histogram model.
pub struct TapperSession {
    model: Arc<HistogramModel>,
    policy: Box<dyn Policy>,
    params: SessionParams,
    scratch: EpisodeScratch,
    log_lik: Vec<f64>,
    location_marginal: Vec<f64>,
    rng: Pcg64Mcg,
    pending: Option<ClassMove>,
    done: bool,
}

impl std::fmt::Debug for TapperSession {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TapperSession")
            .field("policy", &self.policy.name())
            .field("params", &self.params)
            .field("contacts", &self.scratch.contacts())
            .field("pending", &self.pending)
            .field("done", &self.done)
            .finish_non_exhaustive()
    }
}

impl TapperSession {
    /// A session from a uniform belief over `model`'s classes.
    ///
    /// Errors when `params` is out of range.
    pub fn new(
        model: Arc<HistogramModel>,
        policy: Box<dyn Policy>,
        params: SessionParams,
    ) -> Result<Self> {
        params.check()?;
        let space = model.space();
        let mut session = Self {
            scratch: EpisodeScratch::new(Belief::uniform(space)),
            log_lik: vec![0.0; space.len()],
            location_marginal: vec![0.0; space.n_loc()],
            rng: params.policy_rng(),
            model,
            policy,
            params,
            pending: None,
            done: false,
        };
        session.reset();
        Ok(session)
    }

    /// Starts a new trial: uniform belief, the policy reset, the random stream
    /// restarted from the seed (so a reset session repeats itself exactly).
    pub fn reset(&mut self) {
        self.scratch.restart();
        self.policy.reset();
        self.rng = self.params.policy_rng();
        self.pending = None;
        self.done = false;
    }

    /// Scores `contact` with the model ([P000 Eq. 2]) and takes it.
    ///
    /// Errors: the contact's shape differs from the model's, a move is pending
    /// ([`LoopError::MovePending`]), or the session is done.
    pub fn observe(&mut self, contact: ContactRef<'_>) -> Result<TapperStep> {
        self.ready()?;
        self.model.log_likelihood_into(contact, &mut self.log_lik)?;
        let log_lik = std::mem::take(&mut self.log_lik);
        let step = self.take(Evidence::LogLikelihood(&log_lik));
        self.log_lik = log_lik;
        step
    }

    /// Takes a contact the caller scored: `row` is `log P(z | c_n)` over every
    /// joint class (location-major).
    pub fn observe_log_likelihood(&mut self, row: &[f64]) -> Result<TapperStep> {
        self.ready()?;
        check_len("log-likelihood row", self.model.space().len(), row.len())?;
        self.take(Evidence::LogLikelihood(row))
    }

    /// Reports the move the robot executed after a step that asked for one
    /// (the requested move, or less where the robot's reach clamped it);
    /// the belief is shifted by it ([P000 Eq. 10]).
    pub fn moved(&mut self, executed: &ClassMove) -> Result<()> {
        if self.pending.is_none() {
            return Err(LoopError::NoMoveRequested);
        }
        self.scratch.shift(executed)?;
        self.pending = None;
        Ok(())
    }

    /// The joint belief.
    pub fn belief(&self) -> &Belief {
        self.scratch.belief()
    }

    /// The measurement model.
    pub fn model(&self) -> &HistogramModel {
        &self.model
    }

    /// The parameters.
    pub fn params(&self) -> &SessionParams {
        &self.params
    }

    /// Contacts of the current trial.
    pub fn contacts(&self) -> u32 {
        self.scratch.contacts()
    }

    /// Whether every threshold is decided or the contact cap was reached.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The move asked for and not yet reported, if any.
    pub fn pending_move(&self) -> Option<&ClassMove> {
        self.pending.as_ref()
    }

    fn ready(&self) -> Result<()> {
        if self.done {
            return Err(LoopError::SessionDone {
                contacts: self.scratch.contacts(),
            });
        }
        if let Some(requested) = &self.pending {
            return Err(LoopError::MovePending {
                requested: requested.deltas().to_vec(),
            });
        }
        Ok(())
    }

    fn take(&mut self, evidence: Evidence<'_>) -> Result<TapperStep> {
        let thresholds = &self.params.thresholds;
        let absorbed = self.scratch.absorb(evidence, thresholds)?;
        let belief = self.scratch.belief();
        let map_location = belief.map_location();
        let map_identity = belief.map_identity();
        belief.location_marginal_into(&mut self.location_marginal)?;
        let contacts = self.scratch.contacts();
        let mut decisions = match absorbed.crossed {
            Some((range, identity)) => decisions_for(
                thresholds,
                range,
                contacts,
                identity,
                Some(map_location),
                false,
            ),
            None => Vec::new(),
        };
        let capped = contacts >= self.params.max_contacts;
        if capped && !self.scratch.all_decided(thresholds) {
            decisions.extend(decisions_for(
                thresholds,
                self.scratch.first_undecided()..thresholds.len(),
                contacts,
                map_identity,
                Some(map_location),
                true,
            ));
        }
        self.done = capped || self.scratch.all_decided(thresholds);
        let next_move = if self.done {
            None
        } else {
            let requested = self
                .scratch
                .request_move(&mut *self.policy, &mut self.rng)?;
            (!requested.is_zero()).then_some(requested)
        };
        self.pending = next_move;
        Ok(TapperStep {
            contacts,
            identity_marginal: self.scratch.identity_marginal().to_vec(),
            location_marginal: self.location_marginal.clone(),
            map_identity,
            map_location,
            max_identity: absorbed.max_identity,
            decisions,
            done: self.done,
            next_move,
        })
    }
}

/// What one contact of an action-chosen session gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionStep {
    /// Contacts so far.
    pub contacts: u32,
    /// The action this contact was taken at.
    pub action: usize,
    /// `P(object i | z_1:t)`.
    pub identity_marginal: Vec<f64>,
    /// MAP object.
    pub map_identity: usize,
    /// Largest posterior.
    pub max_identity: f64,
    /// Thresholds decided at this contact (or all undecided ones, capped, at the cap).
    pub decisions: Vec<ThresholdDecision>,
    /// Every threshold decided, or the contact cap reached.
    pub done: bool,
    /// The action of the next contact (`None` when done).
    pub next_action: Option<usize>,
}

/// An action-chosen online session over a trained action model.
pub struct ActionSession {
    model: Arc<ActionModel>,
    policy: Box<dyn ActionPolicy>,
    params: SessionParams,
    scratch: ActionScratch,
    model_scratch: Vec<f64>,
    log_lik: Vec<f64>,
    rng: Pcg64Mcg,
    next_action: Option<usize>,
}

impl std::fmt::Debug for ActionSession {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ActionSession")
            .field("policy", &self.policy.name())
            .field("params", &self.params)
            .field("contacts", &self.scratch.contacts())
            .field("next_action", &self.next_action)
            .finish_non_exhaustive()
    }
}

impl ActionSession {
    /// A session from a uniform belief over `model`'s objects ([P002 Eq. 1]).
    ///
    /// Errors when `params` is out of range or `policy` chooses among another
    /// number of actions than the model has.
    pub fn new(
        model: Arc<ActionModel>,
        policy: Box<dyn ActionPolicy>,
        params: SessionParams,
    ) -> Result<Self> {
        params.check()?;
        check_policy_actions(&*policy, model.n_actions())?;
        let mut session = Self {
            scratch: ActionScratch::new(Belief::uniform(model.belief_space())),
            model_scratch: vec![0.0; model.scratch_len()],
            log_lik: vec![0.0; model.n_objects()],
            rng: params.policy_rng(),
            model,
            policy,
            params,
            next_action: None,
        };
        session.reset()?;
        Ok(session)
    }

    /// Starts a new trial: uniform belief, the policy reset, the random stream
    /// restarted from the seed, and the first action chosen.
    pub fn reset(&mut self) -> Result<()> {
        self.scratch.restart();
        self.policy.reset();
        self.rng = self.params.policy_rng();
        self.next_action = Some(self.scratch.choose(
            &mut *self.policy,
            self.model.n_actions(),
            &mut self.rng,
        )?);
        Ok(())
    }

    /// The action of the next contact (`None` once the session is done).
    pub fn next_action(&self) -> Option<usize> {
        self.next_action
    }

    /// Scores `contact`, taken at [`ActionSession::next_action`], with the
    /// model ([P002 Eq. 3]) and takes it.
    pub fn observe(&mut self, contact: ContactRef<'_>) -> Result<ActionStep> {
        let action = self.ready()?;
        self.model.object_log_lik_into(
            contact,
            action,
            &mut self.model_scratch,
            &mut self.log_lik,
        )?;
        let log_lik = std::mem::take(&mut self.log_lik);
        let step = self.take(action, Evidence::LogLikelihood(&log_lik));
        self.log_lik = log_lik;
        step
    }

    /// Takes a contact the caller scored: `row` is `log P(z | object i)`.
    pub fn observe_log_likelihood(&mut self, row: &[f64]) -> Result<ActionStep> {
        let action = self.ready()?;
        check_len(
            "object log-likelihood row",
            self.model.n_objects(),
            row.len(),
        )?;
        self.take(action, Evidence::LogLikelihood(row))
    }

    /// The belief over the objects.
    pub fn belief(&self) -> &Belief {
        self.scratch.belief()
    }

    /// The action model.
    pub fn model(&self) -> &ActionModel {
        &self.model
    }

    /// The parameters.
    pub fn params(&self) -> &SessionParams {
        &self.params
    }

    /// Contacts of the current trial.
    pub fn contacts(&self) -> u32 {
        self.scratch.contacts()
    }

    /// Whether every threshold is decided or the contact cap was reached.
    pub fn is_done(&self) -> bool {
        self.next_action.is_none()
    }

    fn ready(&self) -> Result<usize> {
        self.next_action.ok_or(LoopError::SessionDone {
            contacts: self.scratch.contacts(),
        })
    }

    fn take(&mut self, action: usize, evidence: Evidence<'_>) -> Result<ActionStep> {
        let thresholds = &self.params.thresholds;
        let limits = EpisodeLimits {
            min_contacts: self.params.min_contacts,
            max_contacts: self.params.max_contacts,
        };
        let crossed =
            self.scratch
                .absorb(evidence, action, &mut *self.policy, thresholds, limits)?;
        let contacts = self.scratch.contacts();
        let belief = self.scratch.belief();
        let map_identity = belief.map_identity();
        let probs = belief.probs().to_vec();
        let max_identity = probs.iter().copied().fold(0.0, f64::max);
        let mut decisions = match crossed {
            Some((range, object)) => {
                decisions_for(thresholds, range, contacts, object, None, false)
            }
            None => Vec::new(),
        };
        let capped = contacts >= self.params.max_contacts;
        if capped && !self.scratch.all_decided(thresholds) {
            decisions.extend(decisions_for(
                thresholds,
                self.scratch.first_undecided()..thresholds.len(),
                contacts,
                map_identity,
                None,
                true,
            ));
        }
        let done = capped || self.scratch.all_decided(thresholds);
        self.next_action = if done {
            None
        } else {
            Some(
                self.scratch
                    .choose(&mut *self.policy, self.model.n_actions(), &mut self.rng)?,
            )
        };
        Ok(ActionStep {
            contacts,
            action,
            identity_marginal: probs,
            map_identity,
            max_identity,
            decisions,
            done,
            next_action: self.next_action,
        })
    }
}
