//! `GridGpThompson`: Thompson sampling from the joint Gaussian-process posterior over the arms of
//! an [`ArmGrid`] (the kernel of [`GridGpUcb`](crate::GridGpUcb); paper 001 Sec. IV).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::argmax::argmax_arm;
use crate::grid_prior::{GridKernel, design_mask};
use crate::normal::standard_normal_pair;
use crate::param_check::{finite, non_negative, positive};
use crate::{ArmGrid, ArmStats, Learner, Result, Valid};

/// Parameters of [`GridGpThompson`]. All values are in reward units [P001 Eq. 9] or grid
/// cells; the kernel fields mean what they mean in [`GridGpUcbParams`](crate::GridGpUcbParams).
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `prior_mean` | 0.0 | prior mean reward of every arm | finite |
/// | `offset_std` | 5.0 | prior std of an offset shared by all arms (unknown overall reward level) | finite, `>= 0` |
/// | `signal_std` | 1.0 | prior std of the smooth arm-to-arm variation | finite, `> 0` |
/// | `row_length` | 4.0 | kernel length scale along rows (e.g. threshold index), in cells | finite, `> 0` |
/// | `col_length` | 4.0 | kernel length scale along columns (e.g. fixation index), in cells | finite, `> 0` |
/// | `arm_std` | 0.1 | prior std of an independent per-arm deviation from the smooth surface (lets one arm differ from its neighbours, e.g. at a cliff) | finite, `>= 0` |
/// | `noise_std` | 1.0 | standard deviation of one reward around its arm's mean (the prior guess when `noise_weight > 0`) | finite, `> 0` |
/// | `noise_weight` | 10.0 | 0 = every reward has noise `noise_std`; `w > 0` = per-arm noise variance `(w noise_std^2 + SS_a) / (w + n_a - 1)` from the arm's own scatter (heteroscedastic rewards) | finite, `>= 0` |
/// | `sample_scale` | 0.5 | multiplier of the posterior deviation in each sample: 1 = Thompson sampling, `< 1` greedier, 0 = greedy on the posterior mean | finite, `>= 0` |
/// | `design_stride` | 2 | before sampling, pull once each arm whose row and column are multiples of this; 0 = no design, 1 = every arm | any |
///
/// The kernel and design defaults are [`GridGpUcbParams`](crate::GridGpUcbParams)'s (beta = 1
/// reward units); [`GridGpThompsonParams::scaled`] adapts them to other reward scales.
/// `sample_scale`, `noise_weight` and `arm_std` were chosen on the comparison of
/// `cargo xtask sweep rl` (paper 001's 13 x 16 arms, `alpha / beta` in {0.05, 0.2, 0.4},
/// 5,000 trials x 20 repeats, run seeds 1-7): plain Thompson sampling (`sample_scale = 1`)
/// explored too long (regret 52 % of optimistic greedy's at 0.05), `sample_scale` 0.3 locked in
/// too early; the per-arm noise and the small independent term each cut the final-window
/// shortfall at 0.05. Set `noise_weight = 0, arm_std = 0, sample_scale = 1` for plain GP
/// Thompson sampling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridGpThompsonParams {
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
    /// Prior std of the independent per-arm deviation.
    pub arm_std: f64,
    /// Reward noise standard deviation (or its prior guess).
    pub noise_std: f64,
    /// Weight, in pseudo-pulls, of `noise_std` in the per-arm noise estimate (0 = fixed noise).
    pub noise_weight: f64,
    /// Multiplier of the posterior deviation in a sample (1 = Thompson sampling).
    pub sample_scale: f64,
    /// Row/column step of the initial design (0 = none).
    pub design_stride: usize,
}

impl Default for GridGpThompsonParams {
    fn default() -> Self {
        Self {
            prior_mean: 0.0,
            offset_std: 5.0,
            signal_std: 1.0,
            row_length: 4.0,
            col_length: 4.0,
            arm_std: 0.1,
            noise_std: 1.0,
            noise_weight: 10.0,
            sample_scale: 0.5,
            design_stride: 2,
        }
    }
}

