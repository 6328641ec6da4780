//! Information gain trusted only as far as the trial confirms the model
//! (beyond papers 000-002): a per-trial Bayesian comparison of two hypotheses
//! about the session, and a Thompson draw between them at each choice.
//!
//! The belief update [P002 Eqs. 4-5] and the stop rule [P002 Eq. 6] are the
//! paper's; only the choice of the next action differs.

use abp_filter::Belief;
use rand::Rng;

use crate::trusted::TrustedChoice;
use crate::{ActionPolicy, InfoGainActions, InitialExploration, Result};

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
    choice: TrustedChoice,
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
    ///
    /// [`PolicyError::InvalidCount`]: crate::PolicyError::InvalidCount
    /// [`PolicyError::PredictorShape`]: crate::PolicyError::PredictorShape
    pub fn new(
        inner: InfoGainActions,
        initial: InitialExploration,
        candidates: usize,
    ) -> Result<Self> {
        Ok(Self {
            choice: TrustedChoice::new(inner, initial, candidates)?,
            log_odds: 0.0,
        })
    }

    /// The number of best-ranked actions a choice under `M1` is drawn from.
    pub fn candidates(&self) -> usize {
        self.choice.candidates()
    }

    /// `P(M1 | contacts of this trial)`: the probability that the model is
    /// right about the trial (1/2 at its start), in `[0, 1]`.
    pub fn trust(&self) -> f64 {
        1.0 / (1.0 + (-self.log_odds).exp())
    }
}

impl ActionPolicy for InfoGainConfirmed {
    fn name(&self) -> &str {
        "info_gain_confirmed"
    }

    fn n_actions(&self) -> usize {
        self.choice.n_actions()
    }

    fn choose(&mut self, belief: &Belief, rng: &mut dyn Rng) -> Result<usize> {
        let trust = self.trust();
        self.choice.choose(belief, trust, rng)
    }

    fn observe(&mut self, action: usize, belief: &Belief) -> Result<()> {
        self.log_odds += self.choice.observe(action, belief)?;
        Ok(())
    }

    fn reset(&mut self) {
        self.choice.reset();
        self.log_odds = 0.0;
    }
}
