//! The location-steered online session (paper 000): the robot taps, reports
//! each executed move, and the belief is shifted by it [P000 Eq. 10].

use std::sync::Arc;

use abp_core::{ClassMove, ContactRef};
use abp_filter::Belief;
use abp_model::HistogramModel;
use abp_policy::Policy;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

use super::{SessionParams, StepOutcome, ThresholdDecision, step_outcome};
use crate::episode::EpisodeScratch;
use crate::error::check_len;
use crate::{Evidence, LoopError, Result};

/// What one contact of a location-steered session gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TapperStep {
    /// Contacts so far.
    pub contacts: u32,
    /// `P(w_i | z_1:t)`, one entry per identity [P000 Eq. 6].
    pub identity_marginal: Vec<f64>,
    /// `P(x_l | z_1:t)`, one entry per flat location [P000 Eq. 5].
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

    /// Scores `contact` with the model [P000 Eq. 2] and takes it.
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
    /// the belief is shifted by it [P000 Eq. 10].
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
        let StepOutcome { decisions, done } = step_outcome(
            &self.params,
            self.scratch.progress(),
            absorbed.crossed,
            contacts,
            map_identity,
            Some(map_location),
        );
        self.done = done;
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
