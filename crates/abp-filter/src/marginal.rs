//! Marginal 'where' and 'what' posteriors [P000 Eqs. 5-6] and MAP estimates.
//!
//! After a Bayes update the marginals and MAP indices were already computed in
//! the update's normalisation pass (bit-identical to the loops below), so the
//! accessors copy them; after a shift or reset they are computed from the belief.

use crate::{Belief, Result, kernel};

impl Belief {
    /// Location marginal `P(x_l | z_{1:t}) = sum_i P(x_l, w_i | z_{1:t})`
    /// [P000 Eq. 5] written into `out` (length `N_loc`); no allocation.
    ///
    /// Errors with [`crate::FilterError::ShapeMismatch`] when `out` has the wrong length.
    pub fn location_marginal_into(&self, out: &mut [f64]) -> Result<()> {
        self.check_out("location marginal", out.len(), self.n_loc)?;
        if self.marginals_valid {
            out.copy_from_slice(&self.marginals.location);
            return Ok(());
        }
        if self.n_id == 1 {
            out.copy_from_slice(&self.probs);
            return Ok(());
        }
        kernel::location_sums(&self.probs, out);
        Ok(())
    }

    /// Identity marginal `P(w_i | z_{1:t}) = sum_l P(x_l, w_i | z_{1:t})`
    /// [P000 Eq. 6] written into `out` (length `N_id`); no allocation.
    ///
    /// Errors with [`crate::FilterError::ShapeMismatch`] when `out` has the wrong length.
    pub fn identity_marginal_into(&self, out: &mut [f64]) -> Result<()> {
        self.check_out("identity marginal", out.len(), self.n_id)?;
        if self.marginals_valid {
            out.copy_from_slice(&self.marginals.identity);
            return Ok(());
        }
        kernel::identity_sums(&self.probs, out);
        Ok(())
    }

    /// Location marginal [P000 Eq. 5] as a new vector of length `N_loc`.
    pub fn location_marginal(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n_loc];
        self.location_marginal_into(&mut out)
            .expect("the buffer has N_loc entries");
        out
    }

    /// Identity marginal [P000 Eq. 6] as a new vector of length `N_id`.
    pub fn identity_marginal(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n_id];
        self.identity_marginal_into(&mut out)
            .expect("the buffer has N_id entries");
        out
    }

    /// MAP flat location `argmax_l P(x_l | z_{1:t})` [P000 Eq. 8];
    /// ties go to the lowest index. No allocation.
    pub fn map_location(&self) -> usize {
        self.map_location_and_max().0
    }

    /// The move decision of [P000 Eq. 8] on this belief's location marginal:
    /// `Some(x_loc)` iff `max_l P(x_l | z_{1:t}) > theta_loc`, the same as
    /// [`crate::move_decision`] on [`Belief::location_marginal`], without
    /// copying the marginal. After a Bayes update its MAP location and
    /// maximum were found in the update's normalisation pass, so a policy
    /// that decides at every contact pays nothing more.
    pub fn move_decision(&self, theta_loc: f64) -> Option<usize> {
        crate::decision::fires(self.map_location_and_max(), theta_loc)
    }

    /// `argmax_l` of the location marginal and its value (ties to the lowest
    /// index): [`kernel::argmax`] of [`Belief::location_marginal`].
    fn map_location_and_max(&self) -> (usize, f64) {
        if self.marginals_valid {
            return (self.marginals.map_location, self.marginals.max_location);
        }
        if self.n_id == 1 {
            return kernel::argmax(&self.probs);
        }
        let mut best = (0, f64::NEG_INFINITY);
        // Location sums in stack blocks: no allocation, one pass.
        let mut block = [0.0; 64];
        for (b, part) in self.probs.chunks(64 * self.n_id).enumerate() {
            let out = &mut block[..part.len() / self.n_id];
            let (l, m) = kernel::location_sums(part, out);
            if m > best.1 {
                best = (b * 64 + l, m);
            }
        }
        best
    }

    /// MAP identity `argmax_i P(w_i | z_{1:t})` [P000 Eq. 7];
    /// ties go to the lowest index. No allocation.
    pub fn map_identity(&self) -> usize {
        if self.marginals_valid {
            return self.marginals.map_identity;
        }
        if self.n_id <= 8 {
            let mut sums = [0.0; 8];
            kernel::identity_sums(&self.probs, &mut sums[..self.n_id]);
            return kernel::argmax(&sums[..self.n_id]).0;
        }
        let mut best = (0, f64::NEG_INFINITY);
        for i in 0..self.n_id {
            let m: f64 = self.probs[i..].iter().step_by(self.n_id).sum();
            if m > best.1 {
                best = (i, m);
            }
        }
        best.0
    }

    fn check_out(&self, what: &'static str, found: usize, expected: usize) -> Result<()> {
        if found == expected {
            Ok(())
        } else {
            Err(crate::FilterError::ShapeMismatch {
                what,
                expected,
                found,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use abp_core::{ClassSpace, Identity, LocationAxis};

    use crate::{Belief, FilterError};

    #[test]
    fn marginals_closed_form() {
        let s = ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, 3).unwrap()],
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        )
        .unwrap();
        // Rows are locations, columns identities.
        let b = Belief::from_probs(&s, &[0.1, 0.2, 0.3, 0.05, 0.15, 0.2]).unwrap();
        let loc = b.location_marginal();
        let id = b.identity_marginal();
        for (got, want) in loc.iter().zip([0.3, 0.35, 0.35]) {
            assert!((got - want).abs() < 1e-15);
        }
        for (got, want) in id.iter().zip([0.55, 0.45]) {
            assert!((got - want).abs() < 1e-15);
        }
        assert_eq!(
            b.map_location(),
            1,
            "tie between 1 and 2 goes to the lowest"
        );
        assert_eq!(b.map_identity(), 0);
        assert_eq!(b.map_joint().0, 2);
        assert!(matches!(
            b.location_marginal_into(&mut [0.0; 2]),
            Err(FilterError::ShapeMismatch {
                expected: 3,
                found: 2,
                ..
            })
        ));
        assert!(matches!(
            b.identity_marginal_into(&mut [0.0; 3]),
            Err(FilterError::ShapeMismatch {
                expected: 2,
                found: 3,
                ..
            })
        ));
    }
}
