//! Equal-width bin edges per channel and the value -> bin map `b_k(j)` of [P000 Eq. 2].
//!
//! Channel `k` covers `[lower_k, upper_k]` with `bins` equal-width bins; bin `b` is
//! `[lower_k + b*w, lower_k + (b+1)*w)` with `w = (upper_k - lower_k) / bins`, the last bin
//! also holding `upper_k`. Values outside the range fall into the edge bins (`0` below,
//! `bins - 1` above). A degenerate range (`upper_k == lower_k`, or a width that is not
//! representable) maps every value to bin `0`: the channel then carries no information.

use crate::BinRange;

/// Per-channel bin ranges and the precomputed `bins / width` scale.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Binning {
    bins: usize,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// `bins / (upper - lower)`, or `0` for a degenerate range.
    scale: Vec<f64>,
}

impl Binning {
    /// Bins over the given per-channel ranges (`lower[k] <= upper[k]`, all finite).
    pub(crate) fn new(bins: usize, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        debug_assert_eq!(lower.len(), upper.len());
        let scale = lower
            .iter()
            .zip(&upper)
            .map(|(&lo, &hi)| {
                let s = bins as f64 / (hi - lo);
                if s.is_finite() && s > 0.0 { s } else { 0.0 }
            })
            .collect();
        Self {
            bins,
            lower,
            upper,
            scale,
        }
    }

    /// Edges from the training values (`[n, samples, channels]`, finite, non-empty).
    pub(crate) fn from_values(
        bins: usize,
        channels: usize,
        values: &[f64],
        range: BinRange,
    ) -> Self {
        let mut lower = vec![f64::INFINITY; channels];
        let mut upper = vec![f64::NEG_INFINITY; channels];
        for row in values.chunks_exact(channels) {
            for ((lo, hi), &v) in lower.iter_mut().zip(upper.iter_mut()).zip(row) {
                *lo = lo.min(v);
                *hi = hi.max(v);
            }
        }
        if range == BinRange::Global {
            let lo = lower.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = upper.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            lower.fill(lo);
            upper.fill(hi);
        }
        Self::new(bins, lower, upper)
    }

    /// Number of bins per channel.
    pub(crate) fn bins(&self) -> usize {
        self.bins
    }

    /// Lower range edges, one per channel.
    pub(crate) fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper range edges, one per channel.
    pub(crate) fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Bin `b_k` of `value` in channel `channel`, clamped into `0..bins`.
    #[inline]
    pub(crate) fn bin_of(&self, channel: usize, value: f64) -> usize {
        // `as usize` saturates: negatives and NaN (from `inf * 0`) give 0.
        let b = ((value - self.lower[channel]) * self.scale[channel]) as usize;
        b.min(self.bins - 1)
    }

    /// The `bins + 1` edges of channel `channel`.
    pub(crate) fn edges(&self, channel: usize) -> Vec<f64> {
        let (lo, hi) = (self.lower[channel], self.upper[channel]);
        let w = (hi - lo) / self.bins as f64;
        (0..=self.bins)
            .map(|b| {
                if b == self.bins {
                    hi
                } else {
                    lo + b as f64 * w
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_map_to_equal_width_bins_and_clamp() {
        let b = Binning::new(4, vec![0.0], vec![4.0]);
        assert_eq!(b.bin_of(0, 0.0), 0);
        assert_eq!(b.bin_of(0, 0.99), 0);
        assert_eq!(b.bin_of(0, 1.0), 1);
        assert_eq!(b.bin_of(0, 3.5), 3);
        assert_eq!(b.bin_of(0, 4.0), 3);
        assert_eq!(b.bin_of(0, -7.0), 0);
        assert_eq!(b.bin_of(0, 1e300), 3);
        assert_eq!(b.edges(0), vec![0.0, 1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn degenerate_range_maps_everything_to_bin_zero() {
        let b = Binning::new(5, vec![2.0, -1e308], vec![2.0, 1e308]);
        for v in [-1.0, 2.0, 3.0, 1e308] {
            assert_eq!(b.bin_of(0, v), 0);
            assert_eq!(b.bin_of(1, v), 0);
        }
    }

    #[test]
    fn ranges_come_from_training_values() {
        // two samples of three channels
        let values = [0.0, 5.0, -1.0, 2.0, 3.0, -1.0];
        let per = Binning::from_values(2, 3, &values, BinRange::PerChannel);
        assert_eq!(per.lower(), &[0.0, 3.0, -1.0]);
        assert_eq!(per.upper(), &[2.0, 5.0, -1.0]);
        let global = Binning::from_values(2, 3, &values, BinRange::Global);
        assert_eq!(global.lower(), &[-1.0; 3]);
        assert_eq!(global.upper(), &[5.0; 3]);
    }
}
