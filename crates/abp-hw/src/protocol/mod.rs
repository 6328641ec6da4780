//! Data-collection protocols: pure logic that drives any backend (simulated or
//! real) through the collections of the papers and labels what it records.
//!
//! - [`SweepProtocol`]: tap, move, tap ... over a grid of positions (paper 000
//!   Sec. IV: 2-D SOLID; paper 001 Sec. II-B: 1-D RL);
//! - [`HandProtocol`]: grasp at evenly spaced wrist orientations, repeated
//!   (paper 002 Sec. 2.2).
//!
//! Swapping the object is an operator action, modelled by [`ObjectChanger`].

mod hand;
mod object;
mod sweep;

pub use hand::HandProtocol;
pub use object::ObjectChanger;
pub use sweep::{SweepAxis, SweepProtocol};

/// Whether `ratio` is (within rounding) a positive integer; returns it.
pub(crate) fn whole(ratio: f64) -> Option<usize> {
    let r = ratio.round();
    (ratio.is_finite() && r >= 1.0 && (ratio - r).abs() <= 1e-6 * r.max(1.0)).then_some(r as usize)
}
