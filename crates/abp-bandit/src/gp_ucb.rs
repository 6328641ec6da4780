//! `GridGpUcb`: a Gaussian-process UCB learner that pools rewards between neighbouring arms of an
//! [`ArmGrid`] (paper 001 Sec. IV: rewards are close for neighbouring thresholds and fixation points).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::argmax::argmax_arm;
use crate::grid_prior::{GridKernel, design_mask};
use crate::param_check::{finite, non_negative, positive};
use crate::{ArmGrid, BanditError, Learner, Result, Valid};

/// Parameters of [`GridGpUcb`]. All values are in reward units [P001 Eq. 9] or grid cells.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `prior_mean` | 0.0 | prior mean reward of every arm | finite |
/// | `offset_std` | 5.0 | prior std of an offset shared by all arms (unknown overall reward level) | finite, `>= 0` |
/// | `signal_std` | 1.0 | prior std of the smooth arm-to-arm variation | finite, `> 0` |
/// | `row_length` | 4.0 | kernel length scale along rows (e.g. threshold index), in cells | finite, `> 0` |
/// | `col_length` | 4.0 | kernel length scale along columns (e.g. fixation index), in cells | finite, `> 0` |
/// | `noise_std` | 1.0 | standard deviation of one reward around its arm's mean | finite, `> 0` |
/// | `exploration` | 0.6 | multiplier `c` of the confidence width `c * sqrt(2 ln(1 + t)) * sd_a` | finite, `>= 0` |
/// | `design_stride` | 2 | before UCB, pull once each arm whose row and column are multiples of this (a coarse space-filling design); 0 = no design, 1 = every arm | any |
///
/// The defaults were chosen on synthetic 13 x 16 threshold x fixation bowls shaped like paper
/// 001's problem (`alpha / beta` from 0.05 to 0.4: means within 1.5-8 reward units of each
/// other, per-decision noise std 0.8-3; see the crate README). A length scale `l` means arms
/// `l` cells apart have correlated means (correlation `exp(-1/2)` of the smooth part); shorter
/// scales pool less and explore more, `l -> 0` is independent arms. Raise `exploration`
/// towards 1 when the reward surface may be rougher than the length scales say.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridGpUcbParams {
    /// Prior mean reward of every arm.
    pub prior_mean: f64,
    /// Prior std of the common offset (constant kernel term).
    pub offset_std: f64,
    /// Prior std of the smooth variation (squared-exponential kernel amplitude).
    pub signal_std: f64,
    /// Length scale along grid rows, in cells.
    pub row_length: f64,
    /// Length scale along grid columns, in cells.
    pub col_length: f64,
    /// Reward noise standard deviation.
    pub noise_std: f64,
    /// Exploration multiplier `c`.
    pub exploration: f64,
    /// Row/column step of the initial design (0 = none).
    pub design_stride: usize,
}

impl Default for GridGpUcbParams {
    fn default() -> Self {
        Self {
            prior_mean: 0.0,
            offset_std: 5.0,
            signal_std: 1.0,
            row_length: 4.0,
            col_length: 4.0,
            noise_std: 1.0,
            exploration: 0.6,
            design_stride: 2,
        }
    }
}

impl GridGpUcbParams {
    /// The same parameters for rewards `factor` times larger: multiplies `prior_mean`,
    /// `offset_std`, `signal_std` and `noise_std` (the fields in reward units) by `factor`.
    ///
    /// Use it when `alpha` and `beta` of [P001 Eq. 9] are both scaled: the defaults are for
    /// `beta = 1`, so `GridGpUcbParams::default().scaled(beta)` keeps the learner's behaviour.
    /// A negative or non-finite `factor` is caught by [`GridGpUcbParams::check`].
    #[must_use]
    pub fn scaled(self, factor: f64) -> Self {
        Self {
            prior_mean: self.prior_mean * factor,
            offset_std: self.offset_std * factor,
            signal_std: self.signal_std * factor,
            noise_std: self.noise_std * factor,
            ..self
        }
    }

