//! Information gain robust to a wrong model (beyond papers 000-002): rank the
//! actions by expected information gain, then draw the next action uniformly
//! among the `k` best that this trial has not taken yet.
//!
//! The belief update [P002 Eqs. 4-5] and the stop rule [P002 Eq. 6] are the
//! paper's; only the choice of the next action differs from greedy
//! information gain.

use abp_filter::Belief;
use rand::Rng;

use crate::untaken::UntakenRanking;
use crate::{ActionPolicy, InfoGainActions, InitialExploration, PolicyError, Result};

/// Information gain over indexed actions that does not trust its ranking to
/// the last action and does not stake a trial on a few actions.
///
/// Each choice after the initial exploration:
///
/// 1. scores every action not yet taken in this trial with the wrapped
///    [`InfoGainActions`]' expected objective `E_a` (its predictor and
///    objective; when every action was taken, all become available again);
/// 2. keeps the `candidates` actions of lowest `E_a` (all untaken actions
///    when fewer remain; ties by action index);
/// 3. draws one of them uniformly with the `rng` passed to `choose`.
///
/// `candidates = 1` is [`crate::InfoGainSpread`] (greedy, no repeats);
/// `candidates = n_actions` is random exploration without repeats. Between
/// the two, the ranking decides which actions are *eligible* and chance
/// decides which is taken, so that no single mis-modelled action, nor the
/// same few actions in every trial, decides the trials.
///
/// Why: a predictor fitted to training recordings ranks actions by how
/// informative they *were*. When the data drift (real recordings, the test
/// palpations of `palpation-phantom-2` recorded at another time) the top of
/// that ranking is partly noise, and greedy choice repeats the same
/// confidently wrong evidence. [`plausibly_best_count`] sets `candidates`
/// from the training split: the number of actions whose cross-validated
/// single-contact accuracy cannot be told from the best's.
///
/// Deterministic for a given `rng` state; `choose` does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct InfoGainRobust {
    inner: InfoGainActions,
    initial: InitialExploration,
    candidates: usize,
    step: usize,
    untaken: UntakenRanking,
}

impl InfoGainRobust {
    /// Wraps `inner` (its predictor and objective); `initial` is the initial
    /// exploration (checked against the same actions); `candidates` is the
    /// number of best-ranked actions the choice is drawn from.
    ///
    /// Errors: `candidates == 0` ([`PolicyError::InvalidCount`]) or an initial
    /// exploration over another number of actions ([`PolicyError::PredictorShape`]).
    pub fn new(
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
        })
    }

    /// The number of best-ranked actions a choice is drawn from (at most the number of actions).
    pub fn candidates(&self) -> usize {
        self.candidates
    }
}

/// The candidate count of a k-best explorer over `inner`'s actions (at most the
/// number of actions). Errors: `candidates == 0` ([`PolicyError::InvalidCount`])
/// or an initial exploration over another number of actions
/// ([`PolicyError::PredictorShape`]).
pub(crate) fn checked_candidates(
    inner: &InfoGainActions,
    initial: &InitialExploration,
    candidates: usize,
) -> Result<usize> {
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
    Ok(candidates.min(n))
}

impl ActionPolicy for InfoGainRobust {
    fn name(&self) -> &str {
        "info_gain_robust"
    }

    fn n_actions(&self) -> usize {
        self.untaken.n_actions()
    }

    fn choose(&mut self, belief: &Belief, rng: &mut dyn Rng) -> Result<usize> {
        let step = self.step;
        self.step += 1;
        if let Some(a) = self.initial.at(step) {
            return Ok(a);
        }
        let inner = &mut self.inner;
        self.untaken.draw_best(
            self.candidates,
            |a| inner.expected_objective(belief, a),
            rng,
        )
    }

    fn observe(&mut self, action: usize, _belief: &Belief) -> Result<()> {
        self.untaken.mark(action)
    }

    fn reset(&mut self) {
        self.step = 0;
        self.untaken.reset();
    }
}

/// The rule that sets [`InfoGainRobust`]'s `candidates` from the training
/// split: the number of actions whose cross-validated single-contact accuracy
/// is not below the best action's by more than `z = 2` standard errors of the
/// difference.
///
/// `hits[a] = (correct, contacts)` of action `a`: how many held-out training
/// contacts at `a` the model (trained without them) classified correctly, of
/// how many. The standard error of an accuracy `p` from `n` contacts is
/// `sqrt(p (1 - p) / n)`, with `p` shrunk to `(correct + 1) / (n + 2)` so that
/// an accuracy of 0 or 1 still has a spread. Few training contacts or
/// actions of similar accuracy give many candidates (the ranking cannot be
/// trusted); many contacts and one clearly better action give few. At least 1.
///
/// Errors: no actions, or an action with more correct than contacts
/// ([`PolicyError::InvalidCount`]).
pub fn plausibly_best_count(hits: &[(usize, usize)]) -> Result<usize> {
    const Z: f64 = 2.0;
    crate::exploration::check_n_actions(hits.len())?;
    if let Some(&(h, _)) = hits.iter().find(|(h, n)| h > n) {
        return Err(PolicyError::InvalidCount {
            name: "correct contacts of an action",
            value: h,
            range: "<= the action's contacts",
        });
    }
    let stats: Vec<(f64, f64)> = hits
        .iter()
        .map(|&(h, n)| {
            let p = (h as f64 + 1.0) / (n as f64 + 2.0);
            (p, p * (1.0 - p) / (n as f64 + 2.0))
        })
        .collect();
    let (best, best_var) =
        stats.iter().copied().fold(
            (f64::NEG_INFINITY, 0.0),
            |b, s| if s.0 > b.0 { s } else { b },
        );
    Ok(stats
        .iter()
        .filter(|(p, var)| best - p <= Z * (var + best_var).sqrt())
        .count()
        .max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_counts_actions_that_cannot_be_told_from_the_best() {
        // One clearly best action with many contacts: only it.
        assert_eq!(
            plausibly_best_count(&[(990, 1000), (500, 1000), (400, 1000)]).unwrap(),
            1
        );
        // From 10 contacts each, 0.8 and 0.6 cannot be told apart, 0.1 can.
        assert_eq!(
            plausibly_best_count(&[(8, 10), (6, 10), (1, 10)]).unwrap(),
            2
        );
        // The same accuracies from 1000 contacts: all three are told apart.
        assert_eq!(
            plausibly_best_count(&[(800, 1000), (600, 1000), (100, 1000)]).unwrap(),
            1
        );
        // Equal accuracies: all.
        assert_eq!(plausibly_best_count(&[(7, 10); 5]).unwrap(), 5);
        assert!(plausibly_best_count(&[]).is_err());
        assert!(plausibly_best_count(&[(3, 2)]).is_err());
        // No contacts at all: nothing can be told apart.
        assert_eq!(plausibly_best_count(&[(0, 0), (0, 0)]).unwrap(), 2);
    }
}
