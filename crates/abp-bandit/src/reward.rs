//! `RiskReward`: the reward of one perceptual decision as a negative linear Bayes risk [P001 Eq. 9].

use serde::{Deserialize, Serialize};

use crate::param_check::non_negative;
use crate::{BanditError, Result, Valid};

/// Reward of a decision as minus a linear Bayes risk, [P001 Eq. 9]: `r = -alpha * T - beta * e`.
///
/// `T` is the decision time (number of contacts/taps until the belief threshold was crossed)
/// and `e` the decision error (in paper 001 the absolute error `|w_id - w_test|` of the rod
/// diameter, in mm). Larger `alpha` penalises slow decisions, larger `beta` wrong ones; only
/// the ratio `alpha / beta` changes which arm is best (paper 001 Sec. II-A; Figs. 6-7 use
/// `alpha / beta` in `[0, 0.4]`, Fig. 6 uses 0.2). Rewards are in "reward units": with the
/// defaults below they lie in roughly `[-8, -0.2]` for `T` in 1-20 and `e` in 0-4 mm.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `alpha` | 0.2 | cost per contact (decision time) | finite, `>= 0` |
/// | `beta` | 1.0 | cost per unit of decision error | finite, `>= 0`, not both zero |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RiskReward {
    /// Cost per contact of decision time, `alpha` in [P001 Eq. 9].
    pub alpha: f64,
    /// Cost per unit of decision error, `beta` in [P001 Eq. 9].
    pub beta: f64,
}

impl Default for RiskReward {
    fn default() -> Self {
        Self {
            alpha: 0.2,
            beta: 1.0,
        }
    }
}

impl RiskReward {
    /// Check both coefficients are finite and `>= 0`, and not both zero.
    ///
    /// # Errors
    /// [`BanditError::InvalidParam`] naming `alpha` or `beta`; [`BanditError::DegenerateRisk`] if both are 0.
    pub fn check(&self) -> Result<Valid<Self>> {
        non_negative("alpha", self.alpha)?;
        non_negative("beta", self.beta)?;
        if self.alpha == 0.0 && self.beta == 0.0 {
            return Err(BanditError::DegenerateRisk);
        }
        Ok(Valid::new_checked(*self))
    }

    /// [P001 Eq. 9]: `-alpha * contacts - beta * error`.
    ///
    /// `contacts` is the decision time `T` (taps), `error` the decision error `e` (e.g. mm).
    /// Pure arithmetic: NaN or infinite inputs give a non-finite reward, which every
    /// [`Learner::update`](crate::Learner::update) rejects with [`BanditError::NonFiniteReward`].
    #[must_use]
    pub fn reward(&self, contacts: f64, error: f64) -> f64 {
        -self.alpha * contacts - self.beta * error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq9_closed_form() {
        let r = RiskReward {
            alpha: 0.2,
            beta: 1.0,
        };
        assert_eq!(r.check().unwrap().reward(3.0, 2.0), -0.2 * 3.0 - 2.0);
        assert_eq!(r.reward(0.0, 0.0), 0.0);
        assert!(r.reward(f64::NAN, 0.0).is_nan());
        // Only the ratio alpha / beta changes the ordering of outcomes.
        let scaled = RiskReward {
            alpha: 2.0,
            beta: 10.0,
        };
        assert_eq!(scaled.reward(3.0, 2.0), 10.0 * r.reward(3.0, 2.0));
    }

    #[test]
    fn invalid_coefficients() {
        let bad = |alpha, beta| RiskReward { alpha, beta }.check();
        assert!(matches!(
            bad(-0.1, 1.0),
            Err(BanditError::InvalidParam { name: "alpha", .. })
        ));
        assert!(matches!(
            bad(0.1, f64::NAN),
            Err(BanditError::InvalidParam { name: "beta", .. })
        ));
        assert!(bad(f64::INFINITY, 1.0).is_err());
        assert_eq!(bad(0.0, 0.0), Err(BanditError::DegenerateRisk));
        assert!(bad(0.0, 1.0).is_ok());
        assert!(bad(1.0, 0.0).is_ok());
    }

    #[test]
    fn reads_from_ron_and_rejects_unknown_fields() {
        let r: RiskReward = ron::from_str("(alpha: 0.1)").unwrap();
        assert_eq!(
            r,
            RiskReward {
                alpha: 0.1,
                beta: 1.0
            }
        );
        assert!(ron::from_str::<RiskReward>("(alpha: 0.1, gamma: 2.0)").is_err());
    }
}
