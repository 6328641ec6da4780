//! The evidence of one contact and the Bayes update it drives.

use abp_core::ClassMove;
use abp_filter::{Belief, CheckedRow};

use crate::Result;

/// The evidence of one contact over every class of the belief (location-major
/// for a joint belief, one entry per object for an identity-only belief).
#[derive(Debug, Clone, Copy)]
pub enum Evidence<'a> {
    /// `log P(z_t | c_n)` [P000 Eq. 2].
    LogLikelihood(&'a [f64]),
    /// `P(z_t | c_n)` up to a constant factor (e.g. `exp(ll - max ll)` precomputed).
    Likelihood(&'a [f64]),
    /// A likelihood row checked when its table was built (the replay fast path).
    Checked(CheckedRow<'a>),
}

impl Evidence<'_> {
    /// Bayes' rule with this contact [P000 Eqs. 3-4]: the one place the
    /// loops, the sessions and the Monte Carlo engines update a belief.
    pub fn update(self, belief: &mut Belief) -> Result<()> {
        match self {
            Evidence::Likelihood(row) => belief.update_lik(row)?,
            Evidence::Checked(row) => belief.update_checked(row)?,
            Evidence::LogLikelihood(row) => belief.update_log(row)?,
        };
        Ok(())
    }

    /// The shift of `belief` by the executed move `mv` [P000 Eq. 10] and then
    /// Bayes' rule with this contact [P000 Eqs. 3-4], fused into the passes of
    /// the update (the belief of the two steps up to rounding). On an error the
    /// belief is unchanged: neither shifted nor updated.
    pub fn update_after_shift(self, belief: &mut Belief, mv: &ClassMove) -> Result<()> {
        match self {
            Evidence::Likelihood(row) => belief.update_lik_after_shift(mv, row)?,
            Evidence::Checked(row) => belief.update_checked_after_shift(mv, row)?,
            Evidence::LogLikelihood(row) => belief.update_log_after_shift(mv, row)?,
        };
        Ok(())
    }
}
