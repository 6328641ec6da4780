//! The trained histogram model: class space, bin edges and the log-probability table
//! `log P(b | c_n, k)` of [P000 Eq. 1], plus its read accessors.

use abp_core::{ClassSpace, JointClass};

use crate::ValidHistogramParams;
use crate::aligned::LineAligned;
use crate::binning::Binning;

/// A trained histogram measurement model [P000 Eqs. 1-2].
///
/// The log-probability table is stored `[channel][bin][class]`: the row of all `N` joint
/// classes for one `(channel, bin)` is contiguous, so a contact's log-likelihood is a
/// weighted sum of rows and the batch likelihood matrix is one dense matrix product
/// `counts [taps, channels*bins] x table [channels*bins, classes]`.
#[derive(Debug, Clone, PartialEq)]
pub struct HistogramModel {
    pub(crate) space: ClassSpace,
    pub(crate) params: ValidHistogramParams,
    pub(crate) samples: usize,
    pub(crate) channels: usize,
    pub(crate) binning: Binning,
    /// `log_table[(k * bins + b) * n_classes + n] = log P(b | c_n, k)`, from a cache
    /// line on (the kernels load 64-byte segments of its rows).
    pub(crate) log_table: LineAligned,
}

impl HistogramModel {
    /// The joint class space; class order of every likelihood vector and matrix.
    pub fn space(&self) -> &ClassSpace {
        &self.space
    }

    /// Number of joint classes `N`.
    pub fn n_classes(&self) -> usize {
        self.space.len()
    }

    /// The parameters the model was trained with.
    pub fn params(&self) -> &ValidHistogramParams {
        &self.params
    }

    /// Number of bins per channel, `N_bins`.
    pub fn bins(&self) -> usize {
        self.binning.bins()
    }

    /// Time samples per contact, `N_samples`.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Sensor channels per contact, `N_channels`.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// `log P(b | c_n, k)` for joint class `class`, channel `channel`, bin `bin`.
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn log_prob(&self, class: JointClass, channel: usize, bin: usize) -> f64 {
        self.log_prob_row(channel, bin)[class.0]
    }

    /// `log P(bin | c_n, channel)` for every joint class `n` (class-space order).
    ///
    /// # Panics
    /// If `channel >= channels()` or `bin >= bins()`.
    pub fn log_prob_row(&self, channel: usize, bin: usize) -> &[f64] {
        assert!(
            channel < self.channels && bin < self.bins(),
            "index out of range"
        );
        let n = self.n_classes();
        let start = (channel * self.bins() + bin) * n;
        &self.log_table[start..start + n]
    }

    /// The whole table as a row-major `[channels * bins, classes]` matrix
    /// (row `k * bins + b`, column `n`).
    pub fn log_table(&self) -> &[f64] {
        &self.log_table
    }

    /// Bin `b_k` of `value` in channel `channel`; values outside the channel's range fall
    /// into the edge bins, and a degenerate range (`upper == lower`) maps every value to bin 0.
    ///
    /// # Panics
    /// If `channel >= channels()`.
    pub fn bin_of(&self, channel: usize, value: f64) -> usize {
        self.binning.bin_of(channel, value)
    }

    /// The `[lower, upper]` bin range of channel `channel`.
    ///
    /// # Panics
    /// If `channel >= channels()`.
    pub fn channel_range(&self, channel: usize) -> (f64, f64) {
        (self.binning.lower()[channel], self.binning.upper()[channel])
    }

    /// The `bins + 1` equal-width bin edges of channel `channel`, from lower to upper.
    ///
    /// # Panics
    /// If `channel >= channels()`.
    pub fn bin_edges(&self, channel: usize) -> Vec<f64> {
        self.binning.edges(channel)
    }
}
