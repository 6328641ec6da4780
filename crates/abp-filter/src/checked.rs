//! Likelihood rows checked once, for engines that reuse them many times.
//!
//! A Monte Carlo engine replays the same recorded contacts thousands of times;
//! checking every entry of a row at every update costs as much as the update
//! itself. [`LikelihoodRows`] checks all rows when it is built ("parse, don't
//! validate"), and [`Belief::update_checked`] then trusts them. Rows are stored
//! in `f32`: a replayed row is read from memory at every contact, and halving
//! its size speeds the update up (likelihoods are estimates; single precision,
//! with its ~1e-7 relative rounding, is far below their own uncertainty).

use abp_core::ClassMove;

use crate::{Belief, FilterError, Result, kernel};

/// A table of linear-domain likelihood rows (`rows x cols`, row-major, `f32`),
/// every entry finite and non-negative, checked at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct LikelihoodRows {
    cols: usize,
    data: Vec<f32>,
}

/// One row of a [`LikelihoodRows`] table: known to be finite and non-negative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckedRow<'a>(&'a [f32]);

impl CheckedRow<'_> {
    /// The entries.
    pub fn values(&self) -> &[f32] {
        self.0
    }
}

impl LikelihoodRows {
    /// Checks and wraps `data` (`data.len() / cols` rows of `cols` entries),
    /// rounding each entry to `f32` (entries below `f32::MIN_POSITIVE` become 0).
    ///
    /// Errors: `cols == 0` or a length that is not a multiple of `cols`
    /// ([`FilterError::ShapeMismatch`]); a NaN, infinite, negative or
    /// `f32`-overflowing entry ([`FilterError::InvalidLikelihood`], `index` within its row).
    pub fn new(cols: usize, data: Vec<f64>) -> Result<Self> {
        if cols == 0 || !data.len().is_multiple_of(cols) {
            return Err(FilterError::ShapeMismatch {
                what: "likelihood table",
                expected: cols.max(1) * (data.len() / cols.max(1)),
                found: data.len(),
            });
        }
        if let Some(pos) = data
            .iter()
            .position(|v| !(v.is_finite() && *v >= 0.0 && *v <= f64::from(f32::MAX)))
        {
            return Err(FilterError::InvalidLikelihood {
                index: pos % cols,
                value: data[pos],
            });
        }
        let data = data
            .iter()
            .map(|&v| {
                let f = v as f32;
                if f < f32::MIN_POSITIVE { 0.0 } else { f }
            })
            .collect();
        Ok(Self { cols, data })
    }

    /// Checks and wraps single-precision `data` (`data.len() / cols` rows of
    /// `cols` entries) without a double-precision copy; entries below
    /// `f32::MIN_POSITIVE` become 0, as in [`LikelihoodRows::new`].
    ///
    /// Errors: as [`LikelihoodRows::new`] (a NaN, infinite or negative entry is
    /// [`FilterError::InvalidLikelihood`]).
    pub fn from_f32(cols: usize, data: Vec<f32>) -> Result<Self> {
        if cols == 0 || !data.len().is_multiple_of(cols) {
            return Err(FilterError::ShapeMismatch {
                what: "likelihood table",
                expected: cols.max(1) * (data.len() / cols.max(1)),
                found: data.len(),
            });
        }
        // One read-only pass (blocks without an early exit, so it vectorises) accepts a
        // table that needs nothing done: every entry `+0` or a finite normal positive
        // value, as the replay's likelihood kernel writes them.
        // On the bits: positive floats order as their bits do, and negative, infinite and
        // NaN entries all lie above `f32::MAX`'s.
        let (low, high) = (f32::MIN_POSITIVE.to_bits(), f32::MAX.to_bits());
        let clean = data.chunks(4096).all(|block| {
            block.iter().fold(true, |ok, &v| {
                let bits = v.to_bits();
                ok & ((bits == 0) | (bits.wrapping_sub(low) <= high - low))
            })
        });
        if clean {
            return Ok(Self { cols, data });
        }
        Self::check_and_flush(cols, data)
    }

