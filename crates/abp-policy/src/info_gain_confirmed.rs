//! Information gain trusted only as far as the trial confirms the model
//! (beyond papers 000-002): a per-trial Bayesian comparison of two hypotheses
//! about the session, and a Thompson draw between them at each choice.
//!
//! The belief update [P002 Eqs. 4-5] and the stop rule [P002 Eq. 6] are the
//! paper's; only the choice of the next action differs.

use abp_filter::Belief;
use rand::{Rng, RngExt};

use crate::untaken::UntakenRanking;
use crate::{ActionPolicy, InfoGainActions, InitialExploration, PolicyError, Result};

/// Information gain whose ranking is followed with the probability that the
/// model is right about the current trial, else random exploration without
/// repeats.
///
/// Two hypotheses about the contacts of a trial, equally likely at its start:
///
/// - `M1`, **the model is right**: every contact comes from the one true
///   class with the model's likelihoods `L(z | c)`, so the contact's
///   predictive probability is the normaliser of Bayes' rule under the
///   current belief `b`, `P(z | M1) = sum_c b(c) L(z | c)` [P002 Eq. 5];
/// - `M0`, **the contacts carry no class information**: each contact comes
///   from a class drawn afresh, uniformly, so `P(z | M0) = sum_c L(z | c) / N`;
///   under `M0` every action is as good as any other.
///
/// After each contact the log posterior odds `log P(M1 | z_1..t) / P(M0 | z_1..t)`
/// grow by `log P(z | M1) / P(z | M0)`. The policy only sees the belief
/// before (`b`) and after (`b'`) the update, and `L(z | c)` is `b'(c) / b(c)`
/// up to a factor common to both hypotheses, so the increment is
/// `log N - log sum_c b'(c) / b(c)` (over the `N` classes with `b(c) > 0`):
/// 0 for the first contact from a uniform belief (it cannot tell the
/// hypotheses apart), at most `log N`, positive when the contact agrees with
/// the belief and negative when it contradicts it.
///
/// Each choice after the initial exploration draws the hypothesis from its
/// posterior (Thompson sampling, one uniform number from the `rng`): under
/// `M1` the action is the uniform draw among the `candidates` untaken actions
/// of best expected objective (the wrapped [`InfoGainActions`]' predictor and
/// objective; `candidates = 1` is [`crate::InfoGainSpread`]'s greedy choice);
/// under `M0` it is a uniform draw among all untaken actions. So a trial whose
/// contacts keep confirming each other follows the predictor, and one whose
/// evidence is contradictory, where a mis-modelled action may be deciding it,
/// spreads its contacts like random exploration. Nothing is fitted: the prior
/// odds are 1 and the increments come from the model's own likelihoods.
///
/// Deterministic for a given `rng` state; `choose` does not allocate after
/// the first call.
#[derive(Debug, Clone, PartialEq)]
pub struct InfoGainConfirmed {
    inner: InfoGainActions,
    initial: InitialExploration,
    candidates: usize,
    step: usize,
    untaken: UntakenRanking,
    /// The belief at the latest `choose` (before the contact).
    before: Vec<f64>,
    /// `log P(M1 | contacts) / P(M0 | contacts)` of this trial.
    log_odds: f64,
}

impl InfoGainConfirmed {
    /// Wraps `inner` (its predictor and objective); `initial` is the initial
    /// exploration (checked against the same actions); `candidates` is the
    /// number of best-ranked untaken actions a choice under `M1` is drawn from.
    ///
    /// Errors: `candidates == 0` ([`PolicyError::InvalidCount`]) or an initial
    /// exploration over another number of actions ([`PolicyError::PredictorShape`]).
    pub fn new(
        inner: InfoGainActions,
        initial: InitialExploration,
        candidates: usize,
    ) -> Result<Self> {
        let n = inner.predictor().n_actions();
        if initial.n_actions() != n {
            return Err(PolicyError::PredictorShape {
                what: "initial exploration actions vs predictor actions",
                expected: n,
                found: initial.n_actions(),
            });
        }
        if candidates == 0 {
            return Err(PolicyError::InvalidCount {
                name: "candidates",
                value: 0,
                range: ">= 1",
            });
        }
        Ok(Self {
            inner,
            initial,
            candidates: candidates.min(n),
            step: 0,
            untaken: UntakenRanking::new(n),
            before: Vec::new(),
            log_odds: 0.0,
        })
    }

    /// The number of best-ranked actions a choice under `M1` is drawn from.
    pub fn candidates(&self) -> usize {
        self.candidates
    }

    /// `P(M1 | contacts of this trial)`: the probability that the model is
    /// right about the trial (1/2 at its start), in `[0, 1]`.
    pub fn trust(&self) -> f64 {
        1.0 / (1.0 + (-self.log_odds).exp())
    }
}

