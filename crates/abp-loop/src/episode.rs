//! The two shapes of the closed perception loop, built from one set of parts
//! and run to the end of a trial. The online sessions ([`crate::session`]) use
//! the same parts one contact at a time.
//!
//! - **Location-steered** ([`run_episode`], paper 000 Fig. 1, Sec. III):
//!   contact -> likelihood -> belief update [P000 Eqs. 3-4] -> stop?
//!   [P000 Eq. 7] -> move decision and policy [P000 Eqs. 8-9] -> the
//!   environment executes the move -> the belief is shifted by the executed
//!   move [P000 Eq. 10]. Nothing reads the belief between the shift and the
//!   next update, so the shift is kept pending and done inside that update
//!   (one set of passes over the belief, [`Evidence::update_after_shift`]).
//! - **Action-chosen** ([`run_action_episode`], paper 002 Fig. 4): the policy
//!   chooses an action -> contact -> Bayes update over the objects
//!   [P002 Eqs. 4-5] -> the policy is told -> stop once the belief exceeds
//!   the threshold [P002 Eq. 6].
//!
//! One trial serves a whole ascending list of thresholds when the policy does
//! not read the threshold: the trajectory up to the first crossing of a
//! threshold is then exactly the one a trial with that threshold alone would
//! make. The trial records the first crossing of each threshold and runs until
//! the largest one is crossed or the contact cap is hit.

use abp_core::ClassMove;
use abp_filter::{Belief, FilterError};
use abp_policy::{ActionPolicy, Policy};

use crate::environment::check_action;
use crate::error::check_len;
use crate::thresholds::Progress;
use crate::{ActionEnvironment, Environment, Evidence, Result};

/// What the location-steered loop decided for one identity threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Decision {
    /// Contacts used (the decision time `T`).
    pub contacts: u32,
    /// MAP identity `w_id` [P000 Eq. 7].
    pub identity: usize,
    /// MAP flat location `x_loc` at the decision (sensor relative to object).
    pub location: usize,
    /// True flat location of the sensor at the decision.
    pub true_location: usize,
    /// Whether the contact cap was hit before the threshold was crossed.
    pub capped: bool,
}

/// What the action-chosen loop decided for one threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ActionDecision {
    /// Contacts used (the reaction time).
    pub contacts: u32,
    /// The MAP object [P002 Eq. 6].
    pub object: usize,
    /// Whether the contact cap was hit before the threshold was exceeded.
    pub capped: bool,
}

/// One contact of a recorded trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// True flat location of the sensor at this contact.
    pub true_location: usize,
    /// MAP flat location after the update.
    pub map_location: usize,
    /// Largest identity marginal after the update.
    pub max_identity: f64,
}

/// When the stop rule applies and when a trial ends undecided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeLimits {
    /// The stop rule is first tried after this many contacts (the initial
    /// exploration's length, or 1 when it may stop during it).
    pub min_contacts: u32,
    /// Contact cap: undecided thresholds get the MAP decision here, `capped = true`.
    pub max_contacts: u32,
}

/// The state of one location-steered trial: the joint belief, its identity
/// marginal and which thresholds are decided. The part that [`run_episode`]
/// and [`crate::TapperSession`] share.
#[derive(Debug, Clone)]
pub struct EpisodeScratch {
    belief: Belief,
    identity_marginal: Vec<f64>,
    progress: Progress,
    contacts: u32,
    /// A move executed since the last update whose shift [P000 Eq. 10] is
    /// fused into the next update [P000 Eqs. 3-4] (nothing reads the belief
    /// in between); [`run_episode`] applies it before it returns, so it is
    /// never pending when the belief can be seen.
    pending: Option<ClassMove>,
}

/// What one contact did to a location-steered trial.
pub(crate) struct Absorbed {
    /// Largest identity marginal after the update.
    pub(crate) max_identity: f64,
    /// Thresholds decided at this contact and the MAP identity they decide.
    pub(crate) crossed: Option<(std::ops::Range<usize>, usize)>,
}

impl EpisodeScratch {
    /// Buffers for `belief`'s class space (the belief is reset at each episode).
    pub fn new(belief: Belief) -> Self {
        let n_id = belief.n_id();
        Self {
            belief,
            identity_marginal: vec![0.0; n_id],
            progress: Progress::default(),
            contacts: 0,
            pending: None,
        }
    }

    /// The belief as the last episode left it (shifted by every executed move).
    pub fn belief(&self) -> &Belief {
        &self.belief
    }

    /// The identity marginal after the last contact [P000 Eq. 6].
    pub fn identity_marginal(&self) -> &[f64] {
        &self.identity_marginal
    }

    /// Contacts of the current trial.
    pub fn contacts(&self) -> u32 {
        self.contacts
    }

    /// Starts a trial: uniform belief, nothing decided.
    pub(crate) fn restart(&mut self) {
        self.belief.reset();
        self.progress = Progress::default();
        self.contacts = 0;
        self.pending = None;
    }

    pub(crate) fn all_decided(&self, thresholds: &[f64]) -> bool {
        self.progress.all_decided(thresholds)
    }