    /// Check the parameters.
    ///
    /// # Errors
    /// [`BanditError::InvalidParam`] naming the first field outside its range.
    pub fn check(&self) -> Result<Valid<Self>> {
        finite("prior_mean", self.prior_mean)?;
        non_negative("offset_std", self.offset_std)?;
        positive("signal_std", self.signal_std)?;
        positive("row_length", self.row_length)?;
        positive("col_length", self.col_length)?;
        positive("noise_std", self.noise_std)?;
        non_negative("exploration", self.exploration)?;
        Ok(Valid::new_checked(*self))
    }
}

/// Gaussian-process UCB over the arms of an [`ArmGrid`]: the vector of arm means gets the
/// Gaussian prior `N(prior_mean, K)` with
/// `K[a, b] = offset_std^2 + signal_std^2 * exp(-d2(a, b) / 2)` and `d2` the squared grid
/// distance with rows scaled by `row_length` and columns by `col_length`
/// ([`ArmGrid::scaled_sq_distance`]). Each reward updates the exact joint posterior (a rank-one
/// Kalman update), so one pull informs every nearby arm; `select` returns the arm maximising
/// `m_a + c * sqrt(2 ln(1 + t)) * sd_a` (posterior mean and std, `t` total pulls; ties by the rng).
/// While arms of the initial design (every `design_stride`-th row and column) are unpulled,
/// the choice is restricted to them: a cheap coarse survey of the grid that keeps an early
/// unlucky extrapolation from hiding a whole region.
///
/// This exploits what paper 001 Sec. IV notes: rewards of neighbouring thresholds and
/// fixation points are close, so the whole grid need not be tried arm by arm as
/// [`OptimisticGreedy`](crate::OptimisticGreedy) does. The posterior of a pulled arm converges
/// to its sample mean, so a mis-set length scale costs extra exploration, not consistency.
///
/// Cost: `n_arms^2` f64 of memory (346 kB at 208 arms); `update` is `O(n_arms^2)`, `select`
/// `O(n_arms)`; both allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct GridGpUcb {
    grid: ArmGrid,
    noise_var: f64,
    exploration: f64,
    counts: Vec<u64>,
    mean: Vec<f64>,
    /// Posterior covariance, row-major `n_arms x n_arms`.
    cov: Vec<f64>,
    /// One covariance column, copied before the rank-one update.
    column: Vec<f64>,
    index: Vec<f64>,
    /// Whether each arm belongs to the initial design.
    in_design: Vec<bool>,
    /// Design arms not pulled yet.
    design_left: usize,
}

impl GridGpUcb {
    /// A learner over the arms of `grid` (flat arm indices as in [`ArmGrid::arm`]).
    ///
    /// # Errors
    /// [`BanditError::GridTooLarge`] if `n_arms^2` overflows `usize`.
    pub fn new(grid: ArmGrid, params: Valid<GridGpUcbParams>) -> Result<Self> {
        let n = grid.n_arms();
        let cov = GridKernel {
            offset_std: params.offset_std,
            signal_std: params.signal_std,
            row_length: params.row_length,
            col_length: params.col_length,
            arm_std: 0.0,
        }
        .covariance(grid)?;
        let in_design = design_mask(grid, params.design_stride);
        let design_left = in_design.iter().filter(|&&d| d).count();
        Ok(Self {
            grid,
            noise_var: params.noise_std * params.noise_std,
            exploration: params.exploration,
            counts: vec![0; n],
            mean: vec![params.prior_mean; n],
            cov,
            column: vec![0.0; n],
            index: vec![0.0; n],
            in_design,
            design_left,
        })
    }

    /// The grid of arms.
    #[must_use]
    pub fn grid(&self) -> ArmGrid {
        self.grid
    }

    /// Posterior standard deviation of `arm`'s mean reward, `None` if out of range.
    #[must_use]
    pub fn posterior_std(&self, arm: usize) -> Option<f64> {
        let n = self.counts.len();
        (arm < n).then(|| self.cov[arm * n + arm].max(0.0).sqrt())
    }

    /// Number of arms of the initial design not pulled yet.
    #[must_use]
    pub fn design_left(&self) -> usize {
        self.design_left
    }