/// `log P(z | M1) / P(z | M0)` of one contact from the belief `before` and
/// `after` its update (see [`InfoGainConfirmed`]): `log N - log sum_c after[c] /
/// before[c]` over the `N` classes with `before[c] > 0`, computed in the log
/// domain (finite for any normalised beliefs of equal length; 0 when no class
/// has positive belief).
pub(crate) fn confirmation(before: &[f64], after: &[f64]) -> f64 {
    let ratio = |(&b, &a): (&f64, &f64)| {
        (b >= f64::MIN_POSITIVE && a >= f64::MIN_POSITIVE).then(|| a.ln() - b.ln())
    };
    let n = before.iter().filter(|&&b| b >= f64::MIN_POSITIVE).count();
    let Some(max) = before
        .iter()
        .zip(after)
        .filter_map(ratio)
        .max_by(f64::total_cmp)
    else {
        return 0.0;
    };
    let sum: f64 = before
        .iter()
        .zip(after)
        .filter_map(ratio)
        .map(|r| (r - max).exp())
        .sum();
    (n as f64).ln() - (max + sum.ln())
}

impl ActionPolicy for InfoGainConfirmed {
    fn name(&self) -> &str {
        "info_gain_confirmed"
    }

    fn n_actions(&self) -> usize {
        self.untaken.n_actions()
    }

    fn choose(&mut self, belief: &Belief, rng: &mut dyn Rng) -> Result<usize> {
        self.before.clear();
        self.before.extend_from_slice(belief.probs());
        let step = self.step;
        self.step += 1;
        if let Some(a) = self.initial.at(step) {
            return Ok(a);
        }
        if rng.random::<f64>() < self.trust() {
            let inner = &mut self.inner;
            self.untaken.draw_best(
                self.candidates,
                |a| inner.expected_objective(belief, a),
                rng,
            )
        } else {
            self.untaken.draw_best(usize::MAX, |_| Ok(0.0), rng)
        }
    }

    fn observe(&mut self, action: usize, belief: &Belief) -> Result<()> {
        self.untaken.mark(action)?;
        if self.before.len() != belief.len() {
            return Err(PolicyError::PredictorShape {
                what: "belief classes after the contact vs before it",
                expected: self.before.len(),
                found: belief.len(),
            });
        }
        self.log_odds += confirmation(&self.before, belief.probs());
        Ok(())
    }

    fn reset(&mut self) {
        self.step = 0;
        self.untaken.reset();
        self.log_odds = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_first_contact_from_a_uniform_belief_tells_nothing() {
        assert!(confirmation(&[0.25; 4], &[0.7, 0.1, 0.1, 0.1]).abs() < 1e-12);
    }

    #[test]
    fn agreeing_contacts_confirm_and_contradicting_ones_refute() {
        let before = [0.8, 0.1, 0.1];
        assert!(confirmation(&before, &[0.95, 0.025, 0.025]) > 0.0);
        assert!(confirmation(&before, &[0.3, 0.6, 0.1]) < 0.0);
        // A contact that leaves the belief unchanged has likelihood 1 for every
        // class: both hypotheses predict it equally.
        assert!(confirmation(&before, &before).abs() < 1e-12);
        // No class with positive belief: no information.
        assert_eq!(confirmation(&[0.0, 0.0], &[0.5, 0.5]), 0.0);
    }

    fn normalised(w: &[f64]) -> Vec<f64> {
        let s: f64 = w.iter().sum();
        w.iter().map(|x| x / s).collect()
    }

    proptest! {
        /// The increment is the log ratio of the two predictive probabilities
        /// computed from the likelihoods directly, finite and at most `log N`.
        #[test]
        fn the_increment_is_the_log_predictive_ratio(
            (b, l) in (2usize..6).prop_flat_map(|n| (
                prop::collection::vec(1e-6f64..1.0, n),
                prop::collection::vec(1e-6f64..1.0, n),
            ))
        ) {
            let before = normalised(&b);
            let after = normalised(&before.iter().zip(&l).map(|(b, l)| b * l).collect::<Vec<_>>());
            let n = before.len() as f64;
            let m1: f64 = before.iter().zip(&l).map(|(b, l)| b * l).sum();
            let m0: f64 = l.iter().sum::<f64>() / n;
            let inc = confirmation(&before, &after);
            prop_assert!(inc.is_finite());
            prop_assert!(inc <= n.ln() + 1e-12);
            prop_assert!((inc - (m1 / m0).ln()).abs() < 1e-9, "{inc} vs {}", (m1 / m0).ln());
        }
    }
}
