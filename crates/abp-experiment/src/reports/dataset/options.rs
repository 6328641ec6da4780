//! Options of the dataset report and the per-tap summary value it plots.

use std::fmt;
use std::str::FromStr;

use abp_core::ContactSet;
use abp_model::{HistogramParams, ValidHistogramParams};

use crate::{ExperimentError, Result};

/// The value that stands for one channel of one tap in the sweep figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TapSummary {
    /// The sample of largest magnitude, with its sign (pressures may go negative when
    /// the fingertip surface deforms outwards, paper 000 Sec. IV).
    #[default]
    Peak,
    /// The mean over the tap's samples.
    Mean,
}

impl TapSummary {
    /// `"peak"` or `"mean"`.
    pub fn name(self) -> &'static str {
        match self {
            TapSummary::Peak => "peak",
            TapSummary::Mean => "mean",
        }
    }

    /// The summary of every tap and channel of `set`, `[tap * channels + channel]`.
    pub(crate) fn of_set(self, set: &ContactSet) -> Vec<f64> {
        let channels = set.channels();
        let per = set.samples() * channels;
        let mut out = vec![0.0_f64; set.len() * channels];
        for (row, tap) in out
            .chunks_exact_mut(channels)
            .zip(set.values().chunks_exact(per))
        {
            match self {
                TapSummary::Peak => {
                    for sample in tap.chunks_exact(channels) {
                        for (r, &v) in row.iter_mut().zip(sample) {
                            if v.abs() > r.abs() {
                                *r = v;
                            }
                        }
                    }
                }
                TapSummary::Mean => {
                    for sample in tap.chunks_exact(channels) {
                        for (r, &v) in row.iter_mut().zip(sample) {
                            *r += v;
                        }
                    }
                    let n = set.samples() as f64;
                    row.iter_mut().for_each(|r| *r /= n);
                }
            }
        }
        out
    }
}

impl fmt::Display for TapSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TapSummary {
    type Err = ExperimentError;

    /// Parses `"peak"` or `"mean"`.
    fn from_str(text: &str) -> Result<Self> {
        match text.trim() {
            "peak" => Ok(TapSummary::Peak),
            "mean" => Ok(TapSummary::Mean),
            other => Err(ExperimentError::InvalidConfig {
                field: "summary",
                reason: format!("`{other}` is not `peak` or `mean`"),
            }),
        }
    }
}

/// Options of [`write_dataset_report`](super::write_dataset_report).
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `identity` | `0` | identity class (index into the manifest's labels) of the Fig. 3-like sweep | `< N_id` |
/// | `summary` | `Peak` | per-tap value of each channel in the sweep figures | `Peak`, `Mean` |
/// | `model` | `HistogramParams::default()` (100 bins, `epsilon = 1e-10`, per-channel range) | measurement model trained for the single-contact accuracy | see [`HistogramParams`] |
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DatasetReportOptions {
    /// Identity class of the Fig. 3-like sweep.
    pub identity: usize,
    /// Per-tap value of each channel in the sweep figures.
    pub summary: TapSummary,
    /// Histogram model parameters for the accuracy section.
    pub model: HistogramParams,
}

impl DatasetReportOptions {
    /// Checks the options against a dataset of `n_id` identities.
    pub(crate) fn check(&self, n_id: usize) -> Result<ValidHistogramParams> {
        if self.identity >= n_id {
            return Err(ExperimentError::InvalidConfig {
                field: "identity",
                reason: format!(
                    "is {} but the dataset has {n_id} identities (0 to {})",
                    self.identity,
                    n_id - 1
                ),
            });
        }
        Ok(self.model.check()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_keeps_the_sign_of_the_largest_magnitude_and_mean_averages() {
        // 2 taps x 3 samples x 2 channels.
        let values = vec![
            0.0, 1.0, //
            -3.0, 2.0, //
            1.0, 0.5, //
            4.0, -1.0, //
            5.0, -2.0, //
            0.0, 0.0,
        ];
        let set = ContactSet::new(3, 2, values, vec![abp_core::JointClass(0); 2]).unwrap();
        assert_eq!(TapSummary::Peak.of_set(&set), vec![-3.0, 2.0, 5.0, -2.0]);
        let mean = TapSummary::Mean.of_set(&set);
        let want = [-2.0 / 3.0, 3.5 / 3.0, 3.0, -1.0];
        for (m, w) in mean.iter().zip(want) {
            assert!((m - w).abs() < 1e-12, "{mean:?}");
        }
    }

    #[test]
    fn parsing_and_checks() {
        assert_eq!("peak".parse::<TapSummary>().unwrap(), TapSummary::Peak);
        assert_eq!(" mean".parse::<TapSummary>().unwrap(), TapSummary::Mean);
        let err = "max".parse::<TapSummary>().unwrap_err();
        assert!(err.to_string().contains("max"), "{err}");
        let o = DatasetReportOptions {
            identity: 3,
            ..Default::default()
        };
        assert!(o.check(4).is_ok());
        let err = o.check(3).unwrap_err();
        assert!(
            matches!(
                err,
                ExperimentError::InvalidConfig {
                    field: "identity",
                    ..
                }
            ),
            "{err}"
        );
        let o = DatasetReportOptions {
            model: HistogramParams {
                bins: 1,
                ..Default::default()
            },
            ..Default::default()
        };
        assert!(matches!(o.check(1), Err(ExperimentError::Model(_))));
    }
}