    /// The general path of [`LikelihoodRows::from_f32`] (shape already
    /// checked): the first bad entry is the error; then entries below
    /// `f32::MIN_POSITIVE` become 0.
    fn check_and_flush(cols: usize, mut data: Vec<f32>) -> Result<Self> {
        if let Some(pos) = data.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(FilterError::InvalidLikelihood {
                index: pos % cols,
                value: f64::from(data[pos]),
            });
        }
        for v in &mut data {
            if *v < f32::MIN_POSITIVE {
                *v = 0.0;
            }
        }
        Ok(Self { cols, data })
    }

    /// Asks the caches for row `t` ahead of its use (nothing past the last
    /// row). A replay table larger than the last-level cache serves each row
    /// from memory; a row asked for one contact ahead (the replay knows the
    /// next recorded contact before the current update) is on its way while
    /// the current contact is computed. A hint only: no value changes.
    pub fn prefetch_row(&self, t: usize) {
        if let Some(row) = self.row(t) {
            crate::prefetch::prefetch_lines(row.0);
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.len() / self.cols
    }

    /// Entries per row (joint classes).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row `t`, or `None` past the last row (any `t`: an index so large that
    /// its offset overflows is past the last row too, not a wrapped-around one).
    pub fn row(&self, t: usize) -> Option<CheckedRow<'_>> {
        let start = t.checked_mul(self.cols)?;
        self.data
            .get(start..start.checked_add(self.cols)?)
            .map(CheckedRow)
    }
}

impl Belief {
    /// [`Belief::update_lik`] with a row checked when its table was built: the
    /// same belief and return value, without re-checking every entry.
    ///
    /// Errors (belief unchanged): a row of the wrong length, or a normaliser that
    /// is zero or underflows ([`FilterError::DegenerateBelief`]).
    pub fn update_checked(&mut self, row: CheckedRow<'_>) -> Result<f64> {
        self.check_row("likelihood row", row.0.len())?;
        self.weigh_checked_row(row)
    }

    /// [`Belief::update_checked`] on a row of the belief's length.
    fn weigh_checked_row(&mut self, row: CheckedRow<'_>) -> Result<f64> {
        let total = kernel::weigh_linear_f32(&self.probs, row.0, &mut self.scratch);
        self.commit_scratch(total, true)?;
        Ok(total.ln())
    }

    /// [`Belief::shift`] by the executed move `mv` [P000 Eq. 10] and then
    /// [`Belief::update_checked`] with `row` [P000 Eqs. 3-4], in the passes of
    /// the update alone (the shift is one translated copy into the update's
    /// buffer, weighed there in place, and its renormalisation is left to the
    /// update's): the belief and return value
    /// of the two calls up to rounding (the normalisers are summed in another
    /// order, so the last bits differ).
    ///
    /// Errors (belief unchanged, the shift not applied either): a row of the
    /// wrong length, a move with the wrong number of axes
    /// ([`FilterError::MoveAxes`]), or a normaliser of the update that is zero
    /// or underflows ([`FilterError::DegenerateBelief`]).
    pub fn update_checked_after_shift(
        &mut self,
        mv: &ClassMove,
        row: CheckedRow<'_>,
    ) -> Result<f64> {
        self.check_row("likelihood row", row.0.len())?;
        self.check_move(mv)?;
        if mv.is_zero() {
            return self.weigh_checked_row(row);
        }
        let total = self.weigh_shifted(
            mv,
            row.0,
            crate::prefetch::prefetch_lines,
            kernel::weigh_linear_f32_in_place,
        )?;
        Ok(total.ln())
    }
}

#[cfg(test)]
mod tests {
    use abp_core::ClassSpace;
    use proptest::prelude::*;

    use super::*;

    fn space() -> ClassSpace {
        abp_testkit::grid_space(&[4], &["a", "b", "c"])
    }

    #[test]
    fn prefetching_changes_nothing_and_ignores_rows_past_the_end() {
        let table = LikelihoodRows::new(3, vec![0.5, 1.0, 0.25, 2.0, 0.0, 1.0]).unwrap();
        let before = table.clone();
        for t in [0, 1, 2, 99, usize::MAX / 2 + 1, usize::MAX] {
            table.prefetch_row(t);
        }
        assert_eq!(table, before);
        // Offsets that overflow are past the end, not wrapped round to row 0
        // (2^63 * 2 wraps to 0 in release arithmetic).
        let two = LikelihoodRows::new(2, vec![1.0; 4]).unwrap();
        assert!(two.row(usize::MAX / 2 + 1).is_none());
        assert!(two.row(usize::MAX).is_none());
        assert!(two.row(1).is_some() && two.row(2).is_none());
        let empty = LikelihoodRows::new(3, vec![]).unwrap();
        empty.prefetch_row(0);
        assert_eq!(empty.rows(), 0);
    }