    /// The upper confidence bounds computed by the last `select` (`-inf` for arms excluded
    /// while the initial design is running).
    #[must_use]
    pub fn indices(&self) -> &[f64] {
        &self.index
    }
}

impl Learner for GridGpUcb {
    fn select(&mut self, rng: &mut dyn Rng) -> usize {
        let n = self.counts.len();
        let t: u64 = self.counts.iter().sum();
        let width = self.exploration * (2.0 * (t as f64).ln_1p()).sqrt();
        let surveying = self.design_left > 0;
        for a in 0..n {
            self.index[a] = if surveying && !(self.in_design[a] && self.counts[a] == 0) {
                f64::NEG_INFINITY
            } else {
                self.mean[a] + width * self.cov[a * n + a].max(0.0).sqrt()
            };
        }
        argmax_arm(&self.index, rng)
    }

    fn update(&mut self, arm: usize, reward: f64) -> Result<()> {
        self.grid.check_arm(arm)?;
        if !reward.is_finite() {
            return Err(BanditError::NonFiniteReward { arm, reward });
        }
        let n = self.counts.len();
        self.column
            .copy_from_slice(&self.cov[arm * n..(arm + 1) * n]);
        let denom = self.noise_var + self.column[arm].max(0.0);
        let gain = (reward - self.mean[arm]) / denom;
        for (m, &s) in self.mean.iter_mut().zip(&self.column) {
            *m += s * gain;
        }
        for (row, &si) in self.cov.chunks_exact_mut(n).zip(&self.column) {
            let f = si / denom;
            for (c, &sj) in row.iter_mut().zip(&self.column) {
                *c -= f * sj;
            }
        }
        if self.counts[arm] == 0 && self.in_design[arm] {
            self.design_left -= 1;
        }
        self.counts[arm] += 1;
        Ok(())
    }

    fn estimates(&self) -> &[f64] {
        &self.mean
    }