    pub(crate) fn first_undecided(&self) -> usize {
        self.progress.next
    }

    pub(crate) fn progress(&self) -> Progress {
        self.progress
    }

    /// Updates the belief with one contact (after the shift of a pending move,
    /// in the same passes) and decides the thresholds it crosses. On an error
    /// the belief and the pending move are as they were.
    pub(crate) fn absorb(
        &mut self,
        evidence: Evidence<'_>,
        thresholds: &[f64],
    ) -> Result<Absorbed> {
        match &self.pending {
            Some(mv) => evidence.update_after_shift(&mut self.belief, mv)?,
            None => evidence.update(&mut self.belief)?,
        }
        self.pending = None;
        self.contacts += 1;
        self.belief
            .identity_marginal_into(&mut self.identity_marginal)?;
        let max_identity = self.identity_marginal.iter().copied().fold(0.0, f64::max);
        let crossed = self.progress.cross(&self.identity_marginal, thresholds);
        Ok(Absorbed {
            max_identity,
            crossed,
        })
    }

    /// The policy's move for the next contact [P000 Eqs. 8-9].
    pub(crate) fn request_move<P: Policy + ?Sized>(
        &self,
        policy: &mut P,
        rng: &mut dyn rand::Rng,
    ) -> Result<ClassMove> {
        debug_assert!(self.pending.is_none(), "the policy reads a shifted belief");
        Ok(policy.decide(&self.belief, rng)?)
    }

    /// Shifts the belief by an executed move [P000 Eq. 10].
    pub(crate) fn shift(&mut self, executed: &ClassMove) -> Result<()> {
        self.flush()?;
        Ok(self.belief.shift(executed)?)
    }

    /// Keeps the shift by an executed move [P000 Eq. 10] for the next update
    /// ([`EpisodeScratch::absorb`]), which applies it in its own passes.
    ///
    /// Errors (nothing kept) when the move has the wrong number of axes.
    fn defer_shift(&mut self, executed: &ClassMove) -> Result<()> {
        self.flush()?;
        if executed.n_axes() != self.belief.n_axes() {
            return Err(FilterError::MoveAxes {
                expected: self.belief.n_axes(),
                found: executed.n_axes(),
            }
            .into());
        }
        self.pending = (!executed.is_zero()).then_some(*executed);
        Ok(())
    }

    /// Applies a pending shift on its own (a plain [`Belief::shift`]).
    fn flush(&mut self) -> Result<()> {
        match self.pending.take() {
            Some(mv) => Ok(self.belief.shift(&mv)?),
            None => Ok(()),
        }
    }
}

/// Runs one location-steered episode and writes one [`Decision`] per threshold
/// of `thresholds` (ascending) into `decisions`; optionally records the trajectory.
///
/// `max_contacts` caps the episode; thresholds not crossed by then get the MAP
/// decision at the cap with `capped = true`.
#[allow(clippy::too_many_arguments)] // the loop's collaborators are all distinct; a struct would only rename them
pub fn run_episode<E: Environment + ?Sized, P: Policy + ?Sized>(
    env: &mut E,
    policy: &mut P,
    scratch: &mut EpisodeScratch,
    thresholds: &[f64],
    max_contacts: u32,
    rng: &mut dyn rand::Rng,
    decisions: &mut [Decision],
    mut trajectory: Option<&mut Vec<Step>>,
) -> Result<()> {
    check_len("decision buffer", thresholds.len(), decisions.len())?;
    scratch.restart();
    policy.reset();
    if let Some(t) = trajectory.as_deref_mut() {
        t.clear();
    }
    let contacts = steer(
        env,
        policy,
        scratch,
        thresholds,
        max_contacts,
        rng,
        decisions,
        trajectory,
    );
    // The contacts end after an update, so only an error leaves a move to
    // shift by; it is applied so the belief is where the sensor is.
    let flushed = scratch.flush();
    contacts?;
    flushed?;
    if !scratch.all_decided(thresholds) {
        decisions[scratch.first_undecided()..].fill(Decision {
            contacts: scratch.contacts,
            identity: scratch.belief.map_identity(),
            location: scratch.belief.map_location(),
            true_location: env.true_location(),
            capped: true,
        });
    }
    Ok(())
}

/// The contacts of [`run_episode`] until every threshold is decided or the cap
/// is hit; each executed move is shifted in by the next contact's update.
#[allow(clippy::too_many_arguments)] // run_episode's own arguments
fn steer<E: Environment + ?Sized, P: Policy + ?Sized>(
    env: &mut E,
    policy: &mut P,
    scratch: &mut EpisodeScratch,
    thresholds: &[f64],
    max_contacts: u32,
    rng: &mut dyn rand::Rng,
    decisions: &mut [Decision],
    mut trajectory: Option<&mut Vec<Step>>,
) -> Result<()> {
    while scratch.contacts < max_contacts && !scratch.all_decided(thresholds) {
        let absorbed = scratch.absorb(env.observe()?, thresholds)?;
        let true_location = env.true_location();
        if let Some(t) = trajectory.as_deref_mut() {
            t.push(Step {
                true_location,
                map_location: scratch.belief.map_location(),
                max_identity: absorbed.max_identity,
            });
        }
        if let Some((decided, identity)) = absorbed.crossed {
            decisions[decided].fill(Decision {
                contacts: scratch.contacts,
                identity,
                location: scratch.belief.map_location(),
                true_location,
                capped: false,
            });
        }
        if scratch.all_decided(thresholds) || scratch.contacts == max_contacts {
            break;
        }
        let requested = scratch.request_move(policy, rng)?;
        if !requested.is_zero() {
            let executed = env.execute(&requested)?;
            scratch.defer_shift(&executed)?;
        }
    }
    Ok(())
}

