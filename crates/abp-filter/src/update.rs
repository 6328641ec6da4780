//! Recursive Bayes updates of the joint belief [P000 Eqs. 3-4].

use abp_core::ClassMove;

use crate::exp::exp_nonpos;
use crate::{Belief, FilterError, Result, kernel};

impl Belief {
    /// Bayes' rule with a log-likelihood row `log_lik[n] = log P(z_t | c_n)`
    /// [P000 Eq. 3]; returns the log marginal likelihood
    /// `log P(z_t | z_{1:t-1}) = log sum_n P(z_t | c_n) P(c_n | z_{1:t-1})` [P000 Eq. 4].
    ///
    /// Numerically stable for any number of contacts: the row maximum is
    /// subtracted before exponentiating and the belief is renormalised at every
    /// step, so only likelihood *ratios* enter the belief. The exponentials use a
    /// vectorisable `exp` accurate to a few ulp; classes whose log-likelihood is
    /// more than 708 below the row maximum get exactly zero weight (their
    /// relative weight would be below `1e-307`).
    ///
    /// Errors (belief unchanged): wrong row length, a NaN or infinite entry
    /// (an all `-inf` row included), or a normaliser that is zero or underflows
    /// ([`FilterError::DegenerateBelief`]).
    pub fn update_log(&mut self, log_lik: &[f64]) -> Result<f64> {
        let max = self.check_log_row(log_lik)?;
        self.weigh_log_row(log_lik, max)
    }

    /// [`Belief::update_log`] on a row already checked, whose maximum is `max`.
    fn weigh_log_row(&mut self, log_lik: &[f64], max: f64) -> Result<f64> {
        let total = kernel::weigh_log(&self.probs, log_lik, max, &mut self.scratch);
        self.commit_scratch(total, true)?;
        Ok(total.ln() + max)
    }

    /// Bayes' rule with a row already in the linear domain, `lik[n] ∝ P(z_t | c_n)`
    /// [P000 Eq. 3]; the fast path for Monte Carlo engines that
    /// precompute `exp(log_lik - max log_lik)` once per test contact.
    ///
    /// Gives the same belief as [`Belief::update_log`] on `log_lik` when
    /// `lik = exp(log_lik - c)` for any constant `c`. Returns
    /// `log sum_n lik[n] P(c_n | z_{1:t-1})`, i.e. the log marginal likelihood of
    /// [P000 Eq. 4] for the row *as given*: add `c` back to get `update_log`'s value.
    ///
    /// Errors (belief unchanged): wrong row length, a NaN, infinite or negative
    /// entry, or a normaliser that is zero or underflows
    /// ([`FilterError::DegenerateBelief`]). Since the belief sums to 1 the
    /// normaliser never exceeds the row maximum, so any finite row is safe.
    pub fn update_lik(&mut self, lik: &[f64]) -> Result<f64> {
        self.check_lik_row(lik)?;
        self.weigh_lik_row(lik)
    }

    /// [`Belief::update_lik`] on a row already checked.
    fn weigh_lik_row(&mut self, lik: &[f64]) -> Result<f64> {
        let total = kernel::weigh_linear(&self.probs, lik, &mut self.scratch);
        self.commit_scratch(total, true)?;
        Ok(total.ln())
    }

    /// [`Belief::shift`] by the executed move `mv` [P000 Eq. 10] and then
    /// [`Belief::update_log`] with `log_lik` [P000 Eqs. 3-4] in the passes of
    /// the update alone, as [`Belief::update_checked_after_shift`]: the belief
    /// and return value of the two calls up to rounding.
    ///
    /// Errors (belief unchanged, the shift not applied either): those of
    /// [`Belief::update_log`] and a move with the wrong number of axes
    /// ([`FilterError::MoveAxes`]).
    pub fn update_log_after_shift(&mut self, mv: &ClassMove, log_lik: &[f64]) -> Result<f64> {
        let max = self.check_log_row(log_lik)?;
        self.check_move(mv)?;
        if mv.is_zero() {
            return self.weigh_log_row(log_lik, max);
        }
        let total = self.weigh_shifted(
            mv,
            log_lik,
            |_| {},
            |xs, row| kernel::weigh_sum_in_place(xs, row, |l| exp_nonpos(l - max)),
        )?;
        Ok(total.ln() + max)
    }

