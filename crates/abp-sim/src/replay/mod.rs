//! Replay backends: the papers' "virtual environment" over a recorded dataset split.

mod draw;
mod hand;
mod index;
mod tapper;

pub use hand::ReplayHand;
pub use index::ReplayIndex;
pub use tapper::ReplayTapper;
