//! One episode of the closed perception loop of paper 000 (Fig. 1, Sec. III):
//! contact -> likelihood -> belief update (Eqs. 3-4) -> stop? (Eq. 7) ->
//! move decision and policy (Eqs. 8-9) -> the environment executes the move ->
//! the belief is shifted by the executed move (Eq. 10).
//!
//! One episode serves a whole ascending list of identity thresholds `theta_id`:
//! the policy never reads `theta_id`, so the trajectory up to the first crossing
//! of a threshold is exactly the one a run with that threshold alone would make.
//! The episode records the first crossing of each threshold and runs until the
//! largest one is crossed or the contact cap is hit.

use abp_filter::Belief;
use abp_policy::Policy;

use crate::environment::{Environment, Evidence};
use crate::{ExperimentError, Result};

/// What the loop decided for one identity threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Decision {
    /// Contacts used (the decision time `T`).
    pub contacts: u32,
    /// MAP identity `w_id` (Eq. 7).
    pub identity: usize,
    /// MAP flat location `x_loc` at the decision (sensor relative to object).
    pub location: usize,
    /// True flat location of the sensor at the decision.
    pub true_location: usize,
    /// Whether the contact cap was hit before the threshold was crossed.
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

/// Reusable buffers for episodes over one class space (no allocation per contact).
#[derive(Debug, Clone)]
pub struct EpisodeScratch {
    belief: Belief,
    identity_marginal: Vec<f64>,
}

impl EpisodeScratch {
    /// Buffers for `belief`'s class space (the belief is reset at each episode).
    pub fn new(belief: Belief) -> Self {
        let n_id = belief.n_id();
        Self {
            belief,
            identity_marginal: vec![0.0; n_id],
        }
    }

    /// The belief as the last episode left it.
    pub fn belief(&self) -> &Belief {
        &self.belief
    }
}

/// Runs one episode and writes one [`Decision`] per threshold of `thresholds`
/// (ascending) into `decisions`; optionally records the trajectory.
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
    if decisions.len() != thresholds.len() {
        return Err(ExperimentError::AxesMismatch {
            what: "decision buffer".into(),
            expected: thresholds.len(),
            found: decisions.len(),
        });
    }
    let EpisodeScratch {
        belief,
        identity_marginal,
    } = scratch;
    belief.reset();
    policy.reset();
    if let Some(t) = trajectory.as_deref_mut() {
        t.clear();
    }
    let mut next = 0;
    let mut contacts = 0;
    while contacts < max_contacts && next < thresholds.len() {
        match env.observe()? {
            Evidence::Likelihood(row) => belief.update_lik(row)?,
            Evidence::Checked(row) => belief.update_checked(row)?,
            Evidence::LogLikelihood(row) => belief.update_log(row)?,
        };
        contacts += 1;
        belief.identity_marginal_into(identity_marginal)?;
        let max_identity = identity_marginal.iter().copied().fold(0.0, f64::max);
        let true_location = env.true_location();
        if let Some(t) = trajectory.as_deref_mut() {
            t.push(Step {
                true_location,
                map_location: belief.map_location(),
                max_identity,
            });
        }
        if next < thresholds.len() && max_identity > thresholds[next] {
            let decision = Decision {
                contacts,
                identity: belief.map_identity(),
                location: belief.map_location(),
                true_location,
                capped: false,
            };
            while next < thresholds.len() && max_identity > thresholds[next] {
                decisions[next] = decision;
                next += 1;
            }
        }
        if next == thresholds.len() || contacts == max_contacts {
            break;
        }
        let requested = policy.decide(belief, rng)?;
        if !requested.is_zero() {
            let executed = env.execute(&requested)?;
            belief.shift(&executed)?;
        }
    }
    if next < thresholds.len() {
        let decision = Decision {
            contacts,
            identity: belief.map_identity(),
            location: belief.map_location(),
            true_location: env.true_location(),
            capped: true,
        };
        decisions[next..].fill(decision);
    }
    Ok(())
}
