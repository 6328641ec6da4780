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
//!    [P000 Eq. 10]; then back to 1.
//!
//! An action-chosen session ([`ActionSession`], paper 002): the robot takes the
//! contact of [`ActionSession::next_action`] and calls
//! [`ActionSession::observe`]; the step names the next action.

mod action;
mod tapper;

pub use action::{ActionSession, ActionStep};
pub use tapper::{TapperSession, TapperStep};

use abp_core::stream_rng;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

use crate::thresholds::{Progress, check_thresholds};
use crate::{LoopError, Result};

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

/// What one contact of a session decided.
pub(crate) struct StepOutcome {
    /// The thresholds decided at this contact.
    pub(crate) decisions: Vec<ThresholdDecision>,
    /// Every threshold decided, or the contact cap reached.
    pub(crate) done: bool,
}

/// The decisions of one session step: the thresholds `crossed` at this contact
/// (with the MAP identity they decide) and, at the contact cap, every threshold
/// still undecided with the MAP decision `map_identity`, marked capped.
pub(crate) fn step_outcome(
    params: &SessionParams,
    progress: Progress,
    crossed: Option<(std::ops::Range<usize>, usize)>,
    contacts: u32,
    map_identity: usize,
    location: Option<usize>,
) -> StepOutcome {
    let thresholds = &params.thresholds;
    let mut decisions = match crossed {
        Some((range, identity)) => {
            decisions_for(thresholds, range, contacts, identity, location, false)
        }
        None => Vec::new(),
    };
    let capped = contacts >= params.max_contacts;
    if capped && !progress.all_decided(thresholds) {
        decisions.extend(decisions_for(
            thresholds,
            progress.next..thresholds.len(),
            contacts,
            map_identity,
            location,
            true,
        ));
    }
    StepOutcome {
        decisions,
        done: capped || progress.all_decided(thresholds),
    }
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
