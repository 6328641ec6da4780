//! Single-contact log-likelihoods `log P(z | c_n)` for every joint class [P000 Eq. 2].

use abp_core::ContactRef;

use crate::{HistogramModel, ModelError, Result};

/// Bins counted per pass over a channel's samples (stack buffer, no allocation).
const BIN_CHUNK: usize = 128;

impl HistogramModel {
    /// Writes `log P(z | c_n)` of contact `contact` for every joint class into `out`
    /// (class-space order, `out.len() == n_classes()`), without allocating.
    ///
    /// [P000 Eq. 2]: the mean over samples `j` and channels `k` of
    /// `log P(b_k(j) | c_n, k)`, where `b_k(j)` is the bin of `s_k(j)`. Samples are first
    /// counted per `(channel, bin)`; each occupied bin then adds its contiguous row of class
    /// values, weighted by its count.
    ///
    /// # Errors
    /// [`ModelError::ShapeMismatch`] when the contact's samples or channels, or `out.len()`,
    /// differ from the model's.
    pub fn log_likelihood_into(&self, contact: ContactRef<'_>, out: &mut [f64]) -> Result<()> {
        self.check_contact_shape(contact.samples(), contact.channels())?;
        let n = self.n_classes();
        if out.len() != n {
            return Err(ModelError::ShapeMismatch {
                what: "output length",
                expected: n,
                found: out.len(),
            });
        }
        out.fill(0.0);
        let (bins, channels) = (self.bins(), self.channels);
        let inv = 1.0 / (self.samples * channels) as f64;
        let values = contact.values();
        let mut counts = [0u32; BIN_CHUNK];
        for k in 0..channels {
            for start in (0..bins).step_by(BIN_CHUNK) {
                let width = BIN_CHUNK.min(bins - start);
                let counts = &mut counts[..width];
                counts.fill(0);
                for v in values.iter().skip(k).step_by(channels) {
                    let b = self.binning.bin_of(k, *v).wrapping_sub(start);
                    if b < width {
                        counts[b] += 1;
                    }
                }
                for (i, &c) in counts.iter().enumerate() {
                    if c > 0 {
                        let w = f64::from(c) * inv;
                        let row_start = (k * bins + start + i) * n;
                        let row = &self.log_table[row_start..row_start + n];
                        for (o, &r) in out.iter_mut().zip(row) {
                            *o += w * r;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// `log P(z | c_n)` of contact `contact` for every joint class [P000 Eq. 2];
    /// see [`HistogramModel::log_likelihood_into`].
    ///
    /// # Errors
    /// [`ModelError::ShapeMismatch`] when the contact's shape differs from the model's.
    pub fn log_likelihood(&self, contact: ContactRef<'_>) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.n_classes()];
        self.log_likelihood_into(contact, &mut out)?;
        Ok(out)
    }

    /// Checks a contact (or set) shape against the model's.
    pub(crate) fn check_contact_shape(&self, samples: usize, channels: usize) -> Result<()> {
        if samples != self.samples {
            return Err(ModelError::ShapeMismatch {
                what: "contact samples",
                expected: self.samples,
                found: samples,
            });
        }
        if channels != self.channels {
            return Err(ModelError::ShapeMismatch {
                what: "contact channels",
                expected: self.channels,
                found: channels,
            });
        }
        Ok(())
    }
}
