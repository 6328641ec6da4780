#![doc = include_str!("../README.md")]

mod action;
mod action_extra;
mod error;
mod exploration;
mod fixation;
mod fixation_noise;
mod info_gain;
mod info_gain_actions;
mod info_gain_moves;
mod info_gain_robust;
mod intrinsic;
mod log_loss;
mod passive;
mod policy;
mod predictor;
mod random_exploration;
mod temperature;
mod untaken;

pub use action::ActionPolicy;
pub use action_extra::{InfoGainSpread, IntrinsicProgress};
pub use error::{PolicyError, Result};
pub use exploration::{ExplorationParams, InitialExploration};
pub use fixation::{FixationParams, FixationPoint, ValidFixation};
pub use fixation_noise::{FixationNoiseParams, FixationWithNoise, ValidFixationNoise};
pub use info_gain::{InfoGainParams, Objective, ValidInfoGain};
pub use info_gain_actions::{InfoGainActionParams, InfoGainActions, ValidInfoGainActions};
pub use info_gain_moves::{InfoGainMoveParams, InfoGainMoves, MoveTargets, ValidInfoGainMoves};
pub use info_gain_robust::{InfoGainRobust, plausibly_best_count};
pub use intrinsic::{IntrinsicMotivation, IntrinsicParams, Unvisited, ValidIntrinsic};
pub use log_loss::LogLossActions;
pub use passive::Passive;
pub use policy::Policy;
pub use predictor::{ContactPredictor, ContactPredictorBuilder};
pub use random_exploration::RandomExploration;
pub use temperature::fit_temperatures;