    #[test]
    fn bad_tables_are_rejected() {
        assert!(matches!(
            LikelihoodRows::new(0, vec![]),
            Err(FilterError::ShapeMismatch { .. })
        ));
        assert!(matches!(
            LikelihoodRows::new(3, vec![1.0; 4]),
            Err(FilterError::ShapeMismatch { .. })
        ));
        let err = LikelihoodRows::new(2, vec![1.0, 0.5, 0.2, f64::NAN]).unwrap_err();
        assert!(
            matches!(err, FilterError::InvalidLikelihood { index: 1, .. }),
            "{err}"
        );
        assert!(LikelihoodRows::new(2, vec![1.0, -0.5]).is_err());
        let t = LikelihoodRows::new(2, vec![1.0, 0.5, 0.2, 0.0]).unwrap();
        assert_eq!(t.rows(), 2);
        assert!(t.row(2).is_none());
    }

    #[test]
    fn wrong_length_and_degenerate_rows_leave_the_belief_unchanged() {
        let mut b = Belief::uniform(&space());
        let short = LikelihoodRows::new(3, vec![1.0; 3]).unwrap();
        assert!(b.update_checked(short.row(0).unwrap()).is_err());
        let zero = LikelihoodRows::new(12, vec![0.0; 12]).unwrap();
        assert!(matches!(
            b.update_checked(zero.row(0).unwrap()),
            Err(FilterError::DegenerateBelief { .. })
        ));
        assert_eq!(b, Belief::uniform(&space()));
    }

    #[test]
    fn single_precision_tables_match_and_reject_bad_entries() {
        let wide = vec![1.0, 0.5, 1e-39, 0.0, 3.0, 2.0];
        let narrow: Vec<f32> = wide.iter().map(|&v| v as f32).collect();
        assert_eq!(
            LikelihoodRows::from_f32(3, narrow).unwrap(),
            LikelihoodRows::new(3, wide).unwrap()
        );
        assert!(matches!(
            LikelihoodRows::from_f32(2, vec![1.0, 0.5, f32::NAN, 1.0]),
            Err(FilterError::InvalidLikelihood { index: 0, .. })
        ));
        assert!(LikelihoodRows::from_f32(2, vec![1.0, -0.5]).is_err());
        assert!(LikelihoodRows::from_f32(2, vec![1.0; 3]).is_err());
    }

    #[test]
    fn single_precision_zeros_are_positive_and_late_bad_entries_are_found() {
        let t = LikelihoodRows::from_f32(2, vec![-0.0, 1.0]).unwrap();
        assert_eq!(t.row(0).unwrap().values()[0].to_bits(), 0);
        let mut data = vec![0.5f32; 3 * 5000];
        data[3 * 4999 + 2] = f32::INFINITY;
        assert!(matches!(
            LikelihoodRows::from_f32(3, data),
            Err(FilterError::InvalidLikelihood { index: 2, .. })
        ));
    }

    fn special() -> impl Strategy<Value = f32> {
        prop_oneof![
            4 => 0.0f32..2.0,
            1 => Just(0.0f32),
            1 => Just(-0.0f32),
            1 => Just(1e-39f32),
            1 => Just(f32::MIN_POSITIVE),
            1 => Just(f32::MAX),
            1 => Just(f32::NAN),
            1 => Just(f32::INFINITY),
            1 => Just(-1.0f32),
        ]
    }

    proptest! {
        /// The fast path changes nothing: the same table (bit for bit) or the same error
        /// as checking and flushing in two passes, for tables with any special value in
        /// any block.
        #[test]
        fn single_precision_check_equals_two_passes(
            len in 1usize..3,
            fill in 0.0f32..2.0,
            specials in prop::collection::vec((0usize..9000, special()), 0..4),
        ) {
            let mut data = vec![fill; 4500 * len];
            for (pos, v) in specials {
                if pos < data.len() {
                    data[pos] = v;
                }
            }
            let bits = |r: &Result<LikelihoodRows>| match r {
                Ok(t) => Ok(t.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>()),
                Err(e) => Err(e.to_string()),
            };
            prop_assert_eq!(
                bits(&LikelihoodRows::from_f32(3, data.clone())),
                bits(&LikelihoodRows::check_and_flush(3, data))
            );
        }

        #[test]
        fn checked_update_equals_the_checking_update(rows in prop::collection::vec(prop::collection::vec(0.0f64..1.0, 12), 1..6)) {
            let flat: Vec<f64> = rows.iter().flatten().map(|v| v + 1e-3).collect();
            let table = LikelihoodRows::new(12, flat).unwrap();
            let (mut a, mut b) = (Belief::uniform(&space()), Belief::uniform(&space()));
            for t in 0..table.rows() {
                let row = table.row(t).unwrap();
                let la = a.update_checked(row).unwrap();
                let wide: Vec<f64> = row.values().iter().map(|&v| f64::from(v)).collect();
                let lb = b.update_lik(&wide).unwrap();
                prop_assert_eq!(la, lb);
            }
            prop_assert_eq!(a, b);
        }
    }
}
