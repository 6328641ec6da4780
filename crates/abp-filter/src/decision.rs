//! Threshold decisions on the marginal beliefs [P000 Eqs. 7-8].
//!
//! Both decisions fire iff the **largest** marginal belief is **strictly**
//! greater than the threshold, and then return the MAP index; ties between
//! equal maxima go to the lowest index. NaN entries are never chosen and a
//! NaN threshold never fires.

use crate::kernel;

/// Stop decision on the 'what' posterior [P000 Eq. 7]: if
/// `max_i P(w_i | z_{1:t}) > theta_id`, stop and decide `w_id = argmax_i P(w_i | z_{1:t})`.
///
/// Returns the decided identity, or `None` to keep sensing. The paper applies
/// [P000 Eq. 7] only after at least one contact (a uniform prior with
/// `theta_id < 1/N_id` would otherwise stop before touching anything): the
/// caller must update the belief with a contact before calling this.
pub fn stop_decision(identity_marginal: &[f64], theta_id: f64) -> Option<usize> {
    threshold_argmax(identity_marginal, theta_id)
}

/// Move decision on the 'where' posterior [P000 Eq. 8]: if
/// `max_l P(x_l | z_{1:t}) > theta_loc`, decide `x_loc = argmax_l P(x_l | z_{1:t})`.
///
/// Returns the MAP flat location, or `None` for no move. `theta_loc = 1` never
/// fires (passive, Fig. 1A, up to rounding of a marginal summing to 1: a
/// policy should treat `theta_loc >= 1` as never moving), `0 < theta_loc < 1`
/// is weakly active and `theta_loc = 0` always fires (active, Fig. 1C).
pub fn move_decision(location_marginal: &[f64], theta_loc: f64) -> Option<usize> {
    threshold_argmax(location_marginal, theta_loc)
}

fn threshold_argmax(marginal: &[f64], theta: f64) -> Option<usize> {
    fires(kernel::argmax(marginal), theta)
}

/// The threshold rule of [P000 Eqs. 7-8] on a marginal's MAP index and its
/// value: `Some(index)` iff `max > theta`.
pub(crate) fn fires((index, max): (usize, f64), theta: f64) -> Option<usize> {
    (max > theta).then_some(index)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decisions_fire_strictly_above_threshold() {
        let m = [0.2, 0.5, 0.3];
        assert_eq!(stop_decision(&m, 0.49), Some(1));
        assert_eq!(stop_decision(&m, 0.5), None);
        assert_eq!(move_decision(&m, 0.0), Some(1));
        assert_eq!(move_decision(&m, 1.0), None);
        assert_eq!(move_decision(&m, f64::NAN), None);
        assert_eq!(move_decision(&[], 0.0), None);
        assert_eq!(stop_decision(&[0.4, 0.4, 0.2], 0.3), Some(0), "ties go low");
        assert_eq!(stop_decision(&[f64::NAN, 0.6, 0.4], 0.5), Some(1));
    }
}
