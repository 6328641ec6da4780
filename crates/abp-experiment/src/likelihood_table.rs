//! Precomputed per-contact likelihood rows for the replay fast path.
//!
//! Row `t` holds `exp(log P(z_t | c_n) - max_n log P(z_t | c_n))` for every joint
//! class: the likelihood of [P000 Eq. 2] up to a per-row constant, which
//! cancels in the normalisation of [P000 Eq. 3]. Exponentiating once per recorded
//! contact instead of once per use makes each Bayes update a multiply-add. Values whose
//! `f32` rounds to zero (below `exp(-110)` of the row's max) are zero, never subnormal
//! arithmetic for a class that is out of the running anyway.

use abp_core::ContactSet;
use abp_filter::{CheckedRow, LikelihoodRows};
use abp_model::{HistogramModel, LikelihoodMatrix, ModelError, linear_likelihood_row};

use crate::{ExperimentError, Result};

/// Linear-domain likelihood rows, one per recorded contact of a split.
#[derive(Debug, Clone, PartialEq)]
pub struct LikelihoodTable {
    rows: LikelihoodRows,
}

impl LikelihoodTable {
    /// The rows of every contact of `set` under `model`, computed and exponentiated in
    /// one pass per block of contacts ([`HistogramModel::linear_likelihood_rows`]: the
    /// `f64` log-likelihood matrix is never stored).
    pub fn from_model(model: &HistogramModel, set: &ContactSet) -> Result<Self> {
        let cols = model.n_classes();
        let data = model.linear_likelihood_rows(set).map_err(|e| match e {
            ModelError::NonFiniteLikelihood { row } => ExperimentError::NonFiniteLikelihood { row },
            other => other.into(),
        })?;
        // Checked once here, so the Bayes updates of the replay trust the rows.
        Ok(Self {
            rows: LikelihoodRows::from_f32(cols, data)?,
        })
    }

    /// Exponentiates a log-likelihood matrix row by row (max-subtracted, with
    /// [`linear_likelihood_row`], the same function as [`LikelihoodTable::from_model`]),
    /// rows in parallel (rayon), straight into the single-precision table.
    pub fn from_log(matrix: &LikelihoodMatrix) -> Result<Self> {
        use rayon::prelude::*;
        let (rows, cols) = (matrix.rows(), matrix.cols());
        if cols == 0 {
            // A table without columns is a shape error (from `from_f32`).
            return Ok(Self {
                rows: LikelihoodRows::from_f32(0, Vec::new())?,
            });
        }
        let mut data = vec![0.0f32; rows * cols];
        let results: Vec<std::result::Result<f64, ModelError>> = data
            .par_chunks_mut(cols)
            .zip(matrix.as_slice().par_chunks(cols))
            .enumerate()
            .map(|(t, (out, row))| linear_likelihood_row(row, out, t))
            .collect();
        // The first failing row in table order, whatever the thread schedule.
        if let Some(Err(ModelError::NonFiniteLikelihood { row })) =
            results.into_iter().find(|r| r.is_err())
        {
            return Err(ExperimentError::NonFiniteLikelihood { row });
        }
        // Checked once here, so the Bayes updates of the replay trust the rows.
        Ok(Self {
            rows: LikelihoodRows::from_f32(cols, data)?,
        })
    }

    /// Number of rows (recorded contacts).
    pub fn rows(&self) -> usize {
        self.rows.rows()
    }

    /// Number of columns (joint classes).
    pub fn cols(&self) -> usize {
        self.rows.cols()
    }

    /// Row `t`, or `None` past the last row.
    pub fn row(&self, t: usize) -> Option<CheckedRow<'_>> {
        self.rows.row(t)
    }

    /// Asks the caches for row `t` ahead of its use (nothing past the last
    /// row): the table is larger than the last-level cache, so a replayed row
    /// comes from memory, and a row asked for one contact ahead has arrived
    /// by the time its Bayes update reads it. A hint only: no value changes
    /// ([`LikelihoodRows::prefetch_row`]).
    pub fn prefetch_row(&self, t: usize) {
        self.rows.prefetch_row(t);
    }
}
