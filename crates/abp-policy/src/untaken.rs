//! The one ranking of the actions a trial has not taken yet, shared by the
//! exploration policies that do not repeat an action inside a trial
//! ([`crate::InfoGainSpread`], [`crate::InfoGainRobust`], [`crate::LogLossActions`]).

use rand::{Rng, RngExt};

use crate::Result;
use crate::exploration::check_action;

/// Which actions this trial has taken, and the ranking of the others by a score.
///
/// Once every action was taken, all become untaken again. Allocation-free
/// after construction.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct UntakenRanking {
    taken: Vec<bool>,
    /// Scratch: (score, action) of the untaken actions.
    scored: Vec<(f64, usize)>,
}

/// Lower score first, ties by lower action index. `-0.0` and `0.0` are equal
/// (scores are normalised by `+ 0.0` before they are compared).
fn by_score(x: &(f64, usize), y: &(f64, usize)) -> std::cmp::Ordering {
    x.0.total_cmp(&y.0).then(x.1.cmp(&y.1))
}

impl UntakenRanking {
    /// No action taken, over `n_actions` actions.
    pub(crate) fn new(n_actions: usize) -> Self {
        Self {
            taken: vec![false; n_actions],
            scored: Vec::with_capacity(n_actions),
        }
    }

    /// Number of actions.
    pub(crate) fn n_actions(&self) -> usize {
        self.taken.len()
    }

    /// Records that `action` was taken. Errors on an unknown action.
    pub(crate) fn mark(&mut self, action: usize) -> Result<()> {
        check_action("observed action", action, self.taken.len())?;
        self.taken[action] = true;
        Ok(())
    }

    /// A new trial: no action taken.
    pub(crate) fn reset(&mut self) {
        self.taken.fill(false);
    }

    /// The `k` untaken actions of lowest `score(action)` (all untaken actions
    /// when fewer remain; at least one when `k >= 1`), lowest first, ties by
    /// action index. When every action was taken, the memory is cleared first.
    /// The first error of `score` is returned.
    pub(crate) fn best(
        &mut self,
        k: usize,
        mut score: impl FnMut(usize) -> Result<f64>,
    ) -> Result<&[(f64, usize)]> {
        if self.taken.iter().all(|&t| t) {
            self.taken.fill(false);
        }
        self.scored.clear();
        for a in 0..self.taken.len() {
            if !self.taken[a] {
                self.scored.push((score(a)? + 0.0, a));
            }
        }
        let k = k.max(1).min(self.scored.len());
        if k == 0 {
            return Ok(&[]);
        }
        if k < self.scored.len() {
            self.scored.select_nth_unstable_by(k - 1, by_score);
        }
        let best = &mut self.scored[..k];
        // A stable order of the chosen set, so a draw from it depends on the scores only.
        best.sort_unstable_by(by_score);
        Ok(best)
    }

    /// One action drawn uniformly with `rng` among [`Self::best`]`(k, score)`;
    /// `rng` is not used when only one action is eligible (so `k = 1` is the
    /// greedy choice with the stream untouched). The first error of `score` is returned.
    pub(crate) fn draw_best(
        &mut self,
        k: usize,
        score: impl FnMut(usize) -> Result<f64>,
        rng: &mut dyn Rng,
    ) -> Result<usize> {
        let best = self.best(k, score)?;
        Ok(if best.len() == 1 {
            best[0].1
        } else {
            best[rng.random_range(0..best.len())].1
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The best `k` are untaken, sorted, and no untaken action outside
        /// them scores lower.
        #[test]
        fn the_best_are_the_lowest_untaken(
            scores in proptest::collection::vec(-3.0f64..3.0, 1..20),
            taken in proptest::collection::vec(any::<bool>(), 20),
            k in 1usize..25,
        ) {
            let n = scores.len();
            let mut r = UntakenRanking::new(n);
            for a in (0..n).filter(|&a| taken[a]) {
                r.mark(a).unwrap();
            }
            let all_taken = (0..n).all(|a| taken[a]);
            let best: Vec<(f64, usize)> = r.best(k, |a| Ok(scores[a])).unwrap().to_vec();
            let untaken: Vec<usize> = (0..n).filter(|&a| all_taken || !taken[a]).collect();
            prop_assert_eq!(best.len(), k.min(untaken.len()));
            prop_assert!(best.windows(2).all(|w| by_score(&w[0], &w[1]).is_lt()));
            for &(s, a) in &best {
                prop_assert!(untaken.contains(&a));
                prop_assert_eq!(s, scores[a]);
            }
            let worst = best.last().unwrap();
            for &a in &untaken {
                if !best.iter().any(|b| b.1 == a) {
                    prop_assert!(by_score(worst, &(scores[a], a)).is_lt());
                }
            }
        }
    }

    #[test]
    fn memory_clears_once_every_action_was_taken() {
        let mut r = UntakenRanking::new(2);
        r.mark(0).unwrap();
        assert_eq!(r.best(5, |_| Ok(0.0)).unwrap(), &[(0.0, 1)]);
        r.mark(1).unwrap();
        assert_eq!(
            r.best(5, |a| Ok(-(a as f64))).unwrap(),
            &[(-1.0, 1), (0.0, 0)]
        );
        assert!(r.mark(2).is_err());
        // -0.0 and 0.0 tie: the lower index first.
        r.reset();
        assert_eq!(
            r.best(1, |a| Ok(if a == 1 { -0.0 } else { 0.0 })).unwrap()[0].1,
            0
        );
    }
}
