//! One trial of the hand's exploration loop (paper 002 Fig. 4): choose an
//! orientation -> grasp -> Bayes update over the objects (Eqs. 4-5) -> tell the
//! policy -> stop once the belief exceeds the threshold (Eq. 6).
//!
//! One trial serves an ascending list of thresholds when the policy does not
//! read the threshold (random exploration, information gain): the trajectory up
//! to the first crossing of a threshold is then exactly the one a trial with
//! that threshold alone would make. Intrinsic motivation reads it (Eq. 8), so
//! it runs one threshold per trial.

use abp_filter::{Belief, stop_decision};
use abp_policy::ActionPolicy;

use super::environment::HandEnvironment;
use crate::environment::Evidence;
use crate::{ExperimentError, Result};

/// What the loop decided for one threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct HandDecision {
    /// Grasps used (the reaction time).
    pub contacts: u32,
    /// The MAP object, Eq. (6).
    pub object: usize,
    /// Whether the contact cap was hit before the threshold was exceeded.
    pub capped: bool,
}

/// When the stop rule applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeLimits {
    /// The stop rule is first tried after this many grasps (the initial
    /// exploration's length, or 1 when it may stop during it).
    pub min_contacts: u32,
    /// Contact cap: undecided thresholds get the MAP object here, `capped = true`.
    pub max_contacts: u32,
}

/// Runs one trial from a uniform belief (Eq. 1; `belief` is reset) and writes
/// one [`HandDecision`] per threshold of `thresholds` (ascending) into `decisions`.
///
/// Per grasp: `a = policy.choose(belief)`, the environment grasps at `a`, the
/// belief is updated with the grasp's object row, `policy.observe(a, belief)`,
/// then every threshold the largest posterior exceeds (Eq. 6, strictly) is decided.
pub fn run_hand_episode<E: HandEnvironment + ?Sized>(
    env: &mut E,
    policy: &mut dyn ActionPolicy,
    belief: &mut Belief,
    thresholds: &[f64],
    limits: EpisodeLimits,
    rng: &mut dyn rand::Rng,
    decisions: &mut [HandDecision],
) -> Result<()> {
    if decisions.len() != thresholds.len() {
        return Err(ExperimentError::AxesMismatch {
            what: "decision buffer".into(),
            expected: thresholds.len(),
            found: decisions.len(),
        });
    }
    if policy.n_actions() != env.n_actions() {
        return Err(ExperimentError::AxesMismatch {
            what: format!("actions of policy `{}`", policy.name()),
            expected: env.n_actions(),
            found: policy.n_actions(),
        });
    }
    belief.reset();
    policy.reset();
    let mut next = 0;
    let mut contacts = 0;
    while contacts < limits.max_contacts && next < thresholds.len() {
        let action = policy.choose(belief, rng)?;
        match env.grasp(action)? {
            Evidence::Likelihood(row) => belief.update_lik(row)?,
            Evidence::Checked(row) => belief.update_checked(row)?,
            Evidence::LogLikelihood(row) => belief.update_log(row)?,
        };
        contacts += 1;
        policy.observe(action, belief)?;
        if contacts < limits.min_contacts {
            continue;
        }
        while next < thresholds.len() {
            // The belief is over objects only: its probabilities are the marginal.
            match stop_decision(belief.probs(), thresholds[next]) {
                Some(object) => {
                    decisions[next] = HandDecision {
                        contacts,
                        object,
                        capped: false,
                    };
                    next += 1;
                }
                None => break,
            }
        }
    }
    if next < thresholds.len() {
        let decision = HandDecision {
            contacts,
            object: belief.map_identity(),
            capped: true,
        };
        decisions[next..].fill(decision);
    }
    Ok(())
}
