//! The batch likelihood matrix `log P(z_t | c_n)` of a contact set [P000 Eq. 2],
//! computed as one dense matrix product with faer.

use abp_core::ContactSet;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef};

use crate::{HistogramModel, ModelError, Result};

/// Bin-count rows per block of the matrix product (bounds the scratch to
/// `BLOCK_ROWS * channels * bins` values, ~20 MB for 12 channels x 100 bins).
const BLOCK_ROWS: usize = 2048;

/// Largest scratch of bin counts (bytes): models with very many bins use fewer
/// rows per block (the default sizes keep `BLOCK_ROWS`).
const MAX_SCRATCH_BYTES: usize = 256 << 20;

/// A row-major `[rows, cols]` matrix of log-likelihoods: row `t` holds
/// `log P(z_t | c_n)` of contact `t` for every joint class `n` (class-space order,
/// location-major).
#[derive(Debug, Clone, PartialEq)]
pub struct LikelihoodMatrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl LikelihoodMatrix {
    /// Wraps row-major `data` of shape `[rows, cols]`.
    ///
    /// # Errors
    /// [`ModelError::ShapeMismatch`] when `data.len() != rows * cols`.
    pub fn new(rows: usize, cols: usize, data: Vec<f64>) -> Result<Self> {
        let expected = rows.saturating_mul(cols);
        if data.len() != expected {
            return Err(ModelError::ShapeMismatch {
                what: "likelihood matrix values",
                expected,
                found: data.len(),
            });
        }
        Ok(Self { rows, cols, data })
    }

    /// Number of rows (contacts).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns (joint classes).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row `t`: `log P(z_t | c_n)` for every joint class.
    ///
    /// # Panics
    /// If `t >= rows()`.
    pub fn row(&self, t: usize) -> &[f64] {
        &self.data[t * self.cols..(t + 1) * self.cols]
    }

    /// All values, row-major.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// Consumes the matrix, returning its row-major values.
    pub fn into_vec(self) -> Vec<f64> {
        self.data
    }
}

impl HistogramModel {
    /// Log-likelihoods of every contact of `set` for every joint class [P000 Eq. 2].
    ///
    /// Computed as `counts x table / (samples * channels)`: the per-contact bin-count matrix
    /// `[contacts, channels*bins]` times the log-probability table `[channels*bins, classes]`,
    /// one faer matrix product per block of 2048 contacts. The product runs with faer's
    /// global parallelism (`faer::get_global_parallelism()`: with this crate's `parallel`
    /// feature, rayon over all threads by default; without it, one thread; set `faer::set_global_parallelism(faer::Par::Seq)` when calling from inside
    /// an outer parallel loop). Row `t` equals [`HistogramModel::log_likelihood`] of contact
    /// `t` up to rounding.
    ///
    /// # Panics
    /// If faer's global parallelism was disabled with `faer::disable_global_parallelism()`.
    ///
    /// # Errors
    /// [`ModelError::ShapeMismatch`] when the set's samples or channels differ from the model's.
    pub fn likelihood_matrix(&self, set: &ContactSet) -> Result<LikelihoodMatrix> {
        self.check_contact_shape(set.samples(), set.channels())?;
        let n = self.n_classes();
        let (bins, channels) = (self.bins(), self.channels);
        let width = channels * bins;
        let per = self.samples * channels;
        let alpha = 1.0 / per as f64;
        let table = MatRef::from_row_major_slice(&self.log_table, width, n);
        let par = faer::get_global_parallelism();

        let block_rows = BLOCK_ROWS.min((MAX_SCRATCH_BYTES / (8 * width.max(1))).max(1));
        let mut data = vec![0.0; set.len() * n];
        let mut counts = vec![0.0; block_rows.min(set.len()) * width];
        for (block, out) in data.chunks_mut(block_rows * n).enumerate() {
            let rows = out.len() / n;
            let first = block * block_rows;
            let counts = &mut counts[..rows * width];
            let values = &set.values()[first * per..(first + rows) * per];
            for (row, contact) in counts.chunks_exact_mut(width).zip(values.chunks_exact(per)) {
                // Zeroed right before counting, so the row is cache-hot.
                row.fill(0.0);
                for sample in contact.chunks_exact(channels) {
                    for (k, &v) in sample.iter().enumerate() {
                        row[k * bins + self.binning.bin_of(k, v)] += 1.0;
                    }
                }
            }
            matmul(
                MatMut::from_row_major_slice_mut(out, rows, n),
                Accum::Replace,
                MatRef::from_row_major_slice(counts, rows, width),
                table,
                alpha,
                par,
            );
        }
        Ok(LikelihoodMatrix {
            rows: set.len(),
            cols: n,
            data,
        })
    }
}
