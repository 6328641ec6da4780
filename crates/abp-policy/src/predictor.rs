//! The predictive model of the next contact used by information gain:
//! representative likelihood rows per (action, hypothesis class).

use std::sync::Arc;

use crate::exploration::check_n_actions;
use crate::{PolicyError, Result};

/// For each action `a` and each hypothesis class `c` of the belief, a few
/// representative likelihood rows `P(z | c_n)` over the belief's classes of a
/// contact that class `c` would produce at action `a`.
///
/// The experiment layer fills it from the trained measurement model and
/// training-split contacts: for a contact `z` of class `c` taken at action `a`,
/// the row is the model's log-likelihood row `log P(z | c_n)` for all belief
/// classes `n` ([P000 Eq. 2], [P002 Eq. 3]). Rows are stored in the
/// linear domain, each scaled so its maximum is 1 (`exp(row - max row)`):
/// Bayes' rule is invariant to a per-row factor, and the scale keeps products
/// with the belief finite.
///
/// - Hand (paper 002): actions are the 30 orientations, classes the 6 objects
///   of an identity-only belief; `K` rows per (orientation, object).
/// - Tapper (paper 000): **one** action (a move changes the relative location,
///   which is part of the class, not the row model): classes are the 1,000
///   joint classes; `K` rows per joint class.
///
/// The number of rows may differ between (action, class) pairs but every pair
/// needs at least one row.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPredictor {
    n_actions: usize,
    n_classes: usize,
    /// Row ranges: pair `p = a * n_classes + c` owns rows `offsets[p]..offsets[p + 1]`.
    offsets: Arc<[usize]>,
    /// Linear rows, `n_classes` entries each, every row's maximum 1. Shared, so
    /// cloning a predictor (one policy per Monte Carlo worker) copies no rows.
    rows: Arc<[f64]>,
}

impl ContactPredictor {
    /// A builder for `n_actions` actions and `n_classes` belief classes.
    ///
    /// Errors with [`PolicyError::InvalidCount`] when either is zero.
    pub fn builder(n_actions: usize, n_classes: usize) -> Result<ContactPredictorBuilder> {
        check_n_actions(n_actions)?;
        if n_classes == 0 {
            return Err(PolicyError::InvalidCount {
                name: "n_classes",
                value: 0,
                range: ">= 1",
            });
        }
        Ok(ContactPredictorBuilder {
            n_actions,
            n_classes,
            rows: vec![Vec::new(); n_actions * n_classes],
        })
    }

    /// A predictor with exactly `k` rows per (action, class), from one flat
    /// slice of log-likelihood rows laid out `[action][class][k][n_classes]`
    /// (row-major, `n_actions * n_classes * k * n_classes` entries).
    ///
    /// Errors: zero counts ([`PolicyError::InvalidCount`]), a slice of the
    /// wrong length ([`PolicyError::PredictorShape`]) or a non-finite entry
    /// ([`PolicyError::NonFinitePrediction`]).
    pub fn from_log_rows(
        n_actions: usize,
        n_classes: usize,
        k: usize,
        log_rows: &[f64],
    ) -> Result<Self> {
        let mut b = Self::builder(n_actions, n_classes)?;
        if k == 0 {
            return Err(PolicyError::InvalidCount {
                name: "k",
                value: 0,
                range: ">= 1",
            });
        }
        let expected = n_actions * n_classes * k * n_classes;
        if log_rows.len() != expected {
            return Err(PolicyError::PredictorShape {
                what: "flat log-likelihood rows entries",
                expected,
                found: log_rows.len(),
            });
        }
        for (r, row) in log_rows.chunks_exact(n_classes).enumerate() {
            let pair = r / k;
            b.push_log_row(pair / n_classes, pair % n_classes, row)?;
        }
        b.build()
    }

    /// Number of actions.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// Number of belief classes every row covers (and of hypothesis classes).
    pub fn n_classes(&self) -> usize {
        self.n_classes
    }

    /// Number of rows of (action, class); 0 outside the predictor.
    pub fn n_rows(&self, action: usize, class: usize) -> usize {
        self.range(action, class).map_or(0, |(lo, hi)| hi - lo)
    }

