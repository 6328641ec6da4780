#![doc = include_str!("../README.md")]

mod action_model;
mod environment;
mod episode;
mod error;
mod evidence;
mod live;
mod predictor;
pub mod session;
mod thresholds;

pub use action_model::{ActionModel, ActionModelKind, action_axis, check_object_set};
pub use environment::{ActionEnvironment, Environment};
pub use episode::{
    ActionDecision, ActionScratch, Decision, EpisodeLimits, EpisodeScratch, Step,
    run_action_episode, run_episode,
};
pub use error::{LoopError, Result};
pub use evidence::Evidence;
pub use live::{LiveHandEnvironment, TapperEnvironment, class_centre, executed_move};
pub use predictor::{TAPPER_PREDICTOR_ROWS, action_predictor, tapper_predictor, training_rows};
pub use session::{
    ActionSession, ActionStep, SessionParams, TapperSession, TapperStep, ThresholdDecision,
};
