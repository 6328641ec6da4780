//! Intrinsically motivated active exploration (paper 002, Sec. 2.4, [P002 Eqs. 7-9]):
//! go where the prediction errors were highest.

use abp_filter::Belief;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::fixation::check_unit_interval;
use crate::{ActionPolicy, ExplorationParams, InitialExploration, PolicyError, Result};

/// The interest of a sensorimotor state that has not been visited in the
/// current trial (paper 002 leaves it open; see [`IntrinsicMotivation`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub enum Unvisited {
    /// Interest `+inf`: every unvisited state is chosen before any visited one
    /// (predictive novelty: nothing is predicted there yet). The default.
    #[default]
    Novel,
    /// Interest `-inf`: once any state is visited, unvisited states are never chosen.
    Ignored,
    /// A fixed finite interest.
    Interest(f64),
}

impl Unvisited {
    /// The interest value this rule gives an unvisited state.
    pub fn value(self) -> f64 {
        match self {
            Self::Novel => f64::INFINITY,
            Self::Ignored => f64::NEG_INFINITY,
            Self::Interest(v) => v,
        }
    }
}

/// Parameters of [`IntrinsicMotivation`]; [`IntrinsicParams::check`] validates
/// them against the number of actions.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `initial` | `[]` | initial exploration: actions of the first contacts, in order (as [`ExplorationParams`]) | distinct indices `< n_actions`, at most `n_actions` |
/// | `threshold` | — (required) | belief threshold `theta_threshold` of [P002 Eq. 8] (use the trial's decision threshold, [P002 Eq. 6]) | `[0, 1]` |
/// | `unvisited` | `Novel` | interest of states not yet visited this trial | `Novel`, `Ignored`, `Interest(v)` with `v` finite |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntrinsicParams {
    /// Actions of the first contacts of a trial, in order.
    #[serde(default)]
    pub initial: Vec<usize>,
    /// Belief threshold of [P002 Eq. 8].
    pub threshold: f64,
    /// Interest of unvisited states.
    #[serde(default)]
    pub unvisited: Unvisited,
}

impl IntrinsicParams {
    /// Parameters with initial exploration `initial`, threshold `threshold`
    /// and the default [`Unvisited::Novel`] rule.
    pub fn new(initial: impl Into<Vec<usize>>, threshold: f64) -> Self {
        Self {
            initial: initial.into(),
            threshold,
            unvisited: Unvisited::default(),
        }
    }

    /// The same parameters with unvisited rule `unvisited`.
    pub fn with_unvisited(mut self, unvisited: Unvisited) -> Self {
        self.unvisited = unvisited;
        self
    }

    /// Checks the parameters against `n_actions` actions.
    ///
    /// Errors: the initial exploration as [`ExplorationParams::check`],
    /// `threshold` not a finite value in `[0, 1]`, or an
    /// [`Unvisited::Interest`] that is not finite
    /// ([`PolicyError::InvalidParameter`]).
    pub fn check(&self, n_actions: usize) -> Result<ValidIntrinsic> {
        let initial = ExplorationParams::new(self.initial.clone()).check(n_actions)?;
        check_unit_interval("threshold", self.threshold)?;
        if let Unvisited::Interest(v) = self.unvisited
            && !v.is_finite()
        {
            return Err(PolicyError::InvalidParameter {
                name: "unvisited interest",
                value: v,
                range: "finite",
            });
        }
        Ok(ValidIntrinsic {
            initial,
            threshold: self.threshold,
            unvisited: self.unvisited,
        })
    }
}

/// Checked [`IntrinsicParams`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidIntrinsic {
    initial: InitialExploration,
    threshold: f64,
    unvisited: Unvisited,
}

impl ValidIntrinsic {
    /// The checked initial exploration.
    pub fn initial(&self) -> &InitialExploration {
        &self.initial
    }

    /// The belief threshold of [P002 Eq. 8].
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// The unvisited-state rule.
    pub fn unvisited(&self) -> Unvisited {
        self.unvisited
    }
}

/// Intrinsic motivation (paper 002, Sec. 2.4, [P002 Eqs. 7-9]), read as follows.
///
/// - **Sensorimotor state** `SM`: an action (for the hand, a wrist orientation).
/// - **Prediction error**, [P002 Eq. 8]: `E(t) = max_i P(w_i | z_{1:t}) - theta`,
///   the largest identity posterior after contact `t` minus the belief
///   threshold (the paper's "argmax" read as the MAP *value*; for a joint
///   belief, the identity marginal's maximum, [P000 Eq. 6]). Before the
///   first contact `E(0) = 1/N_id - theta` (the uniform prior, [P002 Eq. 1]).
/// - **Interest**, [P002 Eq. 7]: `I(SM(t)) = E(t-1) * E(t)`: when contact `t` is
///   taken at state `s = SM(t)`, `s` gets the product of the errors just before
///   and just after that contact (consecutive contacts of the trial, whatever
///   states they were at). Each state remembers the interest of its **latest**
///   visit; a revisit overwrites it.
/// - **Choice**, [P002 Eq. 9]: `a = argmax_SM I(SM)` over all states, unvisited
///   ones valued by [`Unvisited`] (default `+inf`: all unvisited states come
///   first). **Ties** (equal interest, e.g. several unvisited states) are
///   broken uniformly at random with the passed `rng` (one `random_range`
///   draw, only when there is a tie).
///
/// Below the threshold both errors are negative, so a large product means a
/// state whose contact left the belief far from a decision. The first
/// contacts follow the initial exploration (as [`crate::RandomExploration`]);
/// [`ActionPolicy::observe`] must be called after every contact, including
/// those of the initial exploration. `choose` and `observe` do not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct IntrinsicMotivation {
    valid: ValidIntrinsic,
    step: usize,
    /// `E(t)` after the latest observed contact; `None` before the first.
    last_error: Option<f64>,
    /// Interest per state; `None` while unvisited this trial.
    interest: Vec<Option<f64>>,
}

