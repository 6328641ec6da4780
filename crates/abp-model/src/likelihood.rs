//! Single-contact log-likelihoods `log P(z | c_n)` for every joint class [P000 Eq. 2].

use abp_core::ContactRef;

use crate::kernel::{AccumulateRows, ROW_BATCH, dispatch, for_each_occupied};
use crate::{HistogramModel, ModelError, Result};

impl HistogramModel {
    /// Writes `log P(z | c_n)` of contact `contact` for every joint class into `out`
    /// (class-space order, `out.len() == n_classes()`), without allocating.
    ///
    /// [P000 Eq. 2]: the mean over samples `j` and channels `k` of
    /// `log P(b_k(j) | c_n, k)`, where `b_k(j)` is the bin of `s_k(j)`. Samples are first
    /// counted per `(channel, bin)`; each occupied bin then adds its contiguous row of class
    /// values, weighted by its count (SIMD, four rows per pass over `out`). The result is
    /// bit-identical to row `t` of [`HistogramModel::likelihood_matrix`].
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
        let inv = 1.0 / (self.samples * self.channels) as f64;
        let mut rows = [0usize; ROW_BATCH];
        let mut weights = [0.0f64; ROW_BATCH];
        let mut len = 0;
        let table = &self.log_table[..];
        let flush = |rows: &[usize], weights: &[f64], out: &mut [f64]| {
            dispatch(AccumulateRows {
                table,
                rows,
                weights,
                out,
            });
        };
        for_each_occupied(
            &self.binning,
            self.channels,
            inv,
            contact.values(),
            |row, w| {
                rows[len] = row;
                weights[len] = w;
                len += 1;
                if len == ROW_BATCH {
                    flush(&rows, &weights, out);
                    len = 0;
                }
            },
        );
        flush(&rows[..len], &weights[..len], out);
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
