//! Information gain over indexed actions (the hand task): choose the action
//! whose next contact is expected to leave the least identity uncertainty.

use abp_core::ClassSpace;
use abp_filter::Belief;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::info_gain::Scorer;
use crate::{
    ActionPolicy, ContactPredictor, ExplorationParams, InfoGainParams, InitialExploration,
    PolicyError, Result, ValidInfoGain,
};

/// Parameters of [`InfoGainActions`]; [`InfoGainActionParams::check`] validates them.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `initial` | `[]` | initial exploration: actions of the first contacts, in order (as [`ExplorationParams`]) | distinct indices `< n_actions`, at most `n_actions` |
/// | `info` | [`InfoGainParams::default`] | objective and hypothesis pruning (table there) | see [`InfoGainParams`] |
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InfoGainActionParams {
    /// Actions of the first contacts of a trial, in order.
    #[serde(default)]
    pub initial: Vec<usize>,
    /// Objective and pruning.
    #[serde(default)]
    pub info: InfoGainParams,
}

impl InfoGainActionParams {
    /// Parameters with initial exploration `initial` and expectation parameters `info`.
    pub fn new(initial: impl Into<Vec<usize>>, info: InfoGainParams) -> Self {
        Self {
            initial: initial.into(),
            info,
        }
    }

    /// Checks the parameters against `n_actions` actions.
    pub fn check(&self, n_actions: usize) -> Result<ValidInfoGainActions> {
        Ok(ValidInfoGainActions {
            initial: ExplorationParams::new(self.initial.clone()).check(n_actions)?,
            info: self.info.check()?,
        })
    }
}

/// Checked [`InfoGainActionParams`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidInfoGainActions {
    initial: InitialExploration,
    info: ValidInfoGain,
}

impl ValidInfoGainActions {
    /// The checked initial exploration.
    pub fn initial(&self) -> &InitialExploration {
        &self.initial
    }

    /// The checked expectation parameters.
    pub fn info(&self) -> &ValidInfoGain {
        &self.info
    }
}

/// Information-gain action selection for tasks where the action is the known
/// 'where' (the hand: 30 orientations, belief over the 6 objects).
///
/// After the initial exploration, `choose` returns
/// `argmin_a E[O(P(w | z_{1:t}, z_a))]`, the action whose next contact `z_a`
/// leaves the smallest expected objective `O` (identity entropy by default,
/// i.e. the largest expected information gain; or the Bayes risk):
///
/// `E_a = sum_c P(c | z_{1:t}) * mean_k O(identity marginal of P(. | z_{1:t}) * row_{a,c,k})`
///
/// with the rows of the [`ContactPredictor`] (one action per policy action)
/// and the hypothesis pruning of [`InfoGainParams`]. The belief is not moved
/// by an action (the location is known). Ties go to the lowest action index.
/// `choose` does not allocate; it uses no randomness.
#[derive(Debug, Clone, PartialEq)]
pub struct InfoGainActions {
    initial: InitialExploration,
    predictor: ContactPredictor,
    scorer: Scorer,
    /// Belief shape: classes, identities.
    shape: (usize, usize),
    step: usize,
    /// Expected objective per action of the latest scored choice.
    scores: Vec<f64>,
}

impl InfoGainActions {
    /// Checks `params` and builds the policy for beliefs over `space` with the
    /// predictor's actions (`n_actions = predictor.n_actions()`).
    ///
    /// Errors: bad parameters, or a predictor whose classes are not the
    /// space's classes ([`PolicyError::PredictorShape`]).
    pub fn new(
        space: &ClassSpace,
        predictor: ContactPredictor,
        params: &InfoGainActionParams,
    ) -> Result<Self> {
        let valid = params.check(predictor.n_actions())?;
        Self::from_valid(space, predictor, valid)
    }

    /// Builds the policy from checked parameters (checked against the same
    /// number of actions as the predictor has).
    pub fn from_valid(
        space: &ClassSpace,
        predictor: ContactPredictor,
        valid: ValidInfoGainActions,
    ) -> Result<Self> {
        if predictor.n_classes() != space.len() {
            return Err(PolicyError::PredictorShape {
                what: "predictor classes vs class space",
                expected: space.len(),
                found: predictor.n_classes(),
            });
        }
        if valid.initial.n_actions() != predictor.n_actions() {
            return Err(PolicyError::PredictorShape {
                what: "predictor actions vs checked actions",
                expected: valid.initial.n_actions(),
                found: predictor.n_actions(),
            });
        }
        Ok(Self {
            scorer: Scorer::new(valid.info, space.identity(), space.len()),
            scores: vec![0.0; predictor.n_actions()],
            shape: (space.len(), space.n_id()),
            initial: valid.initial,
            predictor,
            step: 0,
        })
    }

    /// The contact predictor.
    pub fn predictor(&self) -> &ContactPredictor {
        &self.predictor
    }

    /// The expected objective of one contact at `action` from `belief`
    /// (the `E_a` above).
    ///
    /// Errors: a belief of another shape ([`PolicyError::PredictorShape`]) or
    /// an unknown action ([`PolicyError::UnknownAction`]).
    pub fn expected_objective(&mut self, belief: &Belief, action: usize) -> Result<f64> {
        self.check_belief(belief)?;
        crate::exploration::check_action("scored action", action, self.predictor.n_actions())?;
        Ok(self
            .scorer
            .expected(belief.probs(), &self.predictor, action))
    }

    /// The objective of `belief` itself (identity entropy or Bayes risk, no contact).
    pub fn current_objective(&mut self, belief: &Belief) -> Result<f64> {
        self.check_belief(belief)?;
        Ok(self.scorer.current(belief.probs()))
    }

    /// Expected objective per action computed by the latest `choose` after the
    /// initial exploration (zeros before).
    pub fn last_scores(&self) -> &[f64] {
        &self.scores
    }

    fn check_belief(&self, belief: &Belief) -> Result<()> {
        let found = (belief.len(), belief.n_id());
        if found.0 != self.shape.0 {
            return Err(PolicyError::PredictorShape {
                what: "belief classes",
                expected: self.shape.0,
                found: found.0,
            });
        }
        if found.1 != self.shape.1 {
            return Err(PolicyError::PredictorShape {
                what: "belief identities",
                expected: self.shape.1,
                found: found.1,
            });
        }
        Ok(())
    }
}

impl ActionPolicy for InfoGainActions {
    fn name(&self) -> &str {
        "info_gain"
    }

    fn n_actions(&self) -> usize {
        self.predictor.n_actions()
    }

    fn choose(&mut self, belief: &Belief, _rng: &mut dyn Rng) -> Result<usize> {
        self.check_belief(belief)?;
        let step = self.step;
        self.step += 1;
        if let Some(a) = self.initial.at(step) {
            return Ok(a);
        }
        let mut best = (0, f64::INFINITY);
        for a in 0..self.predictor.n_actions() {
            let e = self.scorer.expected(belief.probs(), &self.predictor, a);
            self.scores[a] = e;
            if e < best.1 {
                best = (a, e);
            }
        }
        Ok(best.0)
    }

    fn reset(&mut self) {
        self.step = 0;
    }
}
