//! `Ucb1`: upper-confidence-bound learner (Auer et al. 2002) with a reward scale for rewards
//! outside `[0, 1]`.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::argmax::argmax_arm;
use crate::param_check::{non_negative, positive};
use crate::{ArmStats, Learner, Result, Valid};

/// Parameters of [`Ucb1`].
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `exploration` | 1.0 | multiplier `c` of the confidence width (1 is textbook UCB1, 0 is greedy) | finite, `>= 0` |
/// | `reward_scale` | 1.0 | spread `s` of the rewards, e.g. `max - min` of achievable rewards | finite, `> 0` |
///
/// UCB1's bound assumes rewards in `[0, 1]`; paper 001's rewards [P001 Eq. 9] span several reward
/// units (about `alpha * 20 + beta * 4` for 1-20 contacts and 0-4 mm errors), so set
/// `reward_scale` to that span, or to a few noise standard deviations when the noise is
/// much smaller than the span.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Ucb1Params {
    /// Exploration constant `c`.
    pub exploration: f64,
    /// Reward scale `s`, in reward units.
    pub reward_scale: f64,
}

impl Default for Ucb1Params {
    fn default() -> Self {
        Self {
            exploration: 1.0,
            reward_scale: 1.0,
        }
    }
}

impl Ucb1Params {
    /// Check the parameters.
    ///
    /// # Errors
    /// [`BanditError::InvalidParam`](crate::BanditError::InvalidParam) if `exploration` is
    /// negative or not finite, or `reward_scale` is not finite and positive.
    pub fn check(&self) -> Result<Valid<Self>> {
        non_negative("exploration", self.exploration)?;
        positive("reward_scale", self.reward_scale)?;
        Ok(Valid::new_checked(*self))
    }
}

/// UCB1: pull every arm once (in random order), then the arm maximising
/// `Q_a + c * s * sqrt(2 ln t / n_a)`, with `Q_a` the running mean [P001 Eq. 10],
/// `t` the total pulls and `n_a` the arm's pulls.
///
/// `estimates()` are the running means (0 for arms never pulled). `select` is allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct Ucb1 {
    stats: ArmStats,
    width: f64,
    index: Vec<f64>,
}

impl Ucb1 {
    /// A learner over `n_arms` arms.
    ///
    /// # Errors
    /// [`BanditError::NoArms`](crate::BanditError::NoArms) if `n_arms == 0`.
    pub fn new(n_arms: usize, params: Valid<Ucb1Params>) -> Result<Self> {
        Ok(Self {
            stats: ArmStats::new(n_arms, 0.0)?,
            width: params.exploration * params.reward_scale,
            index: vec![0.0; n_arms],
        })
    }

    /// The per-arm statistics (counts, means, squared deviations).
    #[must_use]
    pub fn stats(&self) -> &ArmStats {
        &self.stats
    }

    /// The upper confidence bounds computed by the last `select` (`+inf` for arms not yet pulled).
    #[must_use]
    pub fn indices(&self) -> &[f64] {
        &self.index
    }
}

impl Learner for Ucb1 {
    fn select(&mut self, rng: &mut dyn Rng) -> usize {
        let total = self.stats.total().max(1) as f64;
        let log_t = 2.0 * total.ln();
        let means = self.stats.means();
        for ((idx, &n), &q) in self.index.iter_mut().zip(self.stats.counts()).zip(means) {
            *idx = if n == 0 {
                f64::INFINITY
            } else {
                q + self.width * (log_t / n as f64).sqrt()
            };
        }
        argmax_arm(&self.index, rng)
    }

    fn update(&mut self, arm: usize, reward: f64) -> Result<()> {
        self.stats.push(arm, reward).map(|_| ())
    }

    fn estimates(&self) -> &[f64] {
        self.stats.means()
    }

    fn counts(&self) -> &[u64] {
        self.stats.counts()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BanditError;
    use rand::SeedableRng;

    #[test]
    fn index_closed_form() {
        let p = Ucb1Params {
            exploration: 0.5,
            reward_scale: 4.0,
        };
        let mut l = Ucb1::new(2, p.check().unwrap()).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        l.update(0, 1.0).unwrap();
        l.update(0, 3.0).unwrap();
        l.update(1, 2.5).unwrap();
        l.select(&mut rng);
        let w = 0.5 * 4.0 * (2.0 * 3.0_f64.ln()).sqrt();
        assert!((l.indices()[0] - (2.0 + w / 2.0_f64.sqrt())).abs() < 1e-12);
        assert!((l.indices()[1] - (2.5 + w)).abs() < 1e-12);
    }

    #[test]
    fn untried_arms_come_first_and_zero_exploration_is_greedy() {
        let p = Ucb1Params {
            exploration: 0.0,
            reward_scale: 1.0,
        };
        let mut l = Ucb1::new(3, p.check().unwrap()).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(2);
        l.update(1, 100.0).unwrap();
        let a = l.select(&mut rng);
        assert_ne!(a, 1);
        l.update(0, -1.0).unwrap();
        l.update(2, -1.0).unwrap();
        assert!((0..20).all(|_| l.select(&mut rng) == 1));
    }

    #[test]
    fn bad_params() {
        let bad = |exploration, reward_scale| {
            Ucb1Params {
                exploration,
                reward_scale,
            }
            .check()
        };
        assert!(matches!(
            bad(-1.0, 1.0),
            Err(BanditError::InvalidParam {
                name: "exploration",
                ..
            })
        ));
        assert!(matches!(
            bad(1.0, 0.0),
            Err(BanditError::InvalidParam {
                name: "reward_scale",
                ..
            })
        ));
        assert!(bad(f64::NAN, 1.0).is_err());
        assert!(bad(1.0, f64::INFINITY).is_err());
        assert!(bad(0.0, 1e-9).is_ok());
    }
}
