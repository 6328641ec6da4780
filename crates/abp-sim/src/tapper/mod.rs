//! The tapper simulator: a biomimetic fingertip tapping rods on a Cartesian robot
//! (paper 000 Sec. IV, paper 001 Sec. II-B).

mod model;
mod params;
mod sim;

pub use model::TapperModel;
pub use params::{TapperSimParams, TaxelSpec, default_taxels};
pub use sim::TapperSim;
