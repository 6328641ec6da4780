#![doc = include_str!("../README.md")]

mod belief;
mod checked;
mod decision;
mod error;
mod exp;
mod kernel;
#[cfg(test)]
mod kernel_props;
mod marginal;
mod prefetch;
mod shift;
mod simd;
mod update;

pub use belief::Belief;
pub use checked::{CheckedRow, LikelihoodRows};
pub use decision::{move_decision, stop_decision};
pub use error::{FilterError, Result};