impl GridGpThompsonParams {
    /// The same parameters for rewards `factor` times larger: multiplies `prior_mean`,
    /// `offset_std`, `signal_std`, `arm_std` and `noise_std` (the fields in reward units) by `factor`.
    /// A negative or non-finite `factor` is caught by [`GridGpThompsonParams::check`].
    #[must_use]
    pub fn scaled(self, factor: f64) -> Self {
        Self {
            prior_mean: self.prior_mean * factor,
            offset_std: self.offset_std * factor,
            signal_std: self.signal_std * factor,
            arm_std: self.arm_std * factor,
            noise_std: self.noise_std * factor,
            ..self
        }
    }

    /// Check the parameters.
    ///
    /// # Errors
    /// [`BanditError::InvalidParam`](crate::BanditError::InvalidParam) naming the first field outside its range.
    pub fn check(&self) -> Result<Valid<Self>> {
        finite("prior_mean", self.prior_mean)?;
        non_negative("offset_std", self.offset_std)?;
        positive("signal_std", self.signal_std)?;
        positive("row_length", self.row_length)?;
        positive("col_length", self.col_length)?;
        non_negative("arm_std", self.arm_std)?;
        positive("noise_std", self.noise_std)?;
        non_negative("noise_weight", self.noise_weight)?;
        non_negative("sample_scale", self.sample_scale)?;
        Ok(Valid::new_checked(*self))
    }
}

/// Relative pivot below which the prior's square root treats a direction as having no variance
/// (the squared-exponential kernel on a fine grid is numerically rank-deficient).
const PIVOT_TOL: f64 = 1e-12;

/// Thompson sampling over the arms of an [`ArmGrid`] with the Gaussian-process prior of
/// [`GridGpUcb`](crate::GridGpUcb): arm means `~ N(prior_mean, K)`,
/// `K[a, b] = offset_std^2 + signal_std^2 * exp(-d2(a, b) / 2)`.
///
/// The posterior covariance is kept as a square root `S` (`Cov = S S^T`, Potter's square-root
/// form of the rank-one Kalman update, so it stays positive semi-definite over thousands of
/// pulls); `select` draws one joint sample `m + sample_scale * S z` (`z` standard normal) of
/// every arm's mean and returns the arm with the largest sampled mean (ties by the rng).
/// An arm is thus pulled with the posterior probability that it is the best: pulls concentrate
/// on the best arm as the posterior sharpens, with no horizon and no exploration schedule.
/// While arms of the initial design (every `design_stride`-th row and column) are unpulled,
/// the choice is restricted to them, as in [`GridGpUcb`](crate::GridGpUcb).
///
/// Cost: `n_arms^2` f64 of memory; `select` and `update` are `O(n_arms^2)` (one matrix-vector
/// product each, plus `n_arms` normal draws in `select`); both allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct GridGpThompson {
    grid: ArmGrid,
    noise_var: f64,
    noise_weight: f64,
    sample_scale: f64,
    /// Pull counts and each arm's own sample mean and squared deviations (for the noise).
    stats: ArmStats,
    mean: Vec<f64>,
    /// Square root of the posterior covariance, row-major `n_arms x n_arms`.
    root: Vec<f64>,
    /// Row `arm` of `root`, copied before the update.
    phi: Vec<f64>,
    /// Scratch: `root * phi` in `update`, the standard normals in `select`.
    work: Vec<f64>,
    /// The last joint sample (`-inf` for arms excluded by the design).
    sample: Vec<f64>,
    in_design: Vec<bool>,
    design_left: usize,
}

