//! Two exploration policies over indexed actions for data the model may get
//! wrong (real recordings that drift between training and test):
//!
//! - [`InfoGainSpread`]: information gain that does not stake a trial on a few
//!   actions: the action of largest expected information gain among those not
//!   yet taken in the trial (all actions become available again once every
//!   action was taken).
//! - [`IntrinsicProgress`]: a second reading of [P002 Eqs. 7-9] in which
//!   the remembered interest of a visited action can send the explorer back to it.

use abp_filter::Belief;
use rand::{Rng, RngExt};

use crate::intrinsic::max_identity_marginal;
use crate::untaken::UntakenRanking;
use crate::{ActionPolicy, InfoGainActions, InitialExploration, Result};

/// Information gain without repeats inside a trial.
///
/// Each choice scores every action with the wrapped [`InfoGainActions`]'
/// expectation (its predictor and objective) and takes the lowest expected
/// objective among the actions not taken yet in this trial; when every
/// action has been taken, the memory is cleared. The initial exploration of
/// the wrapped policy's parameters is given again here (`initial`).
///
/// Why: a predictor fitted to training recordings ranks actions by how
/// informative they *were*; when the data drift, the top-ranked actions may
/// give confidently wrong evidence, and greedy information gain repeats them.
/// Spreading the trial over distinct actions keeps the evidence of one
/// mis-modelled action from deciding the trial alone, while still ordering
/// the actions by their predicted information.
#[derive(Debug, Clone, PartialEq)]
pub struct InfoGainSpread {
    inner: InfoGainActions,
    initial: InitialExploration,
    step: usize,
    untaken: UntakenRanking,
}

impl InfoGainSpread {
    /// Wraps `inner`; `initial` is the initial exploration (checked against the same actions).
    pub fn new(inner: InfoGainActions, initial: InitialExploration) -> Result<Self> {
        let n = inner.predictor().n_actions();
        if initial.n_actions() != n {
            return Err(crate::PolicyError::PredictorShape {
                what: "initial exploration actions vs predictor actions",
                expected: n,
                found: initial.n_actions(),
            });
        }
        Ok(Self {
            inner,
            initial,
            step: 0,
            untaken: UntakenRanking::new(n),
        })
    }
}

impl ActionPolicy for InfoGainSpread {
    fn name(&self) -> &str {
        "info_gain_spread"
    }

    fn n_actions(&self) -> usize {
        self.untaken.n_actions()
    }

    fn choose(&mut self, belief: &Belief, _rng: &mut dyn Rng) -> Result<usize> {
        let step = self.step;
        self.step += 1;
        if let Some(a) = self.initial.at(step) {
            return Ok(a);
        }
        let inner = &mut self.inner;
        let best = self
            .untaken
            .best(1, |a| inner.expected_objective(belief, a))?;
        Ok(best[0].1)
    }

    fn observe(&mut self, action: usize, _belief: &Belief) -> Result<()> {
        self.untaken.mark(action)
    }

    fn reset(&mut self) {
        self.step = 0;
        self.untaken.reset();
    }
}

/// Intrinsic motivation read as **progress** ([P002 Eqs. 7-9], second reading).
///
/// - Prediction error, [P002 Eq. 8]: `E(t) = max_i P(w_i | z_{1:t}) - theta`, as
///   [`crate::IntrinsicMotivation`] (`E(0) = 1/N_id - theta`).
/// - Interest, [P002 Eq. 7]: the product `E(t-1) * E(t)` taken relative to the
///   error before the contact, `I(SM(t)) = E(t-1) E(t) / E(t-1)^2 = E(t) / E(t-1)`:
///   the fraction of the distance to the threshold that contact `t` at state
///   `SM(t)` left. `I < 1`: the contact brought the belief towards a decision;
///   `I > 1`: away from it; `I < 0`: it crossed the threshold. (When
///   `E(t-1) = 0` the interest is 1: no progress can be measured.) Each state
///   remembers its latest visit.
/// - Choice, [P002 Eq. 9]: the most interesting state is the one of most progress,
///   `a = argmin_SM I(SM)`; an unvisited state counts as `I = 1` (no progress
///   known); ties (e.g. all unvisited) are broken uniformly at random.
///
/// So the explorer goes back to the state whose latest contact moved the
/// belief most towards a decision, until a contact there stops helping
/// (its remembered interest rises above another state's, or above 1, when an
/// unvisited state is tried). The first contacts follow the initial exploration.
#[derive(Debug, Clone, PartialEq)]
pub struct IntrinsicProgress {
    initial: InitialExploration,
    threshold: f64,
    step: usize,
    last_error: Option<f64>,
    interest: Vec<f64>,
}