impl IntrinsicMotivation {
    /// Checks `params` against `n_actions` and builds the policy.
    pub fn new(n_actions: usize, params: &IntrinsicParams) -> Result<Self> {
        Ok(Self::from_valid(params.check(n_actions)?))
    }

    /// Builds the policy from checked parameters.
    pub fn from_valid(valid: ValidIntrinsic) -> Self {
        Self {
            interest: vec![None; valid.initial.n_actions()],
            valid,
            step: 0,
            last_error: None,
        }
    }

    /// The checked parameters.
    pub fn params(&self) -> &ValidIntrinsic {
        &self.valid
    }

    /// The interest `I(SM)` of [P002 Eq. 7] remembered for `action`, `None` if the
    /// action was not visited this trial (or is out of range).
    pub fn interest(&self, action: usize) -> Option<f64> {
        self.interest.get(action).copied().flatten()
    }

    /// The prediction error `E(t)` of [P002 Eq. 8] after the latest observed
    /// contact, `None` before the first.
    pub fn last_error(&self) -> Option<f64> {
        self.last_error
    }

    /// The interest [P002 Eq. 9] compares for `action`: remembered or by the unvisited rule.
    fn value(&self, action: usize) -> f64 {
        self.interest[action].unwrap_or(self.valid.unvisited.value())
    }
}

/// `max_i P(w_i | z_{1:t})`, the identity marginal's maximum [P000 Eq. 6]; no allocation.
pub(crate) fn max_identity_marginal(belief: &Belief) -> f64 {
    let n_id = belief.n_id();
    (0..n_id)
        .map(|i| belief.probs()[i..].iter().step_by(n_id).sum::<f64>())
        .fold(0.0, f64::max)
}

impl ActionPolicy for IntrinsicMotivation {
    fn name(&self) -> &str {
        "intrinsic"
    }

    fn n_actions(&self) -> usize {
        self.interest.len()
    }

    fn choose(&mut self, _belief: &Belief, rng: &mut dyn Rng) -> Result<usize> {
        let step = self.step;
        self.step += 1;
        if let Some(a) = self.valid.initial.at(step) {
            return Ok(a);
        }
        // [P002 Eq. 9]: argmax over states, ties uniformly at random.
        let n = self.interest.len();
        let best = (0..n)
            .map(|a| self.value(a))
            .fold(f64::NEG_INFINITY, f64::max);
        let ties = (0..n).filter(|&a| self.value(a) == best).count();
        let pick = if ties > 1 {
            rng.random_range(0..ties)
        } else {
            0
        };
        Ok((0..n)
            .filter(|&a| self.value(a) == best)
            .nth(pick)
            .expect("pick < ties"))
    }

    fn observe(&mut self, action: usize, belief: &Belief) -> Result<()> {
        crate::exploration::check_action("observed action", action, self.interest.len())?;
        let theta = self.valid.threshold;
        // [P002 Eq. 8], with E(0) from the uniform prior of [P002 Eq. 1].
        let before = self
            .last_error
            .unwrap_or(1.0 / belief.n_id() as f64 - theta);
        let now = max_identity_marginal(belief) - theta;
        // [P002 Eq. 7].
        self.interest[action] = Some(before * now);
        self.last_error = Some(now);
        Ok(())
    }

    fn reset(&mut self) {
        self.step = 0;
        self.last_error = None;
        self.interest.fill(None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_check_threshold_and_unvisited() {
        assert!(IntrinsicParams::new([0, 1], 0.5).check(4).is_ok());
        for t in [-0.1, 1.1, f64::NAN] {
            assert!(matches!(
                IntrinsicParams::new([], t).check(4),
                Err(PolicyError::InvalidParameter {
                    name: "threshold",
                    ..
                })
            ));
        }
        assert!(matches!(
            IntrinsicParams::new([], 0.5)
                .with_unvisited(Unvisited::Interest(f64::INFINITY))
                .check(4),
            Err(PolicyError::InvalidParameter {
                name: "unvisited interest",
                ..
            })
        ));
        assert!(matches!(
            IntrinsicParams::new([0, 0], 0.5).check(4),
            Err(PolicyError::RepeatedAction { action: 0, .. })
        ));
        let p: IntrinsicParams =
            ron::from_str("(initial: [0, 10, 20], threshold: 0.9, unvisited: Interest(0.0))")
                .unwrap();
        assert_eq!(
            p,
            IntrinsicParams::new([0, 10, 20], 0.9).with_unvisited(Unvisited::Interest(0.0))
        );
        let p: IntrinsicParams = ron::from_str("(threshold: 0.9)").unwrap();
        assert_eq!(p.unvisited, Unvisited::Novel);
        assert!(ron::from_str::<IntrinsicParams>("(threshold: 0.9, theta: 1.0)").is_err());
    }
}
