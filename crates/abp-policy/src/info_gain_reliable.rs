//! Information gain trusted as far as the trial's contacts are informative
//! (beyond papers 000-002): a per-contact informativeness with an unknown
//! probability, its posterior from the trial's contacts, and the ranking
//! followed with the posterior mean.
//!
//! The belief update [P002 Eqs. 4-5] and the stop rule [P002 Eq. 6] are the
//! paper's; only the choice of the next action differs.

use abp_filter::Belief;
use rand::Rng;

use crate::trusted::TrustedChoice;
use crate::{ActionPolicy, InfoGainActions, InitialExploration, PolicyError, Result};

/// Number of equally spaced cells of `[0, 1]` on which the posterior over
/// `rho` is integrated (midpoint rule). A numerical-integration resolution,
/// not a tuned constant: the posterior mean it gives differs from the exact
/// one by `O(1 / CELLS^2)` for a smooth posterior.
pub const RELIABILITY_CELLS: usize = 128;

/// Information gain whose ranking is followed with the posterior mean
/// probability that a contact of the trial is informative, else random
/// exploration without repeats.
///
/// Each contact is **informative** with an unknown probability `rho`, uniform
/// on `[0, 1]` at the trial's start (Beta(1, 1)): an informative contact comes
/// from the true class with the model's likelihoods, so its predictive
/// probability is `p1 = sum_c b(c) L(z | c)`, Bayes' normaliser under the
/// belief `b` before the update [P002 Eq. 5]; an uninformative one comes from
/// a class drawn afresh, `p0 = sum_c L(z | c) / N`. A contact's predictive
/// probability is `rho p1 + (1 - rho) p0`, so the posterior over `rho` after
/// the trial's contacts is proportional to `prod_t (1 - rho + rho r_t)` with
/// `r_t = p1 / p0` the contact's predictive ratio (the same ratio as
/// [`crate::InfoGainConfirmed`]'s increment, `log r_t`; it is 1 for a first
/// contact from a uniform belief). The posterior is held on the midpoints of
/// [`RELIABILITY_CELLS`] equal cells of `[0, 1]` and normalised after every
/// contact; the **trust** is its mean, `E[rho | contacts]`, 1/2 at the start.
///
/// Unlike [`crate::InfoGainConfirmed`]'s all-or-nothing comparison (the
/// odds of "every contact informative" against "none"), one contradicting
/// contact among agreeing ones lowers the trust by a bounded amount, and a
/// trial with mixed evidence settles at an intermediate trust.
///
/// Each choice after the initial exploration follows the ranking with
/// probability = trust (one uniform number from the `rng`): the uniform draw
/// among the `candidates` untaken actions of best expected objective (the
/// wrapped [`InfoGainActions`]' predictor and objective; `candidates = 1` is
/// [`crate::InfoGainSpread`]'s greedy choice); otherwise a uniform draw among
/// all untaken actions. Nothing is fitted: the prior is uniform and the ratios
/// come from the model's own likelihoods.
///
/// Deterministic for a given `rng` state; `choose` and `observe` do not
/// allocate after the first call.
#[derive(Debug, Clone, PartialEq)]
pub struct InfoGainReliable {
    choice: TrustedChoice,
    /// Posterior over `rho` on the cell midpoints, summing to 1.
    posterior: Vec<f64>,
    /// Contacts observed in this trial.
    contacts: usize,
}

/// The midpoint of cell `j` of `[0, 1]`.
fn rho(j: usize) -> f64 {
    (j as f64 + 0.5) / RELIABILITY_CELLS as f64
}

impl InfoGainReliable {
    /// Wraps `inner` (its predictor and objective); `initial` is the initial
    /// exploration (checked against the same actions); `candidates` is the
    /// number of best-ranked untaken actions a trusted choice is drawn from.
    ///
    /// Errors: `candidates == 0` ([`PolicyError::InvalidCount`]) or an initial
    /// exploration over another number of actions ([`PolicyError::PredictorShape`]).
    pub fn new(
        inner: InfoGainActions,
        initial: InitialExploration,
        candidates: usize,
    ) -> Result<Self> {
        Ok(Self {
            choice: TrustedChoice::new(inner, initial, candidates)?,
            posterior: vec![1.0 / RELIABILITY_CELLS as f64; RELIABILITY_CELLS],
            contacts: 0,
        })
    }

    /// The number of best-ranked actions a trusted choice is drawn from.
    pub fn candidates(&self) -> usize {
        self.choice.candidates()
    }

    /// The posterior over `rho` on the midpoints `(j + 1/2) / RELIABILITY_CELLS`
    /// of its cells: non-negative, finite, summing to 1.
    pub fn posterior(&self) -> &[f64] {
        &self.posterior
    }

