//! `GaussianThompson`: Thompson sampling with an independent Gaussian posterior on each arm's mean.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::argmax::argmax_arm;
use crate::normal::standard_normal_pair;
use crate::param_check::{finite, positive};
use crate::{ArmStats, Learner, Result, Valid};

/// The reward noise model of [`GaussianThompson`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum NoiseModel {
    /// Rewards scatter around their arm's mean with this known standard deviation (reward units).
    Known {
        /// Noise standard deviation, finite and `> 0`.
        std: f64,
    },
    /// The noise variance is shared by all arms and estimated from the pooled within-arm
    /// scatter, `(w0 * s0^2 + sum_a SS_a) / (w0 + sum_a (n_a - 1))`, with `SS_a` the sum of
    /// squared deviations of arm `a`'s rewards from their mean.
    Pooled {
        /// Prior guess `s0` of the noise standard deviation, finite and `> 0`.
        prior_std: f64,
        /// Weight `w0` of the prior guess in pseudo-degrees of freedom, finite and `> 0`.
        prior_weight: f64,
    },
}

impl Default for NoiseModel {
    fn default() -> Self {
        Self::Pooled {
            prior_std: 1.0,
            prior_weight: 2.0,
        }
    }
}

/// Parameters of [`GaussianThompson`].
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `prior_mean` | 0.0 | prior mean `mu0` of every arm's mean reward | finite |
/// | `prior_std` | 10.0 | prior standard deviation `tau0` of every arm's mean reward; large = vague | finite, `> 0` |
/// | `noise` | `Pooled { prior_std: 1.0, prior_weight: 2.0 }` | reward noise: `Known { std }` or pooled estimate | stds and weight finite, `> 0` |
///
/// Defaults suit paper 001's reward units ([P001 Eq. 9] with `alpha = 0.2`, `beta = 1`: means in about
/// `[-8, 0]`, noise about 1). With `prior_mean` above every reward the prior is optimistic and
/// arms never pulled are sampled high, like [`OptimisticGreedy`](crate::OptimisticGreedy).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaussianThompsonParams {
    /// Prior mean `mu0` of each arm's mean reward.
    pub prior_mean: f64,
    /// Prior standard deviation `tau0` of each arm's mean reward.
    pub prior_std: f64,
    /// Reward noise model.
    pub noise: NoiseModel,
}

impl Default for GaussianThompsonParams {
    fn default() -> Self {
        Self {
            prior_mean: 0.0,
            prior_std: 10.0,
            noise: NoiseModel::default(),
        }
    }
}

impl GaussianThompsonParams {
    /// Check the parameters.
    ///
    /// # Errors
    /// [`BanditError::InvalidParam`](crate::BanditError::InvalidParam) naming the first bad field
    /// (`prior_mean`, `prior_std`, `noise.std`, `noise.prior_std` or `noise.prior_weight`).
    pub fn check(&self) -> Result<Valid<Self>> {
        finite("prior_mean", self.prior_mean)?;
        positive("prior_std", self.prior_std)?;
        match self.noise {
            NoiseModel::Known { std } => {
                positive("noise.std", std)?;
            }
            NoiseModel::Pooled {
                prior_std,
                prior_weight,
            } => {
                positive("noise.prior_std", prior_std)?;
                positive("noise.prior_weight", prior_weight)?;
            }
        }
        Ok(Valid::new_checked(*self))
    }
}

/// Gaussian Thompson sampling: each arm's mean has the conjugate posterior
/// `N(m_a, 1 / lambda_a)` with `lambda_a = 1/tau0^2 + n_a/sigma^2` and
/// `m_a = (mu0/tau0^2 + n_a * mean_a / sigma^2) / lambda_a`; `select` draws one sample per
/// arm and returns the largest.
///
/// `sigma^2` is the known noise variance or the current pooled estimate ([`NoiseModel`]).
/// `estimates()` are the posterior means `m_a`. `select` is allocation-free; it draws one
/// normal per arm (Box-Muller), so it costs `O(n_arms)` transcendental calls.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianThompson {
    stats: ArmStats,
    params: GaussianThompsonParams,
    /// Sum over arms of squared deviations from the arm means.
    pooled_sq_dev: f64,
    /// Sum over arms of `max(n_a - 1, 0)`.
    pooled_dof: u64,
    noise_var: f64,
    post_mean: Vec<f64>,
    post_std: Vec<f64>,
    sample: Vec<f64>,
}

impl GaussianThompson {
    /// A learner over `n_arms` arms.
    ///
    /// # Errors
    /// [`BanditError::NoArms`](crate::BanditError::NoArms) if `n_arms == 0`.
    pub fn new(n_arms: usize, params: Valid<GaussianThompsonParams>) -> Result<Self> {
        let params = params.into_inner();
        let stats = ArmStats::new(n_arms, params.prior_mean)?;
        let mut learner = Self {
            stats,
            params,
            pooled_sq_dev: 0.0,
            pooled_dof: 0,
            noise_var: 1.0,
            post_mean: vec![params.prior_mean; n_arms],
            post_std: vec![params.prior_std; n_arms],
            sample: vec![0.0; n_arms],
        };
        learner.refresh_posterior();
        Ok(learner)
    }

    /// The noise variance `sigma^2` in use (known, or the current pooled estimate).
    #[must_use]
    pub fn noise_variance(&self) -> f64 {
        self.noise_var
    }

    /// Posterior standard deviation of every arm's mean.
    #[must_use]
    pub fn posterior_std(&self) -> &[f64] {
        &self.post_std
    }