impl IntrinsicProgress {
    /// The policy over `initial.n_actions()` actions with belief threshold `threshold` [P002 Eq. 8].
    ///
    /// Errors when `threshold` is outside `[0, 1]`.
    pub fn new(initial: InitialExploration, threshold: f64) -> Result<Self> {
        crate::fixation::check_unit_interval("threshold", threshold)?;
        Ok(Self {
            interest: vec![1.0; initial.n_actions()],
            initial,
            threshold,
            step: 0,
            last_error: None,
        })
    }

    /// The remembered interest of `action` (1 when unvisited), `None` out of range.
    pub fn interest(&self, action: usize) -> Option<f64> {
        self.interest.get(action).copied()
    }
}

impl ActionPolicy for IntrinsicProgress {
    fn name(&self) -> &str {
        "intrinsic_progress"
    }

    fn n_actions(&self) -> usize {
        self.interest.len()
    }

    fn choose(&mut self, _belief: &Belief, rng: &mut dyn Rng) -> Result<usize> {
        let step = self.step;
        self.step += 1;
        if let Some(a) = self.initial.at(step) {
            return Ok(a);
        }
        let best = self.interest.iter().copied().fold(f64::INFINITY, f64::min);
        let ties = self.interest.iter().filter(|&&v| v == best).count();
        let pick = if ties > 1 {
            rng.random_range(0..ties)
        } else {
            0
        };
        Ok((0..self.interest.len())
            .filter(|&a| self.interest[a] == best)
            .nth(pick)
            .unwrap_or(0))
    }

    fn observe(&mut self, action: usize, belief: &Belief) -> Result<()> {
        crate::exploration::check_action("observed action", action, self.interest.len())?;
        let before = self
            .last_error
            .unwrap_or(1.0 / belief.n_id() as f64 - self.threshold);
        let now = max_identity_marginal(belief) - self.threshold;
        self.interest[action] = if before == 0.0 { 1.0 } else { now / before };
        self.last_error = Some(now);
        Ok(())
    }

    fn reset(&mut self) {
        self.step = 0;
        self.last_error = None;
        self.interest.fill(1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ContactPredictor, ExplorationParams, InfoGainActionParams};
    use abp_core::{ClassSpace, stream_rng};

    fn space() -> ClassSpace {
        abp_testkit::identity_space(&["a", "b"])
    }

    #[test]
    fn spread_never_repeats_until_every_action_was_taken() {
        let s = space();
        // Action 0 separates the objects sharply, 1 a little, 2 not at all.
        let rows = [
            0.0, -5.0, -5.0, 0.0, // action 0: object a, object b
            0.0, -1.0, -1.0, 0.0, // action 1
            0.0, 0.0, 0.0, 0.0, // action 2
        ];
        let p = ContactPredictor::from_log_rows(3, 2, 1, &rows).unwrap();
        let inner = InfoGainActions::new(&s, p, &InfoGainActionParams::new([], Default::default()))
            .unwrap();
        let init = ExplorationParams::new([]).check(3).unwrap();
        let mut pol = InfoGainSpread::new(inner, init).unwrap();
        let b = Belief::uniform(&s);
        let mut rng = stream_rng(1, &[7]);
        let mut seen = Vec::new();
        for _ in 0..3 {
            let a = pol.choose(&b, &mut rng).unwrap();
            pol.observe(a, &b).unwrap();
            seen.push(a);
        }
        assert_eq!(seen, vec![0, 1, 2]);
        assert_eq!(
            pol.choose(&b, &mut rng).unwrap(),
            0,
            "memory clears after all"
        );
    }

    #[test]
    fn progress_returns_to_the_state_that_helped() {
        let s = space();
        let init = ExplorationParams::new([0, 1]).check(3).unwrap();
        let mut pol = IntrinsicProgress::new(init, 0.9).unwrap();
        let mut rng = stream_rng(1, &[7]);
        let mut b = Belief::uniform(&s);
        // Contact at 0: belief 0.5 -> 0.8 (error -0.4 -> -0.1, interest 0.25).
        assert_eq!(pol.choose(&b, &mut rng).unwrap(), 0);
        b.set_probs(&[0.8, 0.2]).unwrap();
        pol.observe(0, &b).unwrap();
        // Contact at 1: belief 0.8 -> 0.7 (error -0.1 -> -0.2, interest 2).
        assert_eq!(pol.choose(&b, &mut rng).unwrap(), 1);
        b.set_probs(&[0.7, 0.3]).unwrap();
        pol.observe(1, &b).unwrap();
        assert!((pol.interest(0).unwrap() - 0.25).abs() < 1e-12);
        assert!((pol.interest(1).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(pol.interest(2), Some(1.0));
        assert_eq!(
            pol.choose(&b, &mut rng).unwrap(),
            0,
            "back to the helpful state"
        );
        assert!(IntrinsicProgress::new(ExplorationParams::new([]).check(3).unwrap(), 1.5).is_err());
    }
}
