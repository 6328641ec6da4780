//! `EpsilonGreedy`: greedy on running means [P001 Eq. 10], exploring a uniformly random arm
//! with probability epsilon.

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::argmax::argmax_arm;
use crate::param_check::{finite, unit_interval};
use crate::{ArmStats, Learner, Result, Valid};

/// Parameters of [`EpsilonGreedy`].
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `epsilon` | 0.1 | probability of pulling a uniformly random arm instead of the greedy one | `[0, 1]` |
/// | `initial_value` | 0.0 | `Q_a` before the first pull (set it above every reward for optimistic starts) | finite |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpsilonGreedyParams {
    /// Exploration probability.
    pub epsilon: f64,
    /// Initial estimate of every arm, in reward units.
    pub initial_value: f64,
}

impl Default for EpsilonGreedyParams {
    fn default() -> Self {
        Self {
            epsilon: 0.1,
            initial_value: 0.0,
        }
    }
}

impl EpsilonGreedyParams {
    /// Check the parameters.
    ///
    /// # Errors
    /// [`BanditError::InvalidParam`](crate::BanditError::InvalidParam) if `epsilon` is outside
    /// `[0, 1]` or `initial_value` is not finite.
    pub fn check(&self) -> Result<Valid<Self>> {
        unit_interval("epsilon", self.epsilon)?;
        finite("initial_value", self.initial_value)?;
        Ok(Valid::new_checked(*self))
    }
}

/// Epsilon-greedy learner (Sutton & Barto ch. 2) with the incremental means of [P001 Eq. 10].
///
/// Each `select` draws one uniform number; below `epsilon` it returns a uniformly random arm,
/// otherwise an arm of maximal estimate (ties broken by the rng).
#[derive(Debug, Clone, PartialEq)]
pub struct EpsilonGreedy {
    stats: ArmStats,
    epsilon: f64,
}

impl EpsilonGreedy {
    /// A learner over `n_arms` arms.
    ///
    /// # Errors
    /// [`BanditError::NoArms`](crate::BanditError::NoArms) if `n_arms == 0`.
    pub fn new(n_arms: usize, params: Valid<EpsilonGreedyParams>) -> Result<Self> {
        Ok(Self {
            stats: ArmStats::new(n_arms, params.initial_value)?,
            epsilon: params.epsilon,
        })
    }

    /// The per-arm statistics (counts, means, squared deviations).
    #[must_use]
    pub fn stats(&self) -> &ArmStats {
        &self.stats
    }
}

impl Learner for EpsilonGreedy {
    fn select(&mut self, rng: &mut dyn Rng) -> usize {
        if rng.random::<f64>() < self.epsilon {
            rng.random_range(0..self.stats.n_arms())
        } else {
            argmax_arm(self.stats.means(), rng)
        }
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

    fn learner(epsilon: f64) -> EpsilonGreedy {
        let p = EpsilonGreedyParams {
            epsilon,
            initial_value: 0.0,
        };
        EpsilonGreedy::new(4, p.check().unwrap()).unwrap()
    }

    #[test]
    fn epsilon_zero_is_greedy_and_one_is_uniform() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(9);
        let mut greedy = learner(0.0);
        greedy.update(2, 1.0).unwrap();
        assert!((0..200).all(|_| greedy.select(&mut rng) == 2));

        let mut uniform = learner(1.0);
        uniform.update(2, 1.0).unwrap();
        let mut seen = [0_u32; 4];
        for _ in 0..4000 {
            seen[uniform.select(&mut rng)] += 1;
        }
        assert!(seen.iter().all(|&c| (850..1150).contains(&c)), "{seen:?}");
    }

    #[test]
    fn exploration_rate_matches_epsilon() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(10);
        let mut l = learner(0.2);
        l.update(0, 1.0).unwrap();
        // Non-greedy picks happen with probability epsilon * 3/4 = 0.15.
        let off = (0..10_000).filter(|_| l.select(&mut rng) != 0).count();
        assert!((1350..1650).contains(&off), "{off}");
    }

    #[test]
    fn bad_params() {
        for e in [-0.01, 1.01, f64::NAN] {
            let p = EpsilonGreedyParams {
                epsilon: e,
                initial_value: 0.0,
            };
            assert!(matches!(
                p.check(),
                Err(BanditError::InvalidParam {
                    name: "epsilon",
                    ..
                })
            ));
        }
        let p = EpsilonGreedyParams {
            epsilon: 0.5,
            initial_value: f64::NEG_INFINITY,
        };
        assert!(p.check().is_err());
    }
}