    /// `E[rho | contacts of this trial]`: the probability that the next
    /// choice follows the ranking (1/2 at the trial's start), in `[0, 1]`.
    pub fn trust(&self) -> f64 {
        self.posterior
            .iter()
            .enumerate()
            .map(|(j, w)| w * rho(j))
            .sum::<f64>()
            .clamp(0.0, 1.0)
    }

    /// Multiplies the posterior by the likelihood of one contact of log
    /// predictive ratio `log_ratio` and normalises it.
    fn update(&mut self, log_ratio: f64) -> Result<()> {
        let r = log_ratio.exp();
        let mut sum = 0.0;
        for (j, w) in self.posterior.iter_mut().enumerate() {
            let q = rho(j);
            *w *= (1.0 - q) + q * r;
            sum += *w;
        }
        if !(sum.is_finite() && sum > 0.0) {
            return Err(PolicyError::ReliabilityNormaliser {
                contact: self.contacts,
                value: sum,
            });
        }
        self.posterior.iter_mut().for_each(|w| *w /= sum);
        self.contacts += 1;
        Ok(())
    }
}

impl ActionPolicy for InfoGainReliable {
    fn name(&self) -> &str {
        "info_gain_reliable"
    }

    fn n_actions(&self) -> usize {
        self.choice.n_actions()
    }

    fn choose(&mut self, belief: &Belief, rng: &mut dyn Rng) -> Result<usize> {
        let trust = self.trust();
        self.choice.choose(belief, trust, rng)
    }

    fn observe(&mut self, action: usize, belief: &Belief) -> Result<()> {
        let log_ratio = self.choice.observe(action, belief)?;
        self.update(log_ratio)
    }

    fn reset(&mut self) {
        self.choice.reset();
        self.posterior.fill(1.0 / RELIABILITY_CELLS as f64);
        self.contacts = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ContactPredictor, ExplorationParams, InfoGainActionParams};
    use abp_core::{ClassSpace, Identity};
    use proptest::prelude::*;

    fn policy() -> InfoGainReliable {
        let space =
            ClassSpace::identity_only(Identity::labelled("object", ["a", "b"]).unwrap()).unwrap();
        let mut b = ContactPredictor::builder(2, 2).unwrap();
        for a in 0..2 {
            for c in 0..2 {
                b.push_log_row(a, c, &[0.0, -1.0]).unwrap();
            }
        }
        let inner =
            InfoGainActions::new(&space, b.build().unwrap(), &InfoGainActionParams::default())
                .unwrap();
        InfoGainReliable::new(inner, ExplorationParams::default().check(2).unwrap(), 1).unwrap()
    }

    #[test]
    fn the_trust_starts_at_one_half() {
        let p = policy();
        assert!((p.trust() - 0.5).abs() < 1e-12, "{}", p.trust());
        let s: f64 = p.posterior().iter().sum();
        assert!((s - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_posterior_mean_matches_the_exact_beta_mean() {
        // Contacts that are certainly informative (r -> infinity relative to 1)
        // are approximated by a large ratio: after t such contacts the exact
        // posterior is Beta(t + 1, 1), mean (t + 1) / (t + 2). Ratios of 0
        // (certainly uninformative): Beta(1, t + 1), mean 1 / (t + 2).
        let mut p = policy();
        for _ in 0..3 {
            p.update(0.0_f64.ln()).unwrap();
        }
        assert!((p.trust() - 1.0 / 5.0).abs() < 1e-4, "{}", p.trust());
        p.reset();
        for _ in 0..3 {
            p.update(1e9_f64.ln()).unwrap();
        }
        assert!((p.trust() - 4.0 / 5.0).abs() < 1e-4, "{}", p.trust());
        // A ratio of 1 tells nothing.
        p.reset();
        p.update(0.0).unwrap();
        assert!((p.trust() - 0.5).abs() < 1e-12);
    }

    proptest! {
        /// After any contacts the posterior stays normalised and finite, the
        /// trust in [0, 1]; agreeing contacts (ratio > 1) raise it, contradicting ones lower it.
        #[test]
        fn the_posterior_stays_normalised(log_ratios in prop::collection::vec(-50.0f64..2.0, 0..80)) {
            let mut p = policy();
            for &l in &log_ratios {
                let before = p.trust();
                p.update(l).unwrap();
                let s: f64 = p.posterior().iter().sum();
                prop_assert!((s - 1.0).abs() < 1e-9, "sum {s}");
                prop_assert!(p.posterior().iter().all(|w| w.is_finite() && *w >= 0.0));
                let t = p.trust();
                prop_assert!((0.0..=1.0).contains(&t));
                if l > 1e-9 {
                    prop_assert!(t >= before - 1e-12, "{before} -> {t} at {l}");
                } else if l < -1e-9 {
                    prop_assert!(t <= before + 1e-12, "{before} -> {t} at {l}");
                }
            }
        }
    }
}
