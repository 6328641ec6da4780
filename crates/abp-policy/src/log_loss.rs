//! Exploration by expected log-loss (beyond papers 000-002): score an action by
//! how much probability the updated belief is expected to give the class that
//! produced the contact, not by how peaked it is expected to be.

use abp_core::{ClassSpace, JointClass};
use abp_filter::Belief;
use rand::Rng;

use crate::untaken::UntakenRanking;
use crate::{ActionPolicy, ContactPredictor, InitialExploration, PolicyError, Result};

/// Smallest posterior a log-loss is taken of (so a row that rules the true class out costs `-ln 1e-300`, finite).
const FLOOR: f64 = 1e-300;

/// Expected log-loss over indexed actions, drawn among the `candidates` best
/// untaken actions.
///
/// For each action `a` not yet taken in this trial,
///
/// `L_a = sum_c P(c | z_{1:t}) * mean_k [ -ln P_{a,c,k}(w(c)) ]`
///
/// where `P_{a,c,k}` is the identity marginal of the belief updated by the
/// predictor's row `(a, c, k)` (Bayes' rule as [P002 Eqs. 4-5]) and `w(c)`
/// is the identity of the hypothesis class `c` that produced the row. The
/// choice is a uniform draw among the `candidates` untaken actions of lowest
/// `L_a` (ties by index; `candidates = 1` is greedy); all actions become
/// untaken again once every action was taken.
///
/// Why: expected entropy ([`crate::InfoGainActions`]) rewards an action whose
/// rows are *peaked*, whether or not the peak is on the class that produced
/// them; on recordings that drift, peaked evidence is often confidently wrong.
/// The log-loss is a proper scoring rule of the updated belief against the
/// true class: a row that is sharp and right lowers it, a row that is sharp
/// and wrong raises it steeply. When the model is right (rows drawn from the
/// model itself) its expectation equals the expected entropy; with held-out
/// rows (a model that did not see them) it measures the evidence as it will
/// be on unseen contacts.
///
/// Deterministic for a given `rng` state; `choose` does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLossActions {
    initial: InitialExploration,
    predictor: ContactPredictor,
    candidates: usize,
    /// Whether every other choice is a uniform draw among all untaken actions.
    alternate: bool,
    /// Identity of every belief class.
    identity_of: Vec<usize>,
    step: usize,
    untaken: UntakenRanking,
    /// Identity marginal buffer.
    marginal: Vec<f64>,
}

impl LogLossActions {
    /// The policy over beliefs on `space` with the predictor's actions;
    /// `initial` is the initial exploration, `candidates` the number of
    /// best-ranked actions a choice is drawn from.
    ///
    /// Errors: a predictor whose classes are not the space's, an initial
    /// exploration over another number of actions ([`PolicyError::PredictorShape`])
    /// or `candidates == 0` ([`PolicyError::InvalidCount`]).
    pub fn new(
        space: &ClassSpace,
        predictor: ContactPredictor,
        initial: InitialExploration,
        candidates: usize,
    ) -> Result<Self> {
        let n = predictor.n_actions();
        for (what, expected, found) in [
            (
                "predictor classes vs class space",
                space.len(),
                predictor.n_classes(),
            ),
            (
                "initial exploration actions vs predictor actions",
                n,
                initial.n_actions(),
            ),
        ] {
            if expected != found {
                return Err(PolicyError::PredictorShape {
                    what,
                    expected,
                    found,
                });
            }
        }
        if candidates == 0 {
            return Err(PolicyError::InvalidCount {
                name: "candidates",
                value: 0,
                range: ">= 1",
            });
        }
        Ok(Self {
            identity_of: (0..space.len())
                .map(|c| space.id_of(JointClass(c)))
                .collect(),
            marginal: vec![0.0; space.n_id()],
            candidates: candidates.min(n),
            alternate: false,
            untaken: UntakenRanking::new(n),
            initial,
            predictor,
            step: 0,
        })
    }

    /// The same policy that stakes at most half of a trial's contacts on the
    /// predictor: after the initial exploration, the 1st, 3rd, 5th, ... choice
    /// is a uniform draw among all untaken actions, the others follow the
    /// ranking. So the predictor's favourites can never outnumber the actions
    /// chosen without it, and the first chosen contact is random exploration's.
    pub fn alternating(mut self) -> Self {
        self.alternate = true;
        self
    }

    /// The expected log-loss `L_a` of one contact at `action` from `belief`.
    ///
    /// Errors: a belief of another size ([`PolicyError::PredictorShape`]) or an
    /// unknown action ([`PolicyError::UnknownAction`]).
    pub fn expected_log_loss(&mut self, belief: &Belief, action: usize) -> Result<f64> {
        if belief.len() != self.identity_of.len() {
            return Err(PolicyError::PredictorShape {
                what: "belief classes",
                expected: self.identity_of.len(),
                found: belief.len(),
            });
        }
        crate::exploration::check_action("scored action", action, self.predictor.n_actions())?;
        Ok(expected_log_loss(
            belief.probs(),
            &self.predictor,
            &self.identity_of,
            &mut self.marginal,
            action,
        ))
    }
}