    /// The linear rows of (action, class), each with maximum 1, as one slice of
    /// `n_rows * n_classes` entries (row after row); empty outside the predictor.
    pub fn rows(&self, action: usize, class: usize) -> &[f64] {
        match self.range(action, class) {
            Some((lo, hi)) => &self.rows[lo * self.n_classes..hi * self.n_classes],
            None => &[],
        }
    }

    /// The predictor with every row of action `a` raised to the power
    /// `exponents[a]` (a likelihood exponent: `exp(tau * log row)`). Exponents
    /// below 1 flatten the action's predicted evidence, 0 makes it
    /// uninformative, 1 keeps it. Rows keep their maximum of 1. See
    /// [`crate::fit_temperatures`].
    ///
    /// Errors: not one exponent per action ([`PolicyError::PredictorShape`]) or
    /// an exponent that is negative or not finite ([`PolicyError::InvalidParameter`]).
    pub fn tempered(&self, exponents: &[f64]) -> Result<Self> {
        if exponents.len() != self.n_actions {
            return Err(PolicyError::PredictorShape {
                what: "likelihood exponents vs predictor actions",
                expected: self.n_actions,
                found: exponents.len(),
            });
        }
        if let Some(&t) = exponents.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
            return Err(PolicyError::InvalidParameter {
                name: "likelihood exponent",
                value: t,
                range: "finite and >= 0",
            });
        }
        let mut rows = self.rows.to_vec();
        for (a, &tau) in exponents.iter().enumerate() {
            let lo = self.offsets[a * self.n_classes] * self.n_classes;
            let hi = self.offsets[(a + 1) * self.n_classes] * self.n_classes;
            rows[lo..hi].iter_mut().for_each(|v| *v = v.powf(tau));
        }
        Ok(Self {
            rows: rows.into(),
            ..self.clone()
        })
    }

    fn range(&self, action: usize, class: usize) -> Option<(usize, usize)> {
        (action < self.n_actions && class < self.n_classes).then(|| {
            let p = action * self.n_classes + class;
            (self.offsets[p], self.offsets[p + 1])
        })
    }
}

/// Collects rows for a [`ContactPredictor`]; see [`ContactPredictor::builder`].
#[derive(Debug, Clone)]
pub struct ContactPredictorBuilder {
    n_actions: usize,
    n_classes: usize,
    /// Linear rows per pair, concatenated.
    rows: Vec<Vec<f64>>,
}

