#![doc = include_str!("../README.md")]

mod argmax;
mod arm_stats;
mod epsilon_greedy;
mod error;
mod gp_thompson;
mod gp_ucb;
mod grid;
mod grid_prior;
mod learner;
mod normal;
mod optimistic_greedy;
mod param_check;
mod regret;
mod reward;
mod spec;
mod thompson;
mod ucb1;
mod valid;

pub use argmax::argmax;
pub use arm_stats::{ArmStats, incremental_mean};
pub use epsilon_greedy::{EpsilonGreedy, EpsilonGreedyParams};
pub use error::{BanditError, Result};
pub use gp_thompson::{GridGpThompson, GridGpThompsonParams};
pub use gp_ucb::{GridGpUcb, GridGpUcbParams};
pub use grid::ArmGrid;
pub use learner::Learner;
pub use optimistic_greedy::{OptimisticGreedy, OptimisticGreedyParams};
pub use regret::{best_mean, cumulative_regret};
pub use reward::RiskReward;
pub use spec::LearnerSpec;
pub use thompson::{GaussianThompson, GaussianThompsonParams, NoiseModel};
pub use ucb1::{Ucb1, Ucb1Params};
pub use valid::Valid;
