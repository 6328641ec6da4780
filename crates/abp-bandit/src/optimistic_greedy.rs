//! `OptimisticGreedy`: the learner of paper 001 (Sec. II-A, [P001 Eq. 10]): greedy on running means
//! started at an optimistic value.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::argmax::argmax_arm;
use crate::param_check::finite;
use crate::{ArmStats, Learner, Result, Valid};

/// Parameters of [`OptimisticGreedy`].
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `initial_value` | 100.0 | `Q_a` before the first pull; set it above every achievable reward so each arm is tried once (paper 001 used 100 reward units) | finite |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimisticGreedyParams {
    /// Initial estimate `Q_a` of every arm, in reward units.
    pub initial_value: f64,
}

impl Default for OptimisticGreedyParams {
    fn default() -> Self {
        Self {
            initial_value: 100.0,
        }
    }
}

impl OptimisticGreedyParams {
    /// Check the parameters.
    ///
    /// # Errors
    /// [`BanditError::InvalidParam`](crate::BanditError::InvalidParam) if `initial_value` is not finite.
    pub fn check(&self) -> Result<Valid<Self>> {
        finite("initial_value", self.initial_value)?;
        Ok(Valid::new_checked(*self))
    }
}

/// Greedy learner with optimistic initial values and incremental means, [P001 Eq. 10].
///
/// `select` returns an arm of maximal `Q_a` (ties broken uniformly by the rng); `update` applies
/// `Q_a <- Q_a + (r - Q_a) / (n_a + 1)`. With `initial_value` above every reward, every arm is
/// pulled once before any is pulled twice; after that it is pure exploitation of the sample
/// means, so a single unlucky first reward can hide the best arm for good.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimisticGreedy {
    stats: ArmStats,
}

impl OptimisticGreedy {
    /// A learner over `n_arms` arms.
    ///
    /// # Errors
    /// [`BanditError::NoArms`](crate::BanditError::NoArms) if `n_arms == 0`.
    pub fn new(n_arms: usize, params: Valid<OptimisticGreedyParams>) -> Result<Self> {
        Ok(Self {
            stats: ArmStats::new(n_arms, params.initial_value)?,
        })
    }

    /// The per-arm statistics (counts, means, squared deviations).
    #[must_use]
    pub fn stats(&self) -> &ArmStats {
        &self.stats
    }
}

impl Learner for OptimisticGreedy {
    fn select(&mut self, rng: &mut dyn Rng) -> usize {
        argmax_arm(self.stats.means(), rng)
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
    fn tries_every_arm_then_exploits() {
        let mut l =
            OptimisticGreedy::new(3, OptimisticGreedyParams::default().check().unwrap()).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        let rewards = [-3.0, -1.0, -2.0];
        let mut first = Vec::new();
        for _ in 0..3 {
            let a = l.select(&mut rng);
            first.push(a);
            l.update(a, rewards[a]).unwrap();
        }
        first.sort_unstable();
        assert_eq!(first, vec![0, 1, 2]);
        assert_eq!(l.estimates(), &rewards);
        for _ in 0..5 {
            assert_eq!(l.select(&mut rng), 1);
        }
        assert_eq!(l.best_arm(), 1);
    }

    #[test]
    fn errors() {
        assert!(matches!(
            OptimisticGreedyParams {
                initial_value: f64::NAN
            }
            .check(),
            Err(BanditError::InvalidParam {
                name: "initial_value",
                ..
            })
        ));
        let p = OptimisticGreedyParams::default().check().unwrap();
        assert!(matches!(
            OptimisticGreedy::new(0, p),
            Err(BanditError::NoArms { .. })
        ));
        let mut l = OptimisticGreedy::new(2, p).unwrap();
        assert!(l.update(2, 0.0).is_err());
        assert!(l.update(0, f64::INFINITY).is_err());
        assert_eq!(l.total_pulls(), 0);
    }
}
