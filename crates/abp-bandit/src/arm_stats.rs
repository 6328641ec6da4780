//! Per-arm pull counts and running reward means: the incremental update of [P001 Eq. 10].

use crate::{BanditError, Result};

/// One step of the incremental mean, [P001 Eq. 10]: `Q + (r - Q) / (n + 1)`.
///
/// `q` is the current estimate, `n` the number of rewards already averaged into it and
/// `reward` the new one. With `n = 0` the result is `reward` whatever `q` was, so an
/// optimistic initial value is forgotten at the arm's first pull (Sutton & Barto, ch. 2).
#[must_use]
pub fn incremental_mean(q: f64, n: u64, reward: f64) -> f64 {
    q + (reward - q) / (n as f64 + 1.0)
}

/// Pull counts, running means [P001 Eq. 10] and sums of squared deviations (Welford) of every arm.
///
/// Stored as one slice per statistic so learners can hand out `&[f64]` / `&[u64]` views.
/// Before an arm's first pull its mean is the initial value given to [`ArmStats::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct ArmStats {
    counts: Vec<u64>,
    means: Vec<f64>,
    sq_dev: Vec<f64>,
}

impl ArmStats {
    /// Statistics for `n_arms` arms, every mean starting at `initial` (e.g. an optimistic value).
    ///
    /// # Errors
    /// [`BanditError::NoArms`] if `n_arms == 0`; [`BanditError::InvalidParam`] if `initial` is not finite.
    pub fn new(n_arms: usize, initial: f64) -> Result<Self> {
        if n_arms == 0 {
            return Err(BanditError::NoArms { rows: 1, cols: 0 });
        }
        crate::param_check::finite("initial", initial)?;
        Ok(Self {
            counts: vec![0; n_arms],
            means: vec![initial; n_arms],
            sq_dev: vec![0.0; n_arms],
        })
    }

    /// Number of arms.
    #[must_use]
    pub fn n_arms(&self) -> usize {
        self.counts.len()
    }

    /// Record `reward` for `arm`: [P001 Eq. 10] for the mean, Welford's update for the squared deviations.
    ///
    /// Returns the arm's new mean.
    ///
    /// # Errors
    /// [`BanditError::ArmOutOfRange`] or [`BanditError::NonFiniteReward`]; the statistics are unchanged then.
    pub fn push(&mut self, arm: usize, reward: f64) -> Result<f64> {
        self.check_pull(arm, reward)?;
        let n = self.counts[arm];
        let old = self.means[arm];
        let new = incremental_mean(old, n, reward);
        if n > 0 {
            self.sq_dev[arm] += (reward - old) * (reward - new);
        }
        self.means[arm] = new;
        self.counts[arm] = n + 1;
        Ok(new)
    }

    /// Check that `arm` is in range and `reward` finite, without recording anything.
    ///
    /// # Errors
    /// [`BanditError::ArmOutOfRange`] or [`BanditError::NonFiniteReward`].
    pub fn check_pull(&self, arm: usize, reward: f64) -> Result<()> {
        if arm >= self.n_arms() {
            return Err(BanditError::ArmOutOfRange {
                arm,
                n_arms: self.n_arms(),
            });
        }
        if !reward.is_finite() {
            return Err(BanditError::NonFiniteReward { arm, reward });
        }
        Ok(())
    }

    /// Running mean of every arm (the initial value for arms never pulled).
    #[must_use]
    pub fn means(&self) -> &[f64] {
        &self.means
    }

    /// Pull count of every arm.
    #[must_use]
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }

    /// Sum of squared deviations from the mean of every arm (0 for arms pulled fewer than twice).
    #[must_use]
    pub fn squared_deviations(&self) -> &[f64] {
        &self.sq_dev
    }

    /// Unbiased sample variance of `arm`'s rewards, `None` if out of range or pulled fewer than twice.
    #[must_use]
    pub fn variance(&self, arm: usize) -> Option<f64> {
        let n = *self.counts.get(arm)?;
        (n >= 2).then(|| self.sq_dev[arm] / (n - 1) as f64)
    }

    /// Total number of pulls over all arms.
    #[must_use]
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq10_closed_form() {
        // Q0 = 100 is forgotten at the first pull, then the sample mean follows.
        let q1 = incremental_mean(100.0, 0, -3.0);
        assert_eq!(q1, -3.0);
        let q2 = incremental_mean(q1, 1, -1.0);
        assert_eq!(q2, -2.0);
        let q3 = incremental_mean(q2, 2, -5.0);
        assert!((q3 - (-3.0)).abs() < 1e-15);
    }

    #[test]
    fn stats_track_mean_and_variance() {
        let mut s = ArmStats::new(2, 100.0).unwrap();
        for r in [1.0, 2.0, 3.0, 6.0] {
            s.push(1, r).unwrap();
        }
        assert_eq!(s.counts(), &[0, 4]);
        assert_eq!(s.means(), &[100.0, 3.0]);
        // deviations from 3: 4 + 1 + 0 + 9 = 14; unbiased variance 14 / 3.
        assert!((s.variance(1).unwrap() - 14.0 / 3.0).abs() < 1e-12);
        assert_eq!(s.variance(0), None);
        assert_eq!(s.variance(2), None);
        assert_eq!(s.total(), 4);
    }

    #[test]
    fn bad_pulls_are_errors_and_change_nothing() {
        let mut s = ArmStats::new(3, 0.0).unwrap();
        assert_eq!(
            s.push(3, 1.0),
            Err(BanditError::ArmOutOfRange { arm: 3, n_arms: 3 })
        );
        assert!(matches!(
            s.push(0, f64::NAN),
            Err(BanditError::NonFiniteReward { arm: 0, .. })
        ));
        assert!(s.push(0, f64::NEG_INFINITY).is_err());
        assert_eq!(s, ArmStats::new(3, 0.0).unwrap());
        assert_eq!(
            ArmStats::new(0, 0.0),
            Err(BanditError::NoArms { rows: 1, cols: 0 })
        );
        assert!(ArmStats::new(2, f64::INFINITY).is_err());
    }
}
