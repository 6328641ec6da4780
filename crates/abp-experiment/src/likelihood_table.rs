//! Precomputed per-contact likelihood rows for the replay fast path.
//!
//! Row `t` holds `exp(log P(z_t | c_n) - max_n log P(z_t | c_n))` for every joint
//! class: the likelihood of [P000 Eq. 2] up to a per-row constant, which
//! cancels in the normalisation of [P000 Eq. 3]. Exponentiating once per recorded
//! contact instead of once per use makes each Bayes update a multiply-add.

use abp_filter::{CheckedRow, LikelihoodRows};
use abp_model::LikelihoodMatrix;

use crate::{ExperimentError, Result};

/// Linear-domain likelihood rows, one per recorded contact of a split.
#[derive(Debug, Clone, PartialEq)]
pub struct LikelihoodTable {
    rows: LikelihoodRows,
}

impl LikelihoodTable {
    /// Exponentiates a log-likelihood matrix row by row (max-subtracted), rows
    /// in parallel (rayon), straight into the single-precision table.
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
        data.par_chunks_mut(cols)
            .zip(matrix.as_slice().par_chunks(cols))
            .enumerate()
            .try_for_each(|(t, (out, row))| {
                let max = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                if !max.is_finite() {
                    return Err(ExperimentError::NonFiniteLikelihood { row: t });
                }
                // Entries below 1e-300 are flushed to 0: subnormal arithmetic is slow,
                // and such a class is out of the running for the rest of the episode anyway.
                for (o, &ll) in out.iter_mut().zip(row) {
                    let v = (ll - max).exp();
                    *o = if v < 1e-300 { 0.0 } else { v as f32 };
                }
                Ok(())
            })
            .map_err(|e| match e {
                // The first failing row in table order, whatever the thread schedule.
                ExperimentError::NonFiniteLikelihood { .. } => {
                    let t = (0..rows)
                        .find(|&t| {
                            !matrix
                                .row(t)
                                .iter()
                                .copied()
                                .fold(f64::NEG_INFINITY, f64::max)
                                .is_finite()
                        })
                        .unwrap_or(0);
                    ExperimentError::NonFiniteLikelihood { row: t }
                }
                other => other,
            })?;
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
}
