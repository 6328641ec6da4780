//! The `Learner` trait every bandit learner implements.

use rand::Rng;

use crate::Result;

/// A multi-armed bandit learner over a fixed number of arms (paper 001 Sec. II-A: each arm is
/// a strategy `(theta_id, x_fix)`).
///
/// One learning trial is `let a = learner.select(rng); learner.update(a, reward)?;`.
/// Required methods are the four below; the rest have defaults. The trait is object-safe
/// (`Box<dyn Learner>`), and every learner is deterministic given the rng stream: the same
/// seed and the same rewards give the same pulls.
pub trait Learner {
    /// Choose the arm to pull next; always `< n_arms()`. Ties are broken with `rng`.
    fn select(&mut self, rng: &mut dyn Rng) -> usize;

    /// Record the reward of one pull of `arm`.
    ///
    /// Any finite reward is accepted; magnitudes up to about `1e150` keep every estimate finite
    /// (squared deviations must not overflow).
    ///
    /// # Errors
    /// [`BanditError::ArmOutOfRange`](crate::BanditError::ArmOutOfRange) if `arm >= n_arms()`,
    /// [`BanditError::NonFiniteReward`](crate::BanditError::NonFiniteReward) for NaN or infinite
    /// rewards; the learner is unchanged then.
    fn update(&mut self, arm: usize, reward: f64) -> Result<()>;

    /// Current estimate of every arm's mean reward (what the learner would exploit).
    fn estimates(&self) -> &[f64];

    /// Number of pulls recorded for every arm.
    fn counts(&self) -> &[u64];

    /// Number of arms.
    fn n_arms(&self) -> usize {
        self.counts().len()
    }

    /// Total pulls recorded.
    fn total_pulls(&self) -> u64 {
        self.counts().iter().sum()
    }

    /// The arm with the highest estimate (lowest index on ties; draws no randomness).
    fn best_arm(&self) -> usize {
        let est = self.estimates();
        let mut best = 0;
        for (i, &v) in est.iter().enumerate() {
            if v > est[best] {
                best = i;
            }
        }
        best
    }
}

impl<L: Learner + ?Sized> Learner for Box<L> {
    fn select(&mut self, rng: &mut dyn Rng) -> usize {
        (**self).select(rng)
    }

    fn update(&mut self, arm: usize, reward: f64) -> Result<()> {
        (**self).update(arm, reward)
    }

    fn estimates(&self) -> &[f64] {
        (**self).estimates()
    }

    fn counts(&self) -> &[u64] {
        (**self).counts()
    }

    fn n_arms(&self) -> usize {
        (**self).n_arms()
    }

    fn total_pulls(&self) -> u64 {
        (**self).total_pulls()
    }

    fn best_arm(&self) -> usize {
        (**self).best_arm()
    }
}
