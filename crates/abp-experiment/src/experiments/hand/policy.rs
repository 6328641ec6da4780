//! The exploration policies compared on the hand (paper 002 Sec. 3): random
//! exploration ("passive"), intrinsic motivation ("active", [P002 Eqs. 7-9]) and
//! information gain (beyond the paper), each after the same initial exploration.

use abp_core::{ClassSpace, SeedStream, derive_seed};
use abp_policy::{
    ActionPolicy, ContactPredictor, ExplorationParams, InfoGainActionParams, InfoGainActions,
    InfoGainParams, IntrinsicMotivation, IntrinsicParams, RandomExploration, Unvisited,
};
use serde::{Deserialize, Serialize};

use crate::{ExperimentError, Result};

/// An exploration policy of the hand sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum HandPolicy {
    /// Orientations drawn uniformly at random (paper 002's passive modality).
    Random,
    /// Intrinsic motivation, [P002 Eqs. 7-9] (the active modality).
    Intrinsic,
    /// The orientation of largest expected information gain.
    InfoGain,
}

impl HandPolicy {
    /// Short name for tables and files: `random`, `intrinsic`, `info-gain`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::Intrinsic => "intrinsic",
            Self::InfoGain => "info-gain",
        }
    }

    /// Label for figures.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Random => "random exploration",
            Self::Intrinsic => "intrinsic motivation",
            Self::InfoGain => "information gain",
        }
    }

    /// Whether the policy reads the belief threshold (then one trial serves
    /// one threshold only): intrinsic motivation's `E(t) = max P - theta`, [P002 Eq. 8].
    pub fn reads_threshold(&self) -> bool {
        matches!(self, Self::Intrinsic)
    }

    /// Seed key of the policy's own randomness.
    pub fn seed_key(&self) -> u64 {
        derive_seed(
            0x504F_4C49_4359,
            &[match self {
                Self::Random => 1,
                Self::Intrinsic => 2,
                Self::InfoGain => 3,
            }],
        )
    }

    /// Seed key of a (policy, threshold) pair: the threshold enters only for
    /// policies that read it.
    pub fn config_key(&self, theta: Option<f64>) -> u64 {
        match theta {
            Some(t) if self.reads_threshold() => {
                derive_seed(self.seed_key(), &[SeedStream::key_f64(t)])
            }
            _ => self.seed_key(),
        }
    }
}

/// Everything needed to build any hand policy for beliefs over `belief_space`.
#[derive(Debug, Clone)]
pub struct PolicyFactory {
    /// The identity-only belief space.
    pub belief_space: ClassSpace,
    /// Number of orientations (actions).
    pub n_actions: usize,
    /// Initial exploration, orientation classes.
    pub initial: Vec<usize>,
    /// Interest of unvisited orientations (intrinsic motivation).
    pub unvisited: Unvisited,
    /// Information-gain expectation parameters.
    pub info_gain: InfoGainParams,
    /// The contact predictor (needed by information gain).
    pub predictor: Option<ContactPredictor>,
}

impl PolicyFactory {
    /// Builds `policy`; intrinsic motivation needs the trial's threshold `theta`.
    pub fn build(&self, policy: HandPolicy, theta: Option<f64>) -> Result<Box<dyn ActionPolicy>> {
        Ok(match policy {
            HandPolicy::Random => Box::new(RandomExploration::new(
                self.n_actions,
                &ExplorationParams::new(self.initial.clone()),
            )?),
            HandPolicy::Intrinsic => {
                let Some(theta) = theta else {
                    return Err(ExperimentError::Internal {
                        what: "intrinsic motivation without a belief threshold ([P002 Eq. 8] reads it)"
                            .into(),
                    });
                };
                Box::new(IntrinsicMotivation::new(
                    self.n_actions,
                    &IntrinsicParams::new(self.initial.clone(), theta)
                        .with_unvisited(self.unvisited),
                )?)
            }
            HandPolicy::InfoGain => {
                let Some(predictor) = &self.predictor else {
                    return Err(ExperimentError::Internal {
                        what: "information gain without a contact predictor".into(),
                    });
                };
                if predictor.n_actions() != self.n_actions {
                    return Err(ExperimentError::LengthMismatch {
                        what: "orientations (actions) of the information-gain contact predictor"
                            .into(),
                        expected: self.n_actions,
                        found: predictor.n_actions(),
                    });
                }
                Box::new(InfoGainActions::new(
                    &self.belief_space,
                    predictor.clone(),
                    &InfoGainActionParams::new(self.initial.clone(), self.info_gain.clone()),
                )?)
            }
        })
    }
}
