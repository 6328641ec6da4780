//! Histogram parameters (`N_bins`, the regulariser `epsilon`, the bin range) and their check.

use serde::{Deserialize, Serialize};

use crate::{ModelError, Result};

/// Default number of bins per channel, `N_bins = 100` (paper 000, Sec. III).
pub const DEFAULT_BINS: usize = 100;

/// Default regulariser added to every bin count, `h(b, k) + epsilon` (paper 000, Sec. III:
/// "a small constant (epsilon << 1)").
///
/// `1e-10` keeps an empty bin at about `1e-10 / h_total` of the class mass: with the 500
/// training samples per class and channel of the SOLID data set (10 taps x 50 samples),
/// an empty bin costs `log(2e-13) ~ -29` against `log(1/500) ~ -6.2` for a bin seen once.
/// [P000 Eq. 2] averages over `N_samples x N_channels` values, so this penalty sets how fast a
/// belief sharpens: on the simulated SOLID data `1e-3` decides about half as fast as
/// `1e-10`, and the SOLID sweep of `abp-experiment` uses `1e-16` (`log ~ -43`), the value
/// its simulated data set was calibrated with (figures in `docs/simulators.md`).
pub const DEFAULT_EPSILON: f64 = 1e-10;

/// Largest `bins` accepted (a table of `classes x channels x bins` entries must fit in memory).
pub const MAX_BINS: usize = 1_000_000;

/// `epsilon` must be below this: a larger regulariser swamps every count (and
/// `bins * epsilon` would overflow to infinity, giving NaN likelihoods).
pub const MAX_EPSILON: f64 = 1e6;

/// The most memory a trained model's tables may take (8 GiB).
pub const MAX_MODEL_BYTES: u128 = 8 << 30;

/// How the bin edges of each channel are chosen from the training split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum BinRange {
    /// Each channel `k` is binned over its own `[min, max]` in the training split.
    #[default]
    PerChannel,
    /// Every channel is binned over one `[min, max]` taken over all channels.
    Global,
}

/// Parameters of the histogram measurement model [P000 Eqs. 1-2].
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `bins` | `100` | equal-width bins per channel, `N_bins` | `2..=1_000_000`, and the model table `classes x channels x bins x 12` bytes at most 8 GiB |
/// | `epsilon` | `1e-10` | regulariser added to every bin count, `h(b, k) + epsilon` | a normal float in `[2.2e-308, 1e6)` (paper: `<< 1`) |
/// | `range` | `PerChannel` | bin edges: each channel's own training `[min, max]`, or one `Global` range | `PerChannel`, `Global` |
///
/// In RON every field may be omitted (its default is used); unknown fields are errors:
/// `(bins: 50, epsilon: 1e-4, range: Global)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HistogramParams {
    /// Number of equal-width bins per channel, `N_bins`.
    pub bins: usize,
    /// Regulariser added to every bin count before normalising.
    pub epsilon: f64,
    /// How bin edges are chosen.
    pub range: BinRange,
}

impl Default for HistogramParams {
    fn default() -> Self {
        Self {
            bins: DEFAULT_BINS,
            epsilon: DEFAULT_EPSILON,
            range: BinRange::PerChannel,
        }
    }
}

impl HistogramParams {
    /// Checks the parameters, returning the validated form training takes.
    pub fn check(&self) -> Result<ValidHistogramParams> {
        if !(2..=MAX_BINS).contains(&self.bins) {
            return Err(ModelError::InvalidParam {
                name: "bins",
                reason: format!("must be in 2..={MAX_BINS}, got {}", self.bins),
            });
        }
        // Subnormal values underflow every likelihood of an empty bin to zero
        // (a degenerate belief); values from 1e6 up drown the counts and overflow.
        if !(self.epsilon.is_finite()
            && self.epsilon >= f64::MIN_POSITIVE
            && self.epsilon < MAX_EPSILON)
        {
            return Err(ModelError::InvalidParam {
                name: "epsilon",
                reason: format!(
                    "must be a normal float in [{:e}, {MAX_EPSILON:e}), got {:e}",
                    f64::MIN_POSITIVE,
                    self.epsilon
                ),
            });
        }
        Ok(ValidHistogramParams(*self))
    }
}

/// Checked [`HistogramParams`]: `2 <= bins <= MAX_BINS`, `epsilon` normal and below `MAX_EPSILON`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ValidHistogramParams(HistogramParams);

impl ValidHistogramParams {
    /// Number of bins per channel.
    pub fn bins(&self) -> usize {
        self.0.bins
    }

    /// Regulariser added to every bin count.
    pub fn epsilon(&self) -> f64 {
        self.0.epsilon
    }

    /// How bin edges are chosen.
    pub fn range(&self) -> BinRange {
        self.0.range
    }

    /// The plain parameters.
    pub fn params(&self) -> &HistogramParams {
        &self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        let p = HistogramParams::default().check().unwrap();
        assert_eq!(p.bins(), 100);
        assert_eq!(p.epsilon(), 1e-10);
        assert_eq!(p.range(), BinRange::PerChannel);
        assert_eq!(p, ValidHistogramParams::default());
    }

    #[test]
    fn bad_values_are_rejected_with_the_name() {
        for bins in [0, 1, MAX_BINS + 1, usize::MAX, 4_611_686_018_427_387_904] {
            let err = HistogramParams {
                bins,
                ..Default::default()
            }
            .check()
            .unwrap_err();
            assert!(
                matches!(err, ModelError::InvalidParam { name: "bins", .. }),
                "{err}"
            );
        }
        for epsilon in [0.0, -1e-3, f64::NAN, f64::INFINITY, 1e308, 1e6, 1e-320] {
            let err = HistogramParams {
                epsilon,
                ..Default::default()
            }
            .check()
            .unwrap_err();
            assert!(
                matches!(
                    err,
                    ModelError::InvalidParam {
                        name: "epsilon",
                        ..
                    }
                ),
                "{err}"
            );
        }
        assert!(
            HistogramParams {
                bins: 2,
                epsilon: 5.0,
                range: BinRange::Global
            }
            .check()
            .is_ok()
        );
    }

    #[test]
    fn ron_defaults_and_unknown_fields() {
        let p: HistogramParams = ron::from_str("(bins: 50, range: Global)").unwrap();
        assert_eq!(
            p,
            HistogramParams {
                bins: 50,
                epsilon: DEFAULT_EPSILON,
                range: BinRange::Global
            }
        );
        assert!(ron::from_str::<HistogramParams>("(bins: 50, eps: 1.0)").is_err());
        let back: HistogramParams = ron::from_str(&ron::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
    }
}
