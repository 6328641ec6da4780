//! The batch likelihood matrix `log P(z_t | c_n)` of a contact set [P000 Eq. 2], and
//! its linear-domain form, computed block of contacts by block of contacts with the
//! sparse SIMD kernel of `kernel.rs` (blocks in parallel with the `parallel` feature).

use abp_core::ContactSet;

use crate::kernel::{BlockRows, SparseBlock, dispatch};
use crate::linear::linear_likelihood_row;
use crate::{HistogramModel, ModelError, Result};

/// Contacts per block: the block's class-block sums (`32 x 64` f64 = 16 KB with
/// AVX-512) stay in L1 and its rows (`32 x 1,000` f64 = 256 KB at SOLID size) in L2 for
/// the step that consumes them (16-128 measured within 10 % of each other).
const BLOCK_CONTACTS: usize = 32;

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
        // Checked first: in release arithmetic a huge `t` would wrap round to a real row.
        assert!(
            t < self.rows,
            "row {t} of a {}-row likelihood matrix",
            self.rows
        );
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
    /// Row `t` is bit-identical to [`HistogramModel::log_likelihood`] of contact `t`:
    /// both add the table rows of the contact's occupied `(channel, bin)` pairs in the
    /// same order (the sparse form of `counts [contacts, channels*bins] x table
    /// [channels*bins, classes] / (samples * channels)`). With the `parallel` feature the
    /// blocks of contacts run on rayon's pool; the values do not depend on the thread count.
    ///
    /// # Errors
    /// [`ModelError::ShapeMismatch`] when the set's samples or channels differ from the model's.
    pub fn likelihood_matrix(&self, set: &ContactSet) -> Result<LikelihoodMatrix> {
        let n = self.n_classes();
        let mut data = vec![0.0; set.len() * n];
        self.batch_rows(set, &mut data, |_, rows, out| {
            out.copy_from_slice(rows);
            Ok(())
        })?;
        Ok(LikelihoodMatrix {
            rows: set.len(),
            cols: n,
            data,
        })
    }

    /// Linear-domain likelihood rows of every contact of `set`, row-major `[contacts,
    /// classes]` `f32`: `exp(log P(z_t | c_n) - max_n log P(z_t | c_n))` [P000 Eq. 2] up to
    /// the per-row constant, each row exponentiated by
    /// [`linear_likelihood_row`](crate::linear_likelihood_row) right after the kernel
    /// computed it (cache-hot; the `f64` matrix is never stored).
    ///
    /// # Errors
    /// [`ModelError::ShapeMismatch`] when the set's shape differs from the model's;
    /// [`ModelError::NonFiniteLikelihood`] for the first row (in row order) without a
    /// finite maximum.
    pub fn linear_likelihood_rows(&self, set: &ContactSet) -> Result<Vec<f32>> {
        let n = self.n_classes();
        let mut data = vec![0.0f32; set.len() * n];
        if n == 0 {
            return Ok(data);
        }
        self.batch_rows(set, &mut data, |first, rows, out| {
            for (i, (row, out)) in rows
                .chunks_exact(n)
                .zip(out.chunks_exact_mut(n))
                .enumerate()
            {
                linear_likelihood_row(row, out, first + i)?;
            }
            Ok(())
        })?;
        Ok(data)
    }

    /// Computes the log-likelihood rows block by block and hands each block's rows
    /// (`[contacts, classes]` f64) with its first row index to `emit`, together with the
    /// matching chunk of `out` (`classes` values per contact). The first error in row
    /// order is returned, whatever the thread schedule.
    fn batch_rows<T: Send>(
        &self,
        set: &ContactSet,
        out: &mut [T],
        emit: impl Fn(usize, &[f64], &mut [T]) -> Result<()> + Sync,
    ) -> Result<()> {
        self.check_contact_shape(set.samples(), set.channels())?;
        let n = self.n_classes();
        debug_assert_eq!(out.len(), set.len() * n);
        if n == 0 || set.is_empty() {
            return Ok(());
        }
        let per = (self.samples * self.channels).max(1);
        let run = |(index, (out, values)): (usize, (&mut [T], &[f64])),
                   scratch: &mut (SparseBlock, Vec<f64>)| {
            let (block, rows) = scratch;
            block.fill(&self.binning, self.channels, per, values);
            rows.resize(block.len() * n, 0.0);
            dispatch(BlockRows {
                table: &self.log_table,
                block: &mut *block,
                out: rows,
            });
            emit(index * BLOCK_CONTACTS, rows, out)
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            let results: Vec<Result<()>> = out
                .par_chunks_mut(BLOCK_CONTACTS * n)
                .zip(set.values().par_chunks(BLOCK_CONTACTS * per))
                .enumerate()
                .map_init(Default::default, |scratch, item| run(item, scratch))
                .collect();
            results.into_iter().collect()
        }
        #[cfg(not(feature = "parallel"))]
        {
            let mut scratch = Default::default();
            out.chunks_mut(BLOCK_CONTACTS * n)
                .zip(set.values().chunks(BLOCK_CONTACTS * per))
                .enumerate()
                .try_for_each(|item| run(item, &mut scratch))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::LikelihoodMatrix;

    #[test]
    fn rows_are_rows_and_the_last_row_is_the_last() {
        let m = LikelihoodMatrix::new(2, 2, vec![0.0, -1.0, -2.0, -3.0]).unwrap();
        assert_eq!(m.row(1), &[-2.0, -3.0]);
    }

    /// 2^63 * 2 wraps to 0 in release arithmetic: without the check this would be row 0.
    #[test]
    #[should_panic(expected = "row 9223372036854775808 of a 2-row likelihood matrix")]
    fn a_row_index_whose_offset_overflows_is_past_the_end() {
        let m = LikelihoodMatrix::new(2, 2, vec![0.0; 4]).unwrap();
        let _ = m.row(usize::MAX / 2 + 1);
    }
}
