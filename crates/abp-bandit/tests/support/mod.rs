//! Synthetic 13 x 16 bandit shaped like paper 001's (threshold x fixation point) problem, shared
//! by the integration tests, the bench and the `regret_table` example.

#![allow(dead_code, unreachable_pub)] // reason: each includer uses a different part of the harness

use abp_bandit::{ArmGrid, Learner, RiskReward, cumulative_regret};
use rand::{Rng, RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Number of decision thresholds (grid rows) in paper 001.
pub const N_THRESHOLDS: usize = 13;
/// Number of fixation points (grid columns) in paper 001.
pub const N_FIXATIONS: usize = 16;

/// Arm means `-alpha * T(d, x) - beta * e(d, x)` [P001 Eq. 9] over a threshold x fixation
/// grid, with Gaussian noise of the size a real decision would show.
///
/// With `u = d / (rows - 1)` the threshold level and `q = ((x - 7) / 8)^2` the squared distance
/// of the fixation point from the (slightly off-centre) best sensor region:
/// - mean decision time `T = 1 + 12 u^2 (1 + 0.6 q)` contacts (1 to 20; longer at high
///   thresholds and glancing fixation points, as in paper 001 Fig. 5B);
/// - mean error `e = 4 (0.15 + 0.85 q) exp(-3 u)` mm (0.03 to 4; Fig. 5A);
/// - reward noise std `sqrt((alpha * 0.5 T)^2 + beta^2 * 2 e)`: skewed decision times with
///   std about half the mean, errors in steps of 2 mm (variance about `2 e`).
///
/// The mean is smooth over the grid and unimodal in the threshold for every fixation point.
#[derive(Debug, Clone)]
pub struct Bowl {
    pub grid: ArmGrid,
    pub means: Vec<f64>,
    pub noise_std: Vec<f64>,
}

impl Bowl {
    pub fn new(risk: RiskReward) -> Self {
        Self::with_shape(risk, N_THRESHOLDS, N_FIXATIONS)
    }

    pub fn with_shape(risk: RiskReward, rows: usize, cols: usize) -> Self {
        let grid = ArmGrid::new(rows, cols).unwrap();
        let mut means = Vec::with_capacity(grid.n_arms());
        let mut noise_std = Vec::with_capacity(grid.n_arms());
        let centre = 7.0 / 15.0 * (cols as f64 - 1.0);
        let half = (cols as f64 - 1.0 - centre).max(1.0);
        for arm in 0..grid.n_arms() {
            let (d, x) = grid.cell(arm).unwrap();
            let u = d as f64 / (rows as f64 - 1.0).max(1.0);
            let q = ((x as f64 - centre) / half).powi(2);
            let t = 1.0 + 12.0 * u * u * (1.0 + 0.6 * q);
            let e = 4.0 * (0.15 + 0.85 * q) * (-3.0 * u).exp();
            means.push(risk.reward(t, e));
            noise_std.push(((risk.alpha * 0.5 * t).powi(2) + risk.beta.powi(2) * 2.0 * e).sqrt());
        }
        Self {
            grid,
            means,
            noise_std,
        }
    }

    /// A harder variant on the 13 x 16 grid: the best fixation region is narrower
    /// (half-width 4 columns) and off to one side (column 11), errors fall twice as fast with
    /// the threshold, and the far side is a flat plateau (`q` capped at 1.5).
    pub fn sharp(risk: RiskReward) -> Self {
        let mut bowl = Self::new(risk);
        let rows = bowl.grid.rows();
        for arm in 0..bowl.grid.n_arms() {
            let (d, x) = bowl.grid.cell(arm).unwrap();
            let u = d as f64 / (rows as f64 - 1.0);
            let q = ((x as f64 - 11.0) / 4.0).powi(2).min(1.5);
            let t = 1.0 + 12.0 * u * u * (1.0 + 0.6 * q);
            let e = 4.0 * (0.15 + 0.85 * q) * (-6.0 * u).exp();
            bowl.means[arm] = risk.reward(t, e);
            bowl.noise_std[arm] =
                ((risk.alpha * 0.5 * t).powi(2) + risk.beta.powi(2) * 2.0 * e).sqrt();
        }
        bowl
    }

    /// One noisy reward of `arm`.
    pub fn pull(&self, arm: usize, rng: &mut dyn Rng) -> f64 {
        self.means[arm] + self.noise_std[arm] * standard_normal(rng)
    }

    /// The best arm and its mean.
    pub fn best(&self) -> (usize, f64) {
        let mut best = 0;
        for (a, &m) in self.means.iter().enumerate() {
            if m > self.means[best] {
                best = a;
            }
        }
        (best, self.means[best])
    }
}

/// A standard normal draw (Box-Muller; the crate keeps its own private).
pub fn standard_normal(rng: &mut dyn Rng) -> f64 {
    let u1 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Result of one learning run.
#[derive(Debug, Clone)]
pub struct Run {
    pub pulls: Vec<usize>,
    pub regret: f64,
    pub final_best: usize,
}

/// Run `learner` for `n_pulls` trials on `bowl`; the learner and the environment get their own
/// rng streams derived from `seed`.
pub fn run(learner: &mut dyn Learner, bowl: &Bowl, n_pulls: usize, seed: u64) -> Run {
    let mut select_rng = Pcg64Mcg::seed_from_u64(seed.wrapping_mul(2).wrapping_add(1));
    let mut env_rng = Pcg64Mcg::seed_from_u64(seed.wrapping_mul(2).wrapping_add(2));
    let mut pulls = Vec::with_capacity(n_pulls);
    for _ in 0..n_pulls {
        let arm = learner.select(&mut select_rng);
        let reward = bowl.pull(arm, &mut env_rng);
        learner.update(arm, reward).unwrap();
        pulls.push(arm);
    }
    let regret = cumulative_regret(&bowl.means, &pulls).unwrap();
    Run {
        pulls,
        regret,
        final_best: learner.best_arm(),
    }
}