    /// [`Belief::shift`] by the executed move `mv` [P000 Eq. 10] and then
    /// [`Belief::update_lik`] with `lik` [P000 Eqs. 3-4] in the passes of the
    /// update alone, as [`Belief::update_checked_after_shift`]: the belief and
    /// return value of the two calls up to rounding.
    ///
    /// Errors (belief unchanged, the shift not applied either): those of
    /// [`Belief::update_lik`] and a move with the wrong number of axes
    /// ([`FilterError::MoveAxes`]).
    pub fn update_lik_after_shift(&mut self, mv: &ClassMove, lik: &[f64]) -> Result<f64> {
        self.check_lik_row(lik)?;
        self.check_move(mv)?;
        if mv.is_zero() {
            return self.weigh_lik_row(lik);
        }
        let total = self.weigh_shifted(
            mv,
            lik,
            |_| {},
            |xs, row| kernel::weigh_sum_in_place(xs, row, |l| l),
        )?;
        Ok(total.ln())
    }

    /// Errors unless `log_lik` is a finite row of the belief's length; returns its maximum.
    fn check_log_row(&self, log_lik: &[f64]) -> Result<f64> {
        self.check_row("log-likelihood row", log_lik.len())?;
        let (_, max, probe) = kernel::range_and_probe(log_lik);
        if probe.is_nan() {
            let (index, &value) = log_lik
                .iter()
                .enumerate()
                .find(|(_, v)| !v.is_finite())
                .expect("the probe is NaN only if an entry is not finite");
            return Err(FilterError::NonFiniteLogLikelihood { index, value });
        }
        Ok(max)
    }

