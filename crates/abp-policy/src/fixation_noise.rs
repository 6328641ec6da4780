//! The 'fixation point with noise' strategy (paper 000, Sec. III end and Sec. V-C).

use abp_core::{ClassMove, LocationGrid, MAX_AXES};
use abp_filter::Belief;
use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::{FixationParams, FixationPoint, Policy, PolicyError, Result, ValidFixation};

/// Parameters of [`FixationWithNoise`]; [`FixationNoiseParams::check`] validates
/// them against a grid.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `target` | — (required) | fixation point `x_fix`, physical units per axis (paper 000 Sec. V-B: `[10.0, 1.0]` mm) | inside the grid on every axis |
/// | `theta_loc` | `0.0` | location belief threshold of [P000 Eq. 8] (paper 000 Sec. V-C uses only `0`) | `[0, 1]` |
/// | `sigma` | — (required) | standard deviation of the relocation noise, **class units** per axis (paper 000 Sec. V-C: `1..=4`) | finite, `>= 0` |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixationNoiseParams {
    /// Fixation point in the axis units, one value per location axis.
    pub target: Vec<f64>,
    /// Location belief threshold `theta_loc` of [P000 Eq. 8].
    #[serde(default)]
    pub theta_loc: f64,
    /// Noise standard deviation per axis, in classes of that axis.
    pub sigma: Vec<f64>,
}

impl FixationNoiseParams {
    /// Parameters for fixation point `target` (physical units), threshold
    /// `theta_loc` and per-axis noise `sigma` (class units).
    pub fn new(target: impl Into<Vec<f64>>, theta_loc: f64, sigma: impl Into<Vec<f64>>) -> Self {
        Self {
            target: target.into(),
            theta_loc,
            sigma: sigma.into(),
        }
    }

    /// Checks the parameters against `grid` (as [`FixationParams::check`], plus
    /// one finite `sigma >= 0` per axis).
    pub fn check(&self, grid: &LocationGrid) -> Result<ValidFixationNoise> {
        let fixation = FixationParams::new(self.target.clone(), self.theta_loc).check(grid)?;
        if self.sigma.len() != grid.n_axes() {
            return Err(PolicyError::AxisCount {
                what: "sigma",
                expected: grid.n_axes(),
                found: self.sigma.len(),
            });
        }
        let mut sigma = [0.0; MAX_AXES];
        for (a, (axis, &s)) in grid.axes().iter().zip(&self.sigma).enumerate() {
            if !(s.is_finite() && s >= 0.0) {
                return Err(PolicyError::InvalidSigma {
                    axis: axis.name.clone(),
                    value: s,
                });
            }
            sigma[a] = s;
        }
        Ok(ValidFixationNoise { fixation, sigma })
    }
}

/// Checked [`FixationNoiseParams`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidFixationNoise {
    fixation: ValidFixation,
    sigma: [f64; MAX_AXES],
}

impl ValidFixationNoise {
    /// The checked fixation point and threshold.
    pub fn fixation(&self) -> &ValidFixation {
        &self.fixation
    }

    /// Noise standard deviation per axis, in classes.
    pub fn sigma(&self) -> &[f64] {
        &self.sigma[..self.fixation.axis_classes().len()]
    }
}

/// Fixation point with relocation noise (paper 000, Sec. III end, Sec. V-C).
///
/// Like [`FixationPoint`] (same [P000 Eq. 8] gate), but each move targets a
/// perturbed fixation class: per axis `t = x_fix + N(0, sigma)` in class units,
/// rounded to the nearest class (halves away from zero) and then **clamped
/// into the grid** (`0 ..= classes - 1`), so `x_loc + Δ` always stays in the
/// grid; the move is `Δ = t - x_loc`. The noise is drawn from the passed `rng`
/// (one standard normal per axis with `sigma > 0`, in axis order, only when the
/// move fires), so a seeded rng gives reproducible moves; `sigma = 0` on
/// every axis gives exactly the noise-free moves. `decide` does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct FixationWithNoise {
    fixation: FixationPoint,
    /// `Some(N(0, sigma))` for axes with `sigma > 0`.
    noise: [Option<Normal<f64>>; MAX_AXES],
    sigma: [f64; MAX_AXES],
}

