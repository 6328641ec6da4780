//! The action-chosen online session (paper 002): the robot takes the contact
//! of the action the policy chose; the belief is over the objects only.

use std::sync::Arc;

use abp_core::ContactRef;
use abp_filter::Belief;
use abp_policy::ActionPolicy;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

use super::{SessionParams, StepOutcome, ThresholdDecision, step_outcome};
use crate::episode::{ActionScratch, EpisodeLimits, check_policy_actions};
use crate::error::check_len;
use crate::{ActionModel, Evidence, LoopError, Result};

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
    /// A session from a uniform belief over `model`'s objects [P002 Eq. 1].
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
    /// model [P002 Eq. 3] and takes it.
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
        let StepOutcome { decisions, done } = step_outcome(
            &self.params,
            self.scratch.progress(),
            crossed,
            contacts,
            map_identity,
            None,
        );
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
