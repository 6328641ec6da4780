//! Where contacts come from: the two seams of the perception loop.
//!
//! [`Environment`] is the location-steered shape of paper 000 (a tapper that
//! moves on the location grid, the belief estimates where it is);
//! [`ActionEnvironment`] is the action-chosen shape of paper 002 (the policy
//! picks one of a fixed set of actions, which is known, and the belief is over
//! the objects only). The Monte Carlo engines implement them over recorded
//! data; [`crate::TapperEnvironment`] and [`crate::LiveHandEnvironment`] over
//! any `abp-hw` backend, a simulator or a robot.

use abp_core::ClassMove;

use crate::{Evidence, Result};

/// A source of contacts that can move the sensor on the location grid.
pub trait Environment {
    /// Makes one contact at the current location and returns its evidence.
    fn observe(&mut self) -> Result<Evidence<'_>>;

    /// Executes a move of `requested` classes per axis (clamped to what the
    /// backend can reach) and returns the move actually executed, in classes.
    fn execute(&mut self, requested: &ClassMove) -> Result<ClassMove>;

    /// Flat location class of the sensor relative to the object, when known
    /// (always in simulation and replay; used to score errors and draw trajectories).
    fn true_location(&self) -> usize;
}

/// A source of contacts at chosen actions (e.g. wrist orientations).
pub trait ActionEnvironment {
    /// Number of actions it can take.
    fn n_actions(&self) -> usize;

    /// Takes the contact of action `action` and returns its evidence over the
    /// objects (one entry per object).
    fn contact_at(&mut self, action: usize) -> Result<Evidence<'_>>;
}

/// Errors unless `action < n_actions`.
pub(crate) fn check_action(action: usize, n_actions: usize) -> Result<()> {
    if action < n_actions {
        Ok(())
    } else {
        Err(crate::LoopError::UnknownAction { action, n_actions })
    }
}