    fn counts(&self) -> &[u64] {
        &self.counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn params() -> GridGpUcbParams {
        GridGpUcbParams::default()
    }

    #[test]
    fn single_arm_is_the_conjugate_normal_update() {
        // One arm: prior variance offset^2 + signal^2, Gaussian noise: closed form.
        let p = GridGpUcbParams {
            prior_mean: 1.0,
            offset_std: 1.0,
            signal_std: 1.0,
            noise_std: 2.0,
            ..params()
        };
        let mut l = GridGpUcb::new(ArmGrid::flat(1).unwrap(), p.check().unwrap()).unwrap();
        l.update(0, 5.0).unwrap();
        l.update(0, 3.0).unwrap();
        let prec = 1.0 / 2.0 + 2.0 / 4.0;
        let mean = (1.0 / 2.0 + 8.0 / 4.0) / prec;
        assert!((l.estimates()[0] - mean).abs() < 1e-12);
        assert!((l.posterior_std(0).unwrap() - prec.sqrt().recip()).abs() < 1e-12);
        assert_eq!(l.posterior_std(1), None);
    }

    #[test]
    fn a_pull_informs_neighbours_more_than_far_arms() {
        let grid = ArmGrid::new(5, 5).unwrap();
        let mut l = GridGpUcb::new(grid, params().check().unwrap()).unwrap();
        let centre = grid.arm(2, 2).unwrap();
        l.update(centre, -4.0).unwrap();
        let near = l.estimates()[grid.arm(2, 3).unwrap()];
        let far = l.estimates()[grid.arm(0, 0).unwrap()];
        let c = l.estimates()[centre];
        assert!(c < near && near < far && far < 0.0, "{c} {near} {far}");
        let sd_near = l.posterior_std(grid.arm(3, 2).unwrap()).unwrap();
        let sd_far = l.posterior_std(grid.arm(4, 4).unwrap()).unwrap();
        assert!(sd_near < sd_far);
        // Symmetric neighbours stay equal.
        assert_eq!(
            l.estimates()[grid.arm(1, 2).unwrap()],
            l.estimates()[grid.arm(3, 2).unwrap()]
        );
    }

    #[test]
    fn finds_the_top_of_a_smooth_ridge() {
        // Means span 0 to -6 over 6 rows: scale the prior to match (see the params docs).
        let grid = ArmGrid::new(6, 8).unwrap();
        let p = GridGpUcbParams {
            signal_std: 3.0,
            row_length: 2.0,
            col_length: 3.0,
            noise_std: 0.5,
            ..params()
        };
        let mut l = GridGpUcb::new(grid, p.check().unwrap()).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let truth = |arm: usize| {
            let (r, c) = grid.cell(arm).unwrap();
            -0.3 * (r as f64 - 4.0).powi(2) - 0.1 * (c as f64 - 2.0).powi(2)
        };
        for _ in 0..300 {
            let a = l.select(&mut rng);
            l.update(a, truth(a)).unwrap();
        }
        assert_eq!(l.best_arm(), grid.arm(4, 2).unwrap());
    }

    #[test]
    fn initial_design_comes_first() {
        let grid = ArmGrid::new(3, 5).unwrap();
        let mut l = GridGpUcb::new(grid, params().check().unwrap()).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        assert_eq!(l.design_left(), 6); // rows {0, 2} x cols {0, 2, 4}
        let mut first = Vec::new();
        for _ in 0..6 {
            let a = l.select(&mut rng);
            first.push(grid.cell(a).unwrap());
            l.update(a, -1.0).unwrap();
        }
        first.sort_unstable();
        assert_eq!(first, vec![(0, 0), (0, 2), (0, 4), (2, 0), (2, 2), (2, 4)]);
        assert_eq!(l.design_left(), 0);
        l.select(&mut rng);
        assert!(l.indices().iter().all(|v| v.is_finite()));

        let none = GridGpUcbParams {
            design_stride: 0,
            ..params()
        };
        assert_eq!(
            GridGpUcb::new(grid, none.check().unwrap())
                .unwrap()
                .design_left(),
            0
        );
    }

    #[test]
    fn scaled_rewards_give_the_same_pulls() {
        // Rewards x 4 with parameters x 4: identical choices (UCB is scale-equivariant; a power
        // of two keeps the floating-point arithmetic exactly scaled, ties included).
        let grid = ArmGrid::new(4, 5).unwrap();
        let base = params();
        let mut a = GridGpUcb::new(grid, base.check().unwrap()).unwrap();
        let mut b = GridGpUcb::new(grid, base.scaled(4.0).check().unwrap()).unwrap();
        let (mut ra, mut rb) = (
            rand_pcg::Pcg64Mcg::seed_from_u64(8),
            rand_pcg::Pcg64Mcg::seed_from_u64(8),
        );
        for t in 0..60 {
            let (x, y) = (a.select(&mut ra), b.select(&mut rb));
            assert_eq!(x, y, "pull {t}");
            let r = -(((x * 7 + t) % 11) as f64) / 4.0;
            a.update(x, r).unwrap();
            b.update(y, 4.0 * r).unwrap();
        }
        assert!(params().scaled(-1.0).check().is_err());
    }

    #[test]
    fn bad_params_and_pulls() {
        for (name, p) in [
            (
                "offset_std",
                GridGpUcbParams {
                    offset_std: -1.0,
                    ..params()
                },
            ),
            (
                "row_length",
                GridGpUcbParams {
                    row_length: 0.0,
                    ..params()
                },
            ),
            (
                "noise_std",
                GridGpUcbParams {
                    noise_std: f64::NAN,
                    ..params()
                },
            ),
            (
                "exploration",
                GridGpUcbParams {
                    exploration: f64::INFINITY,
                    ..params()
                },
            ),
        ] {
            assert!(
                matches!(p.check(), Err(BanditError::InvalidParam { name: n, .. }) if n == name),
                "{name}"
            );
        }
        let mut l = GridGpUcb::new(ArmGrid::new(2, 2).unwrap(), params().check().unwrap()).unwrap();
        let before = l.clone();
        assert_eq!(
            l.update(4, 0.0),
            Err(BanditError::ArmOutOfRange { arm: 4, n_arms: 4 })
        );
        assert!(l.update(0, f64::NAN).is_err());
        assert_eq!(l, before);
    }
}
