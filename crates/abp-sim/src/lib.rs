#![doc = include_str!("../README.md")]

mod changer;
mod error;
mod hand;
mod recipe;
mod replay;
mod tapper;

pub use changer::SetObject;
pub use error::{Result, SimError};
pub use hand::{HandObject, HandSim, HandSimParams, Shape, paper_002_objects};
pub use recipe::{Protocol, RECIPE_FILE, Recipe, Simulator};
pub use replay::{ReplayHand, ReplayIndex, ReplayTapper};
pub use tapper::{TapperModel, TapperSim, TapperSimParams, TaxelSpec, default_taxels};
