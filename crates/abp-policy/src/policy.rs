//! The `Policy` trait: from the current belief to the next sensor move.

use abp_core::ClassMove;
use abp_filter::Belief;
use rand::Rng;

use crate::Result;

/// An active control strategy (paper 000, Sec. III "Active control strategy"):
/// before each contact, maps the current belief to a sensor move.
///
/// The move is a [`ClassMove`] in class units per axis, the `Δ` of paper 000,
/// [P000 Eq. 9] (`x_sensor <- x_sensor + Δ`); the zero move means "tap again here".
/// The caller executes the move (a backend may clamp it to its workspace) and
/// then shifts the belief by the move actually executed
/// ([`Belief::shift`], [P000 Eq. 10]).
///
/// Object safe: hold policies as `Box<dyn Policy>`. All randomness comes from
/// the `rng` passed in, so a seeded rng makes runs reproducible. `Send` so a
/// policy can move to a worker thread.
pub trait Policy: Send {
    /// A short stable name for logs and result files, e.g. `"fixation"`.
    fn name(&self) -> &str;

    /// The move to make before the next contact, given the current belief.
    ///
    /// Errors with [`crate::PolicyError::BeliefMismatch`] when the belief's
    /// location grid is not the one the policy was built for.
    fn decide(&mut self, belief: &Belief, rng: &mut dyn Rng) -> Result<ClassMove>;

    /// Forgets per-trial state at the start of a new trial. Default: nothing.
    fn reset(&mut self) {}
}