impl FixationWithNoise {
    /// Checks `params` against `grid` and builds the policy.
    pub fn new(grid: &LocationGrid, params: &FixationNoiseParams) -> Result<Self> {
        Ok(Self::from_valid(params.check(grid)?))
    }

    /// Builds the policy from checked parameters.
    pub fn from_valid(valid: ValidFixationNoise) -> Self {
        let noise = valid.sigma.map(|s| {
            (s > 0.0).then(|| Normal::new(0.0, s).expect("sigma was checked finite and >= 0"))
        });
        Self {
            fixation: FixationPoint::from_valid(valid.fixation),
            noise,
            sigma: valid.sigma,
        }
    }

    /// The checked fixation point and threshold.
    pub fn fixation(&self) -> &ValidFixation {
        self.fixation.params()
    }

    /// Noise standard deviation per axis, in classes.
    pub fn sigma(&self) -> &[f64] {
        &self.sigma[..self.fixation().axis_classes().len()]
    }
}

impl Policy for FixationWithNoise {
    fn name(&self) -> &str {
        "fixation_noise"
    }

    fn decide(&mut self, belief: &Belief, rng: &mut dyn Rng) -> Result<ClassMove> {
        let params = self.fixation.params();
        let n_axes = params.axis_classes().len();
        let Some(map) = self.fixation.fired_map(belief)? else {
            return Ok(ClassMove::zero(n_axes));
        };
        let params = self.fixation.params();
        let mut target = [0usize; MAX_AXES];
        for a in 0..n_axes {
            let fix = params.target_classes()[a];
            target[a] = match &self.noise[a] {
                None => fix,
                Some(normal) => {
                    let t = (fix as f64 + normal.sample(rng)).round();
                    let top = params.axis_classes()[a] - 1;
                    // NaN-free: the sample is finite. `as` saturates at 0 for negatives.
                    (t.max(0.0) as usize).min(top)
                }
            };
        }
        Ok(self.fixation.move_to(belief, map, &target[..n_axes]))
    }
}

#[cfg(test)]
mod tests {
    use abp_core::LocationAxis;

    use super::*;

    #[test]
    fn bad_sigma_is_rejected_with_the_axis() {
        let grid = LocationGrid::new(vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 20).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 10).unwrap(),
        ])
        .unwrap();
        let err = FixationNoiseParams::new([10.0, 1.0], 0.0, [1.0, -1.0])
            .check(&grid)
            .unwrap_err();
        assert!(
            matches!(&err, PolicyError::InvalidSigma { axis, .. } if axis == "y"),
            "{err}"
        );
        assert!(matches!(
            FixationNoiseParams::new([10.0, 1.0], 0.0, [f64::NAN, 1.0]).check(&grid),
            Err(PolicyError::InvalidSigma { .. })
        ));
        assert!(matches!(
            FixationNoiseParams::new([10.0, 1.0], 0.0, [1.0]).check(&grid),
            Err(PolicyError::AxisCount { what: "sigma", .. })
        ));
        let v = FixationNoiseParams::new([10.0, 1.0], 0.0, [2.0, 0.0])
            .check(&grid)
            .unwrap();
        assert_eq!(v.sigma(), &[2.0, 0.0]);
        assert_eq!(v.fixation().target_classes(), &[10, 2]);
        let p: FixationNoiseParams =
            ron::from_str("(target: [10.0, 1.0], sigma: [1.0, 1.0])").unwrap();
        assert_eq!(p, FixationNoiseParams::new([10.0, 1.0], 0.0, [1.0, 1.0]));
    }
}