/// `L_a` of the normalised belief `probs` (see [`LogLossActions`]).
fn expected_log_loss(
    probs: &[f64],
    predictor: &ContactPredictor,
    identity_of: &[usize],
    marginal: &mut [f64],
    action: usize,
) -> f64 {
    let n = probs.len();
    let mut sum = 0.0;
    for (c, &w) in probs.iter().enumerate() {
        if w <= 0.0 {
            continue;
        }
        let rows = predictor.rows(action, c);
        let mut value = 0.0;
        for row in rows.chunks_exact(n) {
            marginal.fill(0.0);
            for ((p, r), &i) in probs.iter().zip(row).zip(identity_of) {
                marginal[i] += p * r;
            }
            let total: f64 = marginal.iter().sum();
            // A row whose normaliser underflows leaves the belief unchanged.
            let post = if total >= f64::MIN_POSITIVE && total.is_finite() {
                marginal[identity_of[c]] / total
            } else {
                (0..n)
                    .filter(|&l| identity_of[l] == identity_of[c])
                    .map(|l| probs[l])
                    .sum()
            };
            value -= post.max(FLOOR).ln();
        }
        sum += w * value / (rows.len() / n).max(1) as f64;
    }
    sum
}

impl ActionPolicy for LogLossActions {
    fn name(&self) -> &str {
        "log_loss"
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
        if belief.len() != self.identity_of.len() {
            return Err(PolicyError::PredictorShape {
                what: "belief classes",
                expected: self.identity_of.len(),
                found: belief.len(),
            });
        }
        let chosen = step - self.initial.actions().len();
        if self.alternate && chosen.is_multiple_of(2) {
            return self.untaken.draw_best(usize::MAX, |_| Ok(0.0), rng);
        }
        let (probs, predictor, ids, marginal) = (
            belief.probs(),
            &self.predictor,
            &self.identity_of,
            &mut self.marginal,
        );
        self.untaken.draw_best(
            self.candidates,
            |a| Ok(expected_log_loss(probs, predictor, ids, marginal, a)),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        ExplorationParams, InfoGainActionParams, InfoGainActions, InfoGainParams, Objective,
    };
    use abp_core::stream_rng;
    use proptest::prelude::*;

    fn space() -> ClassSpace {
        abp_testkit::identity_space(&["a", "b"])
    }

    #[test]
    fn sharp_and_wrong_loses_to_soft_and_right() {
        let s = space();
        // Action 0: sharp rows, but class b's row points at a (confidently wrong half the time).
        // Action 1: soft rows, always right. Action 2: uninformative.
        let rows = [
            0.0, -8.0, 0.0, -8.0, // action 0: class a -> a, class b -> a (wrong)
            0.0, -1.0, -1.0, 0.0, // action 1: right, soft
            0.0, 0.0, 0.0, 0.0, // action 2
        ];
        let p = ContactPredictor::from_log_rows(3, 2, 1, &rows).unwrap();
        let b = Belief::uniform(&s);
        let init = ExplorationParams::new([]).check(3).unwrap();
        let mut pol = LogLossActions::new(&s, p.clone(), init, 1).unwrap();
        let mut rng = stream_rng(1, &[3]);
        assert_eq!(pol.choose(&b, &mut rng).unwrap(), 1);
        // Expected entropy prefers the sharp action 0 (its rows are peaked).
        let mut ig = InfoGainActions::new(
            &s,
            p,
            &InfoGainActionParams::new([], InfoGainParams::exact(Objective::Entropy)),
        )
        .unwrap();
        assert_eq!(ig.choose(&b, &mut rng).unwrap(), 0);
        // The uninformative action leaves ln 2.
        assert!((pol.expected_log_loss(&b, 2).unwrap() - 2f64.ln()).abs() < 1e-12);
        assert!(pol.expected_log_loss(&b, 3).is_err());
    }

    #[test]
    fn alternating_draws_the_first_choice_uniformly_and_ranks_the_second() {
        let s = space();
        let rows = [
            0.0, -1.0, -1.0, 0.0, // action 0: right, soft
            0.0, -3.0, -3.0, 0.0, // action 1: right, sharper (the best)
            0.0, 0.0, 0.0, 0.0, // action 2: uninformative
        ];
        let p = ContactPredictor::from_log_rows(3, 2, 1, &rows).unwrap();
        let b = Belief::uniform(&s);
        let mut first = [0usize; 3];
        for seed in 0..60 {
            let init = ExplorationParams::new([]).check(3).unwrap();
            let mut pol = LogLossActions::new(&s, p.clone(), init, 1)
                .unwrap()
                .alternating();
            let mut rng = stream_rng(seed, &[5]);
            let a = pol.choose(&b, &mut rng).unwrap();
            first[a] += 1;
            pol.observe(a, &b).unwrap();
            let second = pol.choose(&b, &mut rng).unwrap();
            // The second choice is the best untaken one.
            assert_eq!(second, if a == 1 { 0 } else { 1 });
        }
        assert!(first.iter().all(|&n| n > 5), "{first:?}");
    }

    proptest! {
        /// For any rows (two per action and class) the loss is finite and at
        /// least 0, and every choice (ranked or alternating) is a distinct
        /// action until all were taken.
        #[test]
        fn choices_are_untaken_and_losses_finite(
            log_rows in proptest::collection::vec(-30.0f64..0.0, 4 * 2 * 2 * 2),
            k in 1usize..5,
            seed in 0u64..100,
            alternate in any::<bool>(),
        ) {
            let s = space();
            let p = ContactPredictor::from_log_rows(4, 2, 2, &log_rows).unwrap();
            let init = ExplorationParams::new([]).check(4).unwrap();
            let mut pol = LogLossActions::new(&s, p, init, k).unwrap();
            if alternate {
                pol = pol.alternating();
            }
            let b = Belief::uniform(&s);
            let mut rng = stream_rng(seed, &[1]);
            let mut seen = Vec::new();
            for _ in 0..4 {
                let a = pol.choose(&b, &mut rng).unwrap();
                prop_assert!(!seen.contains(&a));
                let l = pol.expected_log_loss(&b, a).unwrap();
                prop_assert!(l.is_finite() && l >= 0.0);
                pol.observe(a, &b).unwrap();
                seen.push(a);
            }
        }
    }
}
