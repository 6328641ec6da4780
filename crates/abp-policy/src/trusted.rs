//! The machinery shared by the explorers that follow the information-gain
//! ranking only as far as the trial's own contacts support the model
//! ([`crate::InfoGainConfirmed`], [`crate::InfoGainReliable`]): the predictive
//! ratio of one contact under "the model is right" against "the contact
//! carries no class information", and the choice that follows the ranking
//! with a given trust, else draws uniformly among the untaken actions.

use abp_filter::Belief;
use rand::{Rng, RngExt};

use crate::info_gain_robust::checked_candidates;
use crate::untaken::UntakenRanking;
use crate::{InfoGainActions, InitialExploration, PolicyError, Result};

/// `log P(z | M1) / P(z | M0)` of one contact from the belief `before` and
/// `after` its update: `P(z | M1) = sum_c b(c) L(z | c)` is Bayes' normaliser
/// under the belief [P002 Eq. 5], `P(z | M0) = sum_c L(z | c) / N` the
/// predictive probability when the contact comes from a class drawn afresh.
/// Since `L(z | c)` is `after[c] / before[c]` up to a factor common to both,
/// the ratio is `log N - log sum_c after[c] / before[c]` over the `N` classes
/// with `before[c] > 0`, computed in the log domain (finite for any
/// normalised beliefs of equal length; 0 when no class has positive belief).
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

/// The choice of an explorer that trusts the model with a probability it
/// gets from the trial: the initial exploration first, then, with probability
/// `trust` (one uniform number from the `rng`), the uniform draw among the
/// `candidates` untaken actions of best expected objective, else a uniform
/// draw among all untaken actions. Remembers the belief before each contact
/// so `observe` can return the contact's [`confirmation`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrustedChoice {
    inner: InfoGainActions,
    initial: InitialExploration,
    candidates: usize,
    step: usize,
    untaken: UntakenRanking,
    /// The belief at the latest `choose` (before the contact).
    before: Vec<f64>,
}

impl TrustedChoice {
    /// Errors: `candidates == 0` ([`PolicyError::InvalidCount`]) or an initial
    /// exploration over another number of actions ([`PolicyError::PredictorShape`]).
    pub(crate) fn new(
        inner: InfoGainActions,
        initial: InitialExploration,
        candidates: usize,
    ) -> Result<Self> {
        let n = inner.predictor().n_actions();
        let candidates = checked_candidates(&inner, &initial, candidates)?;
        Ok(Self {
            inner,
            initial,
            candidates,
            step: 0,
            untaken: UntakenRanking::new(n),
            before: Vec::new(),
        })
    }

    pub(crate) fn candidates(&self) -> usize {
        self.candidates
    }

    pub(crate) fn n_actions(&self) -> usize {
        self.untaken.n_actions()
    }

    pub(crate) fn choose(
        &mut self,
        belief: &Belief,
        trust: f64,
        rng: &mut dyn Rng,
    ) -> Result<usize> {
        self.before.clear();
        self.before.extend_from_slice(belief.probs());
        let step = self.step;
        self.step += 1;
        if let Some(a) = self.initial.at(step) {
            return Ok(a);
        }
        if rng.random::<f64>() < trust {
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

    /// Marks `action` taken and returns the contact's [`confirmation`]
    /// (the belief `after` the contact against the one at the latest `choose`).
    pub(crate) fn observe(&mut self, action: usize, after: &Belief) -> Result<f64> {
        self.untaken.mark(action)?;
        if self.before.len() != after.len() {
            return Err(PolicyError::PredictorShape {
                what: "belief classes after the contact vs before it",
                expected: self.before.len(),
                found: after.len(),
            });
        }
        Ok(confirmation(&self.before, after.probs()))
    }

    pub(crate) fn reset(&mut self) {
        self.step = 0;
        self.untaken.reset();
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