impl ContactPredictorBuilder {
    /// Adds the log-likelihood row `log_row[n] = log P(z | c_n)` of a contact
    /// `z` that hypothesis class `class` produced at `action`.
    ///
    /// Errors: `action` or `class` out of range ([`PolicyError::PredictorIndex`]),
    /// a row without `n_classes` entries ([`PolicyError::PredictorShape`]) or a
    /// NaN or infinite entry ([`PolicyError::NonFinitePrediction`]). On error
    /// nothing is added.
    pub fn push_log_row(&mut self, action: usize, class: usize, log_row: &[f64]) -> Result<()> {
        for (what, index, count) in [
            ("action", action, self.n_actions),
            ("class", class, self.n_classes),
        ] {
            if index >= count {
                return Err(PolicyError::PredictorIndex { what, index, count });
            }
        }
        if log_row.len() != self.n_classes {
            return Err(PolicyError::PredictorShape {
                what: "log-likelihood row entries",
                expected: self.n_classes,
                found: log_row.len(),
            });
        }
        if let Some((index, &value)) = log_row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PolicyError::NonFinitePrediction {
                action,
                class,
                index,
                value,
            });
        }
        let max = log_row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        self.rows[action * self.n_classes + class].extend(log_row.iter().map(|v| (v - max).exp()));
        Ok(())
    }

    /// Builds the predictor.
    ///
    /// Errors with [`PolicyError::MissingPrediction`] naming the first
    /// (action, class) pair without a row.
    pub fn build(self) -> Result<ContactPredictor> {
        if let Some(p) = self.rows.iter().position(Vec::is_empty) {
            return Err(PolicyError::MissingPrediction {
                action: p / self.n_classes,
                class: p % self.n_classes,
            });
        }
        let mut offsets = Vec::with_capacity(self.rows.len() + 1);
        offsets.push(0);
        for r in &self.rows {
            offsets.push(offsets.last().copied().unwrap_or(0) + r.len() / self.n_classes);
        }
        Ok(ContactPredictor {
            n_actions: self.n_actions,
            n_classes: self.n_classes,
            offsets: offsets.into(),
            rows: self.rows.concat().into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_linear_and_max_normalised() {
        let mut b = ContactPredictor::builder(2, 3).unwrap();
        b.push_log_row(1, 2, &[-1.0, 0.5, -3.0]).unwrap();
        b.push_log_row(1, 2, &[-2.0, -2.0, -2.0]).unwrap();
        for a in 0..2 {
            for c in 0..3 {
                if (a, c) != (1, 2) {
                    b.push_log_row(a, c, &[0.0, 0.0, 0.0]).unwrap();
                }
            }
        }
        let p = b.build().unwrap();
        assert_eq!((p.n_actions(), p.n_classes()), (2, 3));
        assert_eq!(p.n_rows(1, 2), 2);
        assert_eq!(p.n_rows(0, 0), 1);
        assert_eq!(p.n_rows(2, 0), 0);
        let r = p.rows(1, 2);
        let want = [(-1.5f64).exp(), 1.0, (-3.5f64).exp(), 1.0, 1.0, 1.0];
        assert_eq!(r.len(), 6);
        for (x, y) in r.iter().zip(want) {
            assert!((x - y).abs() < 1e-15);
        }
        assert!(p.rows(0, 3).is_empty());
    }

    #[test]
    fn bad_rows_and_missing_pairs_are_errors() {
        let mut b = ContactPredictor::builder(2, 2).unwrap();
        assert_eq!(
            b.push_log_row(2, 0, &[0.0, 0.0]),
            Err(PolicyError::PredictorIndex {
                what: "action",
                index: 2,
                count: 2
            })
        );
        assert!(matches!(
            b.push_log_row(0, 5, &[0.0, 0.0]),
            Err(PolicyError::PredictorIndex { what: "class", .. })
        ));
        assert!(matches!(
            b.push_log_row(0, 0, &[0.0]),
            Err(PolicyError::PredictorShape {
                expected: 2,
                found: 1,
                ..
            })
        ));
        assert!(matches!(
            b.push_log_row(0, 1, &[0.0, f64::NEG_INFINITY]),
            Err(PolicyError::NonFinitePrediction {
                action: 0,
                class: 1,
                index: 1,
                ..
            })
        ));
        b.push_log_row(0, 0, &[0.0, 0.0]).unwrap();
        b.push_log_row(0, 1, &[0.0, 0.0]).unwrap();
        b.push_log_row(1, 0, &[0.0, 0.0]).unwrap();
        assert_eq!(
            b.build(),
            Err(PolicyError::MissingPrediction {
                action: 1,
                class: 1
            })
        );
        assert!(ContactPredictor::builder(0, 2).is_err());
        assert!(ContactPredictor::builder(2, 0).is_err());
    }

    #[test]
    fn flat_layout_matches_the_builder() {
        // 2 actions x 2 classes x k = 2 rows x 2 entries.
        let flat: Vec<f64> = (0..16).map(|v| -(v as f64) * 0.25).collect();
        let p = ContactPredictor::from_log_rows(2, 2, 2, &flat).unwrap();
        let mut b = ContactPredictor::builder(2, 2).unwrap();
        for (r, row) in flat.chunks_exact(2).enumerate() {
            b.push_log_row(r / 4, (r / 2) % 2, row).unwrap();
        }
        assert_eq!(p, b.build().unwrap());
        assert_eq!(p.n_rows(1, 1), 2);
        assert!(matches!(
            ContactPredictor::from_log_rows(2, 2, 2, &flat[1..]),
            Err(PolicyError::PredictorShape {
                expected: 16,
                found: 15,
                ..
            })
        ));
        assert!(matches!(
            ContactPredictor::from_log_rows(2, 2, 0, &[]),
            Err(PolicyError::InvalidCount { name: "k", .. })
        ));
    }
}
