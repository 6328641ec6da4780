//! Calibration of the information-gain predictor (beyond papers 000-002): one
//! likelihood exponent per action, fitted by log-loss on the predictor's own
//! held-out rows, so that actions whose evidence is overconfident count less.

use crate::{ContactPredictor, Result};

/// Smallest log-likelihood used for an entry that underflowed to 0 (`ln` of the smallest normal `f64`).
const LN_FLOOR: f64 = -708.0;

/// Bisection steps on `[0, 1]` (the exponent to about `1e-18`).
const STEPS: usize = 60;

/// The likelihood exponent `tau_a` of every action of `predictor`: the value in
/// `[0, 1]` that minimises the mean log-loss of the predictor's rows at that
/// action against the class that produced them,
///
/// `L_a(tau) = mean_{c,k} [ -tau l_{a,c,k}(c) + ln sum_n exp(tau l_{a,c,k}(n)) ]`,
///
/// with `l = ln row` and a uniform prior over the classes (the hypothesis of
/// row `(a, c, k)` is class `c`). `L_a` is convex in `tau`, so the minimiser is
/// found by bisection on its derivative.
///
/// When the rows are held-out rows (scored by a model that did not see them,
/// as [`ContactPredictor`] is filled for the exploration experiment), `tau_a`
/// says how far the model's evidence at `a` can be trusted on unseen contacts:
/// 1 for an action whose evidence is calibrated or underconfident (the
/// exponent never sharpens), smaller for an overconfident action, 0 when the
/// evidence points away from the true class on average. [`ContactPredictor::tempered`]
/// applies them.
///
/// Deterministic; no randomness. Errors: none beyond the predictor's own checks
/// (kept as `Result` for a predictor of unexpected shape).
pub fn fit_temperatures(predictor: &ContactPredictor) -> Result<Vec<f64>> {
    let n = predictor.n_classes();
    let mut logs = Vec::new();
    (0..predictor.n_actions())
        .map(|a| {
            logs.clear();
            for c in 0..n {
                for row in predictor.rows(a, c).chunks_exact(n) {
                    logs.push((c, row.iter().map(|&v| log_floor(v)).collect::<Vec<_>>()));
                }
            }
            Ok(minimise(&logs))
        })
        .collect()
}

fn log_floor(v: f64) -> f64 {
    if v > 0.0 {
        v.ln().max(LN_FLOOR)
    } else {
        LN_FLOOR
    }
}

/// `dL/dtau` at `tau`: `mean [ -l(c) + sum_n softmax(tau l)_n l(n) ]`.
fn slope(rows: &[(usize, Vec<f64>)], tau: f64) -> f64 {
    let mut sum = 0.0;
    for (c, l) in rows {
        let top = l.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (mut z, mut zl) = (0.0, 0.0);
        for &v in l {
            let w = (tau * (v - top)).exp();
            z += w;
            zl += w * v;
        }
        sum += zl / z - l[*c];
    }
    sum / rows.len().max(1) as f64
}

/// The minimiser of the convex `L` on `[0, 1]`.
fn minimise(rows: &[(usize, Vec<f64>)]) -> f64 {
    if rows.is_empty() || slope(rows, 1.0) <= 0.0 {
        return 1.0;
    }
    if slope(rows, 0.0) >= 0.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..STEPS {
        let mid = 0.5 * (lo + hi);
        if slope(rows, mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Mean log-loss at `tau` (the objective `L_a`), for the tests.
    fn loss(rows: &[(usize, Vec<f64>)], tau: f64) -> f64 {
        rows.iter()
            .map(|(c, l)| {
                let top = l.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let z: f64 = l.iter().map(|&v| (tau * (v - top)).exp()).sum();
                -(tau * (l[*c] - top)) + z.ln()
            })
            .sum::<f64>()
            / rows.len() as f64
    }

    #[test]
    fn calibrated_evidence_keeps_1_overconfident_is_discounted_wrong_is_0() {
        // Two classes; a row says `log P(z|c)` for both.
        // Always right and sharp: trusted fully.
        let right = vec![(0, vec![0.0, -3.0]), (1, vec![-3.0, 0.0])];
        assert_eq!(minimise(&right), 1.0);
        // Right 3 times, confidently wrong once: discounted.
        let over = vec![
            (0, vec![0.0, -8.0]),
            (0, vec![0.0, -8.0]),
            (1, vec![-8.0, 0.0]),
            (1, vec![0.0, -8.0]),
        ];
        let t = minimise(&over);
        assert!(t > 0.0 && t < 1.0, "{t}");
        // Wrong on average: no trust.
        let wrong = vec![(0, vec![-2.0, 0.0]), (1, vec![0.0, -2.0])];
        assert_eq!(minimise(&wrong), 0.0);
    }

    #[test]
    fn the_predictor_is_tempered_per_action() {
        // Action 0 always right, action 1 right half the time (overconfident).
        let rows = [
            0.0, -4.0, -4.0, 0.0, // action 0: class 0 row, class 1 row
            0.0, -4.0, 0.0, -4.0, // action 1: class 1's row points at class 0
        ];
        let p = ContactPredictor::from_log_rows(2, 2, 1, &rows).unwrap();
        let tau = fit_temperatures(&p).unwrap();
        assert_eq!(tau[0], 1.0);
        assert!(tau[1] < 1e-9, "{}", tau[1]);
        let q = p.tempered(&tau).unwrap();
        assert_eq!(q.rows(0, 0), p.rows(0, 0));
        assert!(q.rows(1, 0).iter().all(|&v| (v - 1.0).abs() < 1e-8));
        assert!(p.tempered(&[1.0]).is_err());
        assert!(p.tempered(&[1.0, f64::NAN]).is_err());
        assert!(p.tempered(&[1.0, -0.5]).is_err());
    }

    proptest! {
        /// The exponent is in [0, 1], and no exponent on a grid of [0, 1] has a lower log-loss.
        #[test]
        fn the_exponent_minimises_the_log_loss(
            rows in proptest::collection::vec(
                (0usize..3, proptest::collection::vec(-20.0f64..0.0, 3)), 1..12),
        ) {
            let t = minimise(&rows);
            prop_assert!((0.0..=1.0).contains(&t));
            let best = loss(&rows, t);
            prop_assert!(best.is_finite());
            for g in 0..=20 {
                let tau = g as f64 / 20.0;
                prop_assert!(best <= loss(&rows, tau) + 1e-9, "tau {} beats {}", tau, t);
            }
        }

        /// Tempered rows keep their shape and a maximum of 1, and exponent 1 changes nothing.
        #[test]
        fn tempered_rows_keep_shape_and_maximum(
            log_rows in proptest::collection::vec(-30.0f64..0.0, 2 * 2 * 3 * 2),
            tau in proptest::collection::vec(0.0f64..1.0, 2),
        ) {
            let p = ContactPredictor::from_log_rows(2, 2, 3, &log_rows).unwrap();
            let q = p.tempered(&tau).unwrap();
            prop_assert_eq!(p.tempered(&[1.0, 1.0]).unwrap(), p.clone());
            for a in 0..2 {
                for c in 0..2 {
                    prop_assert_eq!(q.n_rows(a, c), 3);
                    for row in q.rows(a, c).chunks_exact(2) {
                        let max = row.iter().copied().fold(0.0, f64::max);
                        prop_assert!((max - 1.0).abs() < 1e-12);
                        prop_assert!(row.iter().all(|v| v.is_finite() && *v > 0.0));
                    }
                }
            }
        }
    }
}
