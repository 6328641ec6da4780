#![doc = include_str!("../README.md")]

mod error;
mod fixation;
mod fixation_noise;
mod passive;
mod policy;

pub use error::{PolicyError, Result};
pub use fixation::{FixationParams, FixationPoint, ValidFixation};
pub use fixation_noise::{FixationNoiseParams, FixationWithNoise, ValidFixationNoise};
pub use passive::Passive;
pub use policy::Policy;