    /// The per-arm statistics (counts, sample means, squared deviations).
    #[must_use]
    pub fn stats(&self) -> &ArmStats {
        &self.stats
    }

    fn refresh_posterior(&mut self) {
        self.noise_var = match self.params.noise {
            NoiseModel::Known { std } => std * std,
            NoiseModel::Pooled {
                prior_std,
                prior_weight,
            } => {
                (prior_weight * prior_std * prior_std + self.pooled_sq_dev)
                    / (prior_weight + self.pooled_dof as f64)
            }
        };
        let prior_prec = 1.0 / (self.params.prior_std * self.params.prior_std);
        let prior_term = prior_prec * self.params.prior_mean;
        let counts = self.stats.counts();
        let means = self.stats.means();
        for a in 0..counts.len() {
            let data_prec = counts[a] as f64 / self.noise_var;
            let prec = prior_prec + data_prec;
            self.post_mean[a] = (prior_term + data_prec * means[a]) / prec;
            self.post_std[a] = prec.sqrt().recip();
        }
    }
}

impl Learner for GaussianThompson {
    fn select(&mut self, rng: &mut dyn Rng) -> usize {
        for (pair, chunk) in self.sample.chunks_mut(2).enumerate() {
            let (z0, z1) = standard_normal_pair(rng);
            let a = 2 * pair;
            chunk[0] = self.post_mean[a] + self.post_std[a] * z0;
            if let Some(second) = chunk.get_mut(1) {
                *second = self.post_mean[a + 1] + self.post_std[a + 1] * z1;
            }
        }
        argmax_arm(&self.sample, rng)
    }

    fn update(&mut self, arm: usize, reward: f64) -> Result<()> {
        self.stats.check_pull(arm, reward)?;
        let before = self.stats.squared_deviations()[arm];
        let had_data = self.stats.counts()[arm] > 0;
        self.stats.push(arm, reward)?;
        self.pooled_sq_dev += self.stats.squared_deviations()[arm] - before;
        if had_data {
            self.pooled_dof += 1;
        }
        self.refresh_posterior();
        Ok(())
    }

    fn estimates(&self) -> &[f64] {
        &self.post_mean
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
    fn conjugate_posterior_closed_form() {
        let p = GaussianThompsonParams {
            prior_mean: 1.0,
            prior_std: 2.0,
            noise: NoiseModel::Known { std: 1.0 },
        };
        let mut l = GaussianThompson::new(2, p.check().unwrap()).unwrap();
        l.update(0, 3.0).unwrap();
        l.update(0, 5.0).unwrap();
        // precision 1/4 + 2 = 2.25; mean (1/4 + 8) / 2.25.
        assert!((l.estimates()[0] - 8.25 / 2.25).abs() < 1e-12);
        assert!((l.posterior_std()[0] - 2.25_f64.sqrt().recip()).abs() < 1e-12);
        assert_eq!(l.estimates()[1], 1.0);
        assert_eq!(l.posterior_std()[1], 2.0);
    }

    #[test]
    fn pooled_noise_closed_form() {
        let p = GaussianThompsonParams {
            noise: NoiseModel::Pooled {
                prior_std: 1.0,
                prior_weight: 2.0,
            },
            ..GaussianThompsonParams::default()
        };
        let mut l = GaussianThompson::new(3, p.check().unwrap()).unwrap();
        assert_eq!(l.noise_variance(), 1.0);
        for (arm, r) in [(0, 1.0), (0, 3.0), (1, 10.0), (2, 0.0), (2, 4.0), (2, 8.0)] {
            l.update(arm, r).unwrap();
        }
        // SS: arm 0 -> 2, arm 2 -> 32; dof 1 + 2; (2 * 1 + 34) / (2 + 3).
        assert!((l.noise_variance() - 36.0 / 5.0).abs() < 1e-12);
    }

    #[test]
    fn concentrates_on_the_best_arm() {
        let p = GaussianThompsonParams::default().check().unwrap();
        let mut l = GaussianThompson::new(3, p).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(4);
        let means = [-2.0, -1.0, -3.0];
        let mut noise = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        for _ in 0..600 {
            let a = l.select(&mut rng);
            let (z, _) = standard_normal_pair(&mut noise);
            l.update(a, means[a] + 0.5 * z).unwrap();
        }
        assert_eq!(l.best_arm(), 1);
        assert!(l.counts()[1] > 450, "{:?}", l.counts());
    }

    #[test]
    fn bad_params_and_pulls() {
        let with = |noise| GaussianThompsonParams {
            noise,
            ..GaussianThompsonParams::default()
        };
        assert!(matches!(
            with(NoiseModel::Known { std: 0.0 }).check(),
            Err(BanditError::InvalidParam {
                name: "noise.std",
                ..
            })
        ));
        assert!(matches!(
            with(NoiseModel::Pooled {
                prior_std: 1.0,
                prior_weight: -1.0
            })
            .check(),
            Err(BanditError::InvalidParam {
                name: "noise.prior_weight",
                ..
            })
        ));
        let p = GaussianThompsonParams {
            prior_std: f64::NAN,
            ..GaussianThompsonParams::default()
        };
        assert!(p.check().is_err());
        let mut l =
            GaussianThompson::new(2, GaussianThompsonParams::default().check().unwrap()).unwrap();
        assert!(l.update(0, f64::NAN).is_err());
        assert!(l.update(5, 0.0).is_err());
        assert_eq!(l.noise_variance(), 1.0);
        assert_eq!(l.total_pulls(), 0);
    }
}
