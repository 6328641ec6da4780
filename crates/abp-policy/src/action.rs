//! The `ActionPolicy` trait: choose the next action among a fixed set of
//! indexed actions when the 'where' is known (the action *is* the where).

use abp_filter::Belief;
use rand::Rng;

use crate::Result;

/// A policy over a fixed set of actions `0..n_actions`, for tasks where the
/// sensor location is chosen, not estimated (paper 002: the hand picks one of
/// 30 wrist orientations, 12 degrees apart, and the belief is over the 6
/// objects only).
///
/// The perception loop per contact is:
///
/// 1. `a = policy.choose(&belief, rng)?` — the action of the next contact;
/// 2. take the contact at `a` and update the belief with its likelihood row;
/// 3. `policy.observe(a, &belief)?` — the belief *after* that update;
/// 4. stop when the belief threshold is exceeded [P002 Eq. 6].
///
/// [`ActionPolicy::reset`] starts a new trial (the initial exploration starts
/// over). Object safe (`Box<dyn ActionPolicy>`), `Send`; all randomness comes
/// from the `rng` passed in.
pub trait ActionPolicy: Send {
    /// A short stable name for logs and result files, e.g. `"random"`.
    fn name(&self) -> &str;

    /// Number of actions; [`ActionPolicy::choose`] returns indices below it.
    fn n_actions(&self) -> usize;

    /// The action of the next contact, given the current belief.
    fn choose(&mut self, belief: &Belief, rng: &mut dyn Rng) -> Result<usize>;

    /// Records that a contact was taken at `action` and the belief was updated
    /// with it to `belief`. Default: checks `action` and keeps nothing.
    ///
    /// Errors with [`crate::PolicyError::UnknownAction`] when `action >= n_actions`.
    fn observe(&mut self, action: usize, belief: &Belief) -> Result<()> {
        let _ = belief;
        crate::exploration::check_action("observed action", action, self.n_actions())
    }

    /// Forgets per-trial state at the start of a new trial.
    fn reset(&mut self);
}
