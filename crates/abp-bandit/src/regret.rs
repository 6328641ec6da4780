//! Cumulative (pseudo-)regret of a pull sequence against known arm means.

use crate::{BanditError, Result};

/// Cumulative pseudo-regret `sum_t (mu* - mu_{a_t})` of the pulls `pulls` given the true mean
/// reward `means[a]` of every arm (`mu*` their maximum): the reward lost while not exploiting
/// (paper 001 Sec. IV).
///
/// # Errors
/// [`BanditError::NoArms`] if `means` is empty, [`BanditError::NonFiniteMean`] for a NaN or
/// infinite mean, [`BanditError::ArmOutOfRange`] for a pull `>= means.len()`.
pub fn cumulative_regret(means: &[f64], pulls: &[usize]) -> Result<f64> {
    let best = best_mean(means)?;
    pulls.iter().try_fold(0.0, |acc, &arm| {
        let mu = means.get(arm).ok_or(BanditError::ArmOutOfRange {
            arm,
            n_arms: means.len(),
        })?;
        Ok(acc + (best - mu))
    })
}

/// The largest of `means`, after checking they are non-empty and finite.
///
/// # Errors
/// As [`cumulative_regret`].
pub fn best_mean(means: &[f64]) -> Result<f64> {
    if means.is_empty() {
        return Err(BanditError::NoArms { rows: 1, cols: 0 });
    }
    let mut best = f64::NEG_INFINITY;
    for (arm, &mean) in means.iter().enumerate() {
        if !mean.is_finite() {
            return Err(BanditError::NonFiniteMean { arm, mean });
        }
        best = best.max(mean);
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form() {
        let means = [-1.0, -3.0, -1.5];
        assert_eq!(cumulative_regret(&means, &[0, 1, 2, 2]).unwrap(), 3.0);
        assert_eq!(cumulative_regret(&means, &[]).unwrap(), 0.0);
        assert_eq!(best_mean(&means).unwrap(), -1.0);
    }

    #[test]
    fn errors() {
        assert_eq!(
            cumulative_regret(&[], &[]),
            Err(BanditError::NoArms { rows: 1, cols: 0 })
        );
        assert_eq!(
            cumulative_regret(&[0.0, 1.0], &[0, 2]),
            Err(BanditError::ArmOutOfRange { arm: 2, n_arms: 2 })
        );
        assert!(matches!(
            cumulative_regret(&[0.0, f64::NAN], &[0]),
            Err(BanditError::NonFiniteMean { arm: 1, .. })
        ));
    }
}