    /// Errors unless `lik` is a finite, non-negative row of the belief's length.
    fn check_lik_row(&self, lik: &[f64]) -> Result<()> {
        self.check_row("likelihood row", lik.len())?;
        let (min, _, probe) = kernel::range_and_probe(lik);
        if probe.is_nan() || min < 0.0 {
            let (index, &value) = lik
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
                .expect("the probe is NaN or the minimum negative only for a bad entry");
            return Err(FilterError::InvalidLikelihood { index, value });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use abp_core::{ClassSpace, Identity, LocationAxis};

    use crate::{Belief, FilterError};

    fn space(n_loc: usize, n_id: usize) -> ClassSpace {
        let labels: Vec<String> = (0..n_id).map(|i| format!("w{i}")).collect();
        ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, n_loc).unwrap()],
            Identity::labelled("rod", labels).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn two_class_bayes_closed_form() {
        // Prior (1/2, 1/2), likelihoods (0.8, 0.2): posterior (0.8, 0.2), marginal 0.5.
        let mut b = Belief::uniform(&space(2, 1));
        let lm = b.update_log(&[0.8f64.ln(), 0.2f64.ln()]).unwrap();
        assert!((b.probs()[0] - 0.8).abs() < 1e-15);
        assert!((b.probs()[1] - 0.2).abs() < 1e-15);
        assert!((lm - 0.5f64.ln()).abs() < 1e-15);
        // Second contact with likelihoods (0.3, 0.6): posterior 0.24/0.36, 0.12/0.36,
        // marginal 0.8*0.3 + 0.2*0.6 = 0.36.
        let lm = b.update_log(&[0.3f64.ln(), 0.6f64.ln()]).unwrap();
        assert!((b.probs()[0] - 2.0 / 3.0).abs() < 1e-15);
        assert!((b.probs()[1] - 1.0 / 3.0).abs() < 1e-15);
        assert!((lm - 0.36f64.ln()).abs() < 1e-14);
    }

    #[test]
    fn linear_path_matches_log_path() {
        let s = space(7, 3);
        let ll: Vec<f64> = (0..21).map(|n| -((n * 7919) % 13) as f64 * 0.9).collect();
        let max = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lik: Vec<f64> = ll.iter().map(|v| (v - max).exp()).collect();
        let (mut a, mut b) = (Belief::uniform(&s), Belief::uniform(&s));
        let la = a.update_log(&ll).unwrap();
        let lb = b.update_lik(&lik).unwrap();
        for (x, y) in a.probs().iter().zip(b.probs()) {
            assert!((x - y).abs() < 1e-15, "{x} vs {y}");
        }
        assert!((la - (lb + max)).abs() < 1e-14);
    }

    #[test]
    fn hundreds_of_extreme_taps_stay_finite() {
        let s = space(10, 5);
        let mut b = Belief::uniform(&s);
        let ll: Vec<f64> = (0..50).map(|n| -500.0 - n as f64 * 40.0).collect();
        for _ in 0..400 {
            b.update_log(&ll).unwrap();
        }
        assert!(b.probs().iter().all(|p| p.is_finite() && *p >= 0.0));
        assert!((b.probs().iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(b.probs()[0], 1.0);
    }

    #[test]
    fn bad_rows_are_errors_and_leave_the_belief_unchanged() {
        let s = space(3, 2);
        let mut b = Belief::uniform(&s);
        b.update_log(&[0.0, -1.0, -2.0, -3.0, -4.0, -5.0]).unwrap();
        let before = b.clone();
        assert!(matches!(
            b.update_log(&[0.0; 5]),
            Err(FilterError::ShapeMismatch {
                expected: 6,
                found: 5,
                ..
            })
        ));
        let mut row = [0.0; 6];
        row[4] = f64::NAN;
        assert!(matches!(
            b.update_log(&row),
            Err(FilterError::NonFiniteLogLikelihood { index: 4, .. })
        ));
        assert!(matches!(
            b.update_log(&[f64::NEG_INFINITY; 6]),
            Err(FilterError::NonFiniteLogLikelihood { index: 0, .. })
        ));
        assert_eq!(
            b.update_lik(&[1.0, 1.0, -0.5, 1.0, 1.0, 1.0]),
            Err(FilterError::InvalidLikelihood {
                index: 2,
                value: -0.5
            })
        );
        assert!(matches!(
            b.update_lik(&[1.0, 1.0, 1.0, 1.0, 1.0, f64::INFINITY]),
            Err(FilterError::InvalidLikelihood { index: 5, .. })
        ));
        assert_eq!(
            b.update_lik(&[0.0; 6]),
            Err(FilterError::DegenerateBelief { total_mass: 0.0 })
        );
        assert_eq!(b, before);
    }

    #[test]
    fn zero_likelihood_where_belief_is_zero_is_degenerate() {
        let s = space(2, 1);
        let mut b = Belief::from_probs(&s, &[1.0, 0.0]).unwrap();
        let before = b.clone();
        assert!(matches!(
            b.update_lik(&[0.0, 1.0]),
            Err(FilterError::DegenerateBelief { total_mass }) if total_mass == 0.0
        ));
        // In the log domain the products underflow instead.
        assert!(matches!(
            b.update_log(&[-1e4, 0.0]),
            Err(FilterError::DegenerateBelief { .. })
        ));
        assert_eq!(b, before);
    }

    #[test]
    fn huge_finite_linear_rows_are_fine() {
        let s = space(2, 1);
        let mut b = Belief::uniform(&s);
        let lm = b.update_lik(&[f64::MAX, f64::MAX / 4.0]).unwrap();
        assert!((b.probs()[0] - 0.8).abs() < 1e-15);
        assert!((lm - (f64::MAX.ln() + 0.625f64.ln())).abs() < 1e-12);
    }
}