impl GridGpThompson {
    /// A learner over the arms of `grid` (flat arm indices as in [`ArmGrid::arm`]).
    ///
    /// # Errors
    /// [`BanditError::GridTooLarge`](crate::BanditError::GridTooLarge) if `n_arms^2` overflows `usize`.
    pub fn new(grid: ArmGrid, params: Valid<GridGpThompsonParams>) -> Result<Self> {
        let n = grid.n_arms();
        let cov = GridKernel {
            offset_std: params.offset_std,
            signal_std: params.signal_std,
            row_length: params.row_length,
            col_length: params.col_length,
            arm_std: params.arm_std,
        }
        .covariance(grid)?;
        let scale = params.offset_std * params.offset_std + params.signal_std * params.signal_std;
        let root = semidefinite_cholesky(&cov, n, PIVOT_TOL * scale);
        let in_design = design_mask(grid, params.design_stride);
        let design_left = in_design.iter().filter(|&&d| d).count();
        Ok(Self {
            grid,
            noise_var: params.noise_std * params.noise_std,
            noise_weight: params.noise_weight,
            sample_scale: params.sample_scale,
            stats: ArmStats::new(n, 0.0)?,
            mean: vec![params.prior_mean; n],
            root,
            phi: vec![0.0; n],
            work: vec![0.0; n],
            sample: vec![0.0; n],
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
        let n = self.stats.n_arms();
        (arm < n).then(|| {
            self.root[arm * n..(arm + 1) * n]
                .iter()
                .map(|s| s * s)
                .sum::<f64>()
                .sqrt()
        })
    }

    /// Posterior covariance of the means of arms `a` and `b`, `None` if either is out of range.
    #[must_use]
    pub fn posterior_cov(&self, a: usize, b: usize) -> Option<f64> {
        let n = self.stats.n_arms();
        (a < n && b < n).then(|| {
            let (ra, rb) = (
                &self.root[a * n..(a + 1) * n],
                &self.root[b * n..(b + 1) * n],
            );
            ra.iter().zip(rb).map(|(x, y)| x * y).sum()
        })
    }

    /// The noise variance the next reward of `arm` is given: `noise_std^2`, or with
    /// `noise_weight = w > 0` the shrunk estimate `(w noise_std^2 + SS_a) / (w + n_a - 1)`
    /// (`n_a` pulls so far, `SS_a` their squared deviations); `None` if out of range.
    #[must_use]
    pub fn noise_variance(&self, arm: usize) -> Option<f64> {
        (arm < self.stats.n_arms()).then(|| {
            if self.noise_weight > 0.0 {
                let dof = self.stats.counts()[arm].saturating_sub(1) as f64;
                (self.noise_weight * self.noise_var + self.stats.squared_deviations()[arm])
                    / (self.noise_weight + dof)
            } else {
                self.noise_var
            }
        })
    }

    /// Number of arms of the initial design not pulled yet.
    #[must_use]
    pub fn design_left(&self) -> usize {
        self.design_left
    }

    /// The joint sample drawn by the last `select` (`-inf` for arms excluded while the initial
    /// design is running).
    #[must_use]
    pub fn last_sample(&self) -> &[f64] {
        &self.sample
    }
}

/// Lower-triangular `L` (row-major `n x n`) with `L L^T = cov` for a symmetric positive
/// semi-definite `cov`; a pivot at or below `tol` zeroes its column (that direction has no
/// variance left), so the factorisation never fails.
fn semidefinite_cholesky(cov: &[f64], n: usize, tol: f64) -> Vec<f64> {
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let d = cov[j * n + j] - (0..j).map(|k| l[j * n + k] * l[j * n + k]).sum::<f64>();
        if d <= tol {
            continue;
        }
        let pivot = d.sqrt();
        l[j * n + j] = pivot;
        for i in j + 1..n {
            let dot: f64 = (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum();
            l[i * n + j] = (cov[i * n + j] - dot) / pivot;
        }
    }
    l
}

impl Learner for GridGpThompson {
    fn select(&mut self, rng: &mut dyn Rng) -> usize {
        let n = self.stats.n_arms();
        for pair in self.work.chunks_mut(2) {
            let (z0, z1) = standard_normal_pair(rng);
            pair[0] = z0;
            if let Some(second) = pair.get_mut(1) {
                *second = z1;
            }
        }
        let surveying = self.design_left > 0;
        for (a, row) in self.root.chunks_exact(n).enumerate() {
            self.sample[a] = if surveying && !(self.in_design[a] && self.stats.counts()[a] == 0) {
                f64::NEG_INFINITY
            } else {
                let dev: f64 = row.iter().zip(&self.work).map(|(s, z)| s * z).sum();
                self.mean[a] + self.sample_scale * dev
            };
        }
        argmax_arm(&self.sample, rng)
    }

    fn update(&mut self, arm: usize, reward: f64) -> Result<()> {
        self.grid.check_arm(arm)?;
        self.stats.check_pull(arm, reward)?;
        let n = self.stats.n_arms();
        let r = self.noise_variance(arm).unwrap_or(self.noise_var);
        // Rank-one Kalman update in Potter's square-root form: with phi = S^T e_arm,
        // q = |phi|^2 (prior variance of the arm) and p = q + r, the posterior root is
        // S - c (S phi) phi^T with c = 1 / (p + sqrt(r p)), and the mean moves by
        // (S phi) (reward - m_arm) / p.
        self.phi.copy_from_slice(&self.root[arm * n..(arm + 1) * n]);
        for (w, row) in self.work.iter_mut().zip(self.root.chunks_exact(n)) {
            *w = row.iter().zip(&self.phi).map(|(s, f)| s * f).sum();
        }
        let q = self.phi.iter().map(|f| f * f).sum::<f64>();
        let p = q + r;
        let gain = (reward - self.mean[arm]) / p;
        let c = 1.0 / (p + (r * p).sqrt());
        for ((m, &w), row) in self
            .mean
            .iter_mut()
            .zip(&self.work)
            .zip(self.root.chunks_exact_mut(n))
        {
            *m += w * gain;
            let f = c * w;
            for (s, &ph) in row.iter_mut().zip(&self.phi) {
                *s -= f * ph;
            }
        }
        if self.stats.counts()[arm] == 0 && self.in_design[arm] {
            self.design_left -= 1;
        }
        self.stats.push(arm, reward).map(|_| ())
    }

    fn estimates(&self) -> &[f64] {
        &self.mean
    }

    fn counts(&self) -> &[u64] {
        self.stats.counts()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BanditError, GridGpUcb, GridGpUcbParams};
    use rand::{RngExt, SeedableRng};

    fn params() -> GridGpThompsonParams {
        GridGpThompsonParams::default()
    }

    fn rng(seed: u64) -> rand_pcg::Pcg64Mcg {
        rand_pcg::Pcg64Mcg::seed_from_u64(seed)
    }

    #[test]
    fn single_arm_is_the_conjugate_normal_update() {
        // One arm: prior variance offset^2 + signal^2 + arm^2, Gaussian noise: closed form.
        let p = GridGpThompsonParams {
            prior_mean: 1.0,
            offset_std: 1.0,
            signal_std: 1.0,
            arm_std: 2.0_f64.sqrt(),
            noise_std: 2.0,
            ..params()
        };
        let mut l = GridGpThompson::new(ArmGrid::flat(1).unwrap(), p.check().unwrap()).unwrap();
        l.update(0, 5.0).unwrap();
        l.update(0, 3.0).unwrap();
        let prec = 1.0 / 4.0 + 2.0 / 4.0;
        let mean = (1.0 / 4.0 + 8.0 / 4.0) / prec;
        assert!((l.estimates()[0] - mean).abs() < 1e-12);
        assert!((l.posterior_std(0).unwrap() - prec.sqrt().recip()).abs() < 1e-12);
        assert_eq!(l.posterior_std(1), None);
        assert_eq!(l.posterior_cov(0, 1), None);
    }

    #[test]
    fn square_root_posterior_matches_the_covariance_form() {
        // Same kernel and noise as GridGpUcb, which updates the covariance itself.
        let grid = ArmGrid::new(4, 5).unwrap();
        let p = GridGpThompsonParams {
            arm_std: 0.0,
            noise_weight: 0.0,
            ..params()
        };
        let q = GridGpUcbParams {
            prior_mean: p.prior_mean,
            offset_std: p.offset_std,
            signal_std: p.signal_std,
            row_length: p.row_length,
            col_length: p.col_length,
            noise_std: p.noise_std,
            ..GridGpUcbParams::default()
        };
        let mut ts = GridGpThompson::new(grid, p.check().unwrap()).unwrap();
        let mut ucb = GridGpUcb::new(grid, q.check().unwrap()).unwrap();
        let mut r = rng(5);
        for t in 0..300 {
            let arm = (t * 7) % 20;
            let reward = -(arm as f64) / 5.0 + r.random::<f64>();
            ts.update(arm, reward).unwrap();
            ucb.update(arm, reward).unwrap();
        }
        for a in 0..20 {
            assert!((ts.estimates()[a] - ucb.estimates()[a]).abs() < 1e-9, "{a}");
            let (s, u) = (ts.posterior_std(a).unwrap(), ucb.posterior_std(a).unwrap());
            assert!((s - u).abs() < 1e-6 * u, "{a}: {s} {u}");
            assert!((ts.posterior_cov(a, a).unwrap() - s * s).abs() < 1e-12);
        }
    }

    #[test]
    fn per_arm_noise_is_the_shrunk_sample_variance() {
        let p = GridGpThompsonParams {
            noise_std: 2.0,
            noise_weight: 3.0,
            ..params()
        };
        let mut l = GridGpThompson::new(ArmGrid::flat(2).unwrap(), p.check().unwrap()).unwrap();
        assert_eq!(l.noise_variance(0), Some(4.0));
        for r in [1.0, 2.0, 6.0] {
            l.update(0, r).unwrap();
        }
        // Mean 3, SS = 4 + 1 + 9 = 14, dof 2: (3 * 4 + 14) / (3 + 2).
        assert!((l.noise_variance(0).unwrap() - 26.0 / 5.0).abs() < 1e-12);
        assert_eq!(l.noise_variance(1), Some(4.0));
        assert_eq!(l.noise_variance(2), None);
        let p = GridGpThompsonParams {
            noise_weight: 0.0,
            ..params()
        };
        let mut fixed = GridGpThompson::new(ArmGrid::flat(2).unwrap(), p.check().unwrap()).unwrap();
        fixed.update(0, 9.0).unwrap();
        fixed.update(0, -9.0).unwrap();
        assert_eq!(fixed.noise_variance(0), Some(1.0));
    }

    #[test]
    fn finds_the_top_of_a_noisy_bowl() {
        // A clear bowl over 6 x 8 arms (means 0 to -12), best (4, 2); noise std 0.5.
        let grid = ArmGrid::new(6, 8).unwrap();
        let p = GridGpThompsonParams {
            signal_std: 3.0,
            row_length: 2.0,
            col_length: 3.0,
            noise_std: 0.5,
            arm_std: 0.1,
            noise_weight: 5.0,
            ..params()
        };
        let truth = |arm: usize| {
            let (r, c) = grid.cell(arm).unwrap();
            -0.3 * (r as f64 - 4.0).powi(2) - 0.3 * (c as f64 - 2.0).powi(2)
        };
        let best = grid.arm(4, 2).unwrap();
        for seed in 0..3 {
            let mut l = GridGpThompson::new(grid, p.check().unwrap()).unwrap();
            let mut r = rng(seed);
            let mut late_best = 0;
            for t in 0..600 {
                let a = l.select(&mut r);
                assert!(a < grid.n_arms());
                let noise = 0.5 * (2.0 * r.random::<f64>() - 1.0) * 3.0_f64.sqrt();
                l.update(a, truth(a) + noise).unwrap();
                if t >= 500 && a == best {
                    late_best += 1;
                }
            }
            assert_eq!(l.best_arm(), best, "seed {seed}");
            // Pulls concentrate: most of the last 100 go to the best arm.
            assert!(late_best > 60, "seed {seed}: {late_best}");
        }
    }

    #[test]
    fn initial_design_first_then_greedy_at_zero_scale() {
        let grid = ArmGrid::new(3, 5).unwrap();
        let p = GridGpThompsonParams {
            sample_scale: 0.0,
            ..params()
        };
        let mut l = GridGpThompson::new(grid, p.check().unwrap()).unwrap();
        let mut r = rng(3);
        assert_eq!(l.design_left(), 6); // rows {0, 2} x cols {0, 2, 4}
        let mut first = Vec::new();
        for _ in 0..6 {
            let a = l.select(&mut r);
            first.push(grid.cell(a).unwrap());
            let reward = if a == grid.arm(2, 4).unwrap() {
                0.0
            } else {
                -1.0
            };
            l.update(a, reward).unwrap();
        }
        first.sort_unstable();
        assert_eq!(first, vec![(0, 0), (0, 2), (0, 4), (2, 0), (2, 2), (2, 4)]);
        assert_eq!(l.design_left(), 0);
        // Scale 0: the sample is the posterior mean, so the choice is its argmax.
        let a = l.select(&mut r);
        assert_eq!(l.last_sample(), l.estimates());
        assert_eq!(a, l.best_arm());
    }

    #[test]
    fn scaled_rewards_give_the_same_pulls() {
        // Rewards x 4 with parameters x 4: identical samples up to the factor (a power of two
        // keeps the arithmetic exactly scaled, ties included).
        let grid = ArmGrid::new(4, 5).unwrap();
        let base = GridGpThompsonParams {
            arm_std: 0.25,
            noise_weight: 2.0,
            ..params()
        };
        let mut a = GridGpThompson::new(grid, base.check().unwrap()).unwrap();
        let mut b = GridGpThompson::new(grid, base.scaled(4.0).check().unwrap()).unwrap();
        let (mut ra, mut rb) = (rng(8), rng(8));
        for t in 0..80 {
            let (x, y) = (a.select(&mut ra), b.select(&mut rb));
            assert_eq!(x, y, "pull {t}");
            let r = -(((x * 7 + t) % 11) as f64) / 4.0;
            a.update(x, r).unwrap();
            b.update(y, 4.0 * r).unwrap();
        }
        assert!(params().scaled(f64::NAN).check().is_err());
    }

    #[test]
    fn bad_params_and_pulls() {
        for (name, p) in [
            (
                "prior_mean",
                GridGpThompsonParams {
                    prior_mean: f64::NAN,
                    ..params()
                },
            ),
            (
                "signal_std",
                GridGpThompsonParams {
                    signal_std: 0.0,
                    ..params()
                },
            ),
            (
                "col_length",
                GridGpThompsonParams {
                    col_length: -1.0,
                    ..params()
                },
            ),
            (
                "arm_std",
                GridGpThompsonParams {
                    arm_std: -0.1,
                    ..params()
                },
            ),
            (
                "noise_std",
                GridGpThompsonParams {
                    noise_std: 0.0,
                    ..params()
                },
            ),
            (
                "noise_weight",
                GridGpThompsonParams {
                    noise_weight: f64::INFINITY,
                    ..params()
                },
            ),
            (
                "sample_scale",
                GridGpThompsonParams {
                    sample_scale: -1.0,
                    ..params()
                },
            ),
        ] {
            assert!(
                matches!(p.check(), Err(BanditError::InvalidParam { name: n, .. }) if n == name),
                "{name}"
            );
        }
        let grid = ArmGrid::new(2, 2).unwrap();
        let mut l = GridGpThompson::new(grid, params().check().unwrap()).unwrap();
        l.update(1, -0.5).unwrap();
        let before = l.clone();
        assert_eq!(
            l.update(4, 0.0),
            Err(BanditError::ArmOutOfRange { arm: 4, n_arms: 4 })
        );
        assert!(matches!(
            l.update(0, f64::NEG_INFINITY),
            Err(BanditError::NonFiniteReward { arm: 0, .. })
        ));
        assert_eq!(l, before);
    }
}