/// The state of one action-chosen trial: the identity-only belief and which
/// thresholds are decided. The part that [`run_action_episode`] and
/// [`crate::ActionSession`] share.
#[derive(Debug, Clone)]
pub struct ActionScratch {
    belief: Belief,
    progress: Progress,
    contacts: u32,
}

impl ActionScratch {
    /// Buffers for an identity-only `belief` (reset at each trial).
    pub fn new(belief: Belief) -> Self {
        Self {
            belief,
            progress: Progress::default(),
            contacts: 0,
        }
    }

    /// The belief as the last trial left it.
    pub fn belief(&self) -> &Belief {
        &self.belief
    }

    /// Contacts of the current trial.
    pub fn contacts(&self) -> u32 {
        self.contacts
    }

    pub(crate) fn restart(&mut self) {
        self.belief.reset();
        self.progress = Progress::default();
        self.contacts = 0;
    }

    pub(crate) fn all_decided(&self, thresholds: &[f64]) -> bool {
        self.progress.all_decided(thresholds)
    }

    pub(crate) fn first_undecided(&self) -> usize {
        self.progress.next
    }

    pub(crate) fn progress(&self) -> Progress {
        self.progress
    }

    /// Updates the belief with the contact of `action`, tells the policy, and
    /// (from `limits.min_contacts` on) decides the thresholds it crosses
    /// ([P002 Eqs. 4-6]; the belief is over objects only, so its
    /// probabilities are the identity marginal).
    pub(crate) fn absorb(
        &mut self,
        evidence: Evidence<'_>,
        action: usize,
        policy: &mut dyn ActionPolicy,
        thresholds: &[f64],
        limits: EpisodeLimits,
    ) -> Result<Option<(std::ops::Range<usize>, usize)>> {
        evidence.update(&mut self.belief)?;
        self.contacts += 1;
        policy.observe(action, &self.belief)?;
        if self.contacts < limits.min_contacts {
            return Ok(None);
        }
        Ok(self.progress.cross(self.belief.probs(), thresholds))
    }

    /// The policy's action for the next contact.
    pub(crate) fn choose(
        &self,
        policy: &mut dyn ActionPolicy,
        n_actions: usize,
        rng: &mut dyn rand::Rng,
    ) -> Result<usize> {
        let action = policy.choose(&self.belief, rng)?;
        check_action(action, n_actions)?;
        Ok(action)
    }
}

/// Errors unless `policy` chooses among `n_actions` actions.
pub(crate) fn check_policy_actions(policy: &dyn ActionPolicy, n_actions: usize) -> Result<()> {
    check_len(
        &format!("actions of policy `{}`", policy.name()),
        n_actions,
        policy.n_actions(),
    )
}

/// Runs one action-chosen trial from a uniform belief ([P002 Eq. 1]; the
/// belief is reset) and writes one [`ActionDecision`] per threshold of
/// `thresholds` (ascending) into `decisions`.
///
/// Per contact: `a = policy.choose(belief)`, the environment takes the contact
/// of `a`, the belief is updated with its object row, `policy.observe(a, belief)`,
/// then every threshold the largest posterior exceeds (strictly) is decided.
pub fn run_action_episode<E: ActionEnvironment + ?Sized>(
    env: &mut E,
    policy: &mut dyn ActionPolicy,
    scratch: &mut ActionScratch,
    thresholds: &[f64],
    limits: EpisodeLimits,
    rng: &mut dyn rand::Rng,
    decisions: &mut [ActionDecision],
) -> Result<()> {
    check_len("decision buffer", thresholds.len(), decisions.len())?;
    check_policy_actions(policy, env.n_actions())?;
    scratch.restart();
    policy.reset();
    while scratch.contacts < limits.max_contacts && !scratch.all_decided(thresholds) {
        let action = scratch.choose(policy, env.n_actions(), rng)?;
        let evidence = env.contact_at(action)?;
        if let Some((decided, object)) =
            scratch.absorb(evidence, action, policy, thresholds, limits)?
        {
            decisions[decided].fill(ActionDecision {
                contacts: scratch.contacts,
                object,
                capped: false,
            });
        }
    }
    if !scratch.all_decided(thresholds) {
        decisions[scratch.first_undecided()..].fill(ActionDecision {
            contacts: scratch.contacts,
            object: scratch.belief.map_identity(),
            capped: true,
        });
    }
    Ok(())
}
