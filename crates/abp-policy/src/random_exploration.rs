//! Random exploration (paper 002, Sec. 3 "Passive object exploration"): a
//! fixed initial exploration, then actions drawn uniformly at random.

use abp_filter::Belief;
use rand::{Rng, RngExt};

use crate::{ActionPolicy, ExplorationParams, InitialExploration, Result};

/// Paper 002's passive modality: the first contacts of a trial follow the
/// initial exploration, every later action is drawn uniformly from
/// `0..n_actions` with the passed `rng` (one `random_range` draw per choice,
/// so a seeded rng gives a reproducible sequence). Repeats are allowed after
/// the initial exploration (the hand may return to an orientation).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RandomExploration {
    initial: InitialExploration,
    step: usize,
}

impl RandomExploration {
    /// Checks `params` against `n_actions` and builds the policy.
    ///
    /// Errors as [`ExplorationParams::check`].
    pub fn new(n_actions: usize, params: &ExplorationParams) -> Result<Self> {
        Ok(Self::from_valid(params.check(n_actions)?))
    }

    /// Builds the policy from a checked initial exploration.
    pub fn from_valid(initial: InitialExploration) -> Self {
        Self { initial, step: 0 }
    }

    /// The checked initial exploration.
    pub fn initial(&self) -> &InitialExploration {
        &self.initial
    }
}

impl ActionPolicy for RandomExploration {
    fn name(&self) -> &str {
        "random"
    }

    fn n_actions(&self) -> usize {
        self.initial.n_actions()
    }

    fn choose(&mut self, _belief: &Belief, rng: &mut dyn Rng) -> Result<usize> {
        let action = match self.initial.at(self.step) {
            Some(a) => a,
            None => rng.random_range(0..self.initial.n_actions()),
        };
        self.step += 1;
        Ok(action)
    }

    fn reset(&mut self) {
        self.step = 0;
    }
}
