#![doc = include_str!("../README.md")]

mod aligned;
mod binning;
mod error;
mod held_out;
mod io;
mod kernel;
mod likelihood;
mod linear;
mod matrix;
mod model;
mod params;
mod train;

pub use error::{ModelError, Result};
pub use held_out::held_out_rows;
pub use linear::linear_likelihood_row;
pub use matrix::LikelihoodMatrix;
pub use model::HistogramModel;
pub use params::{
    BinRange, DEFAULT_BINS, DEFAULT_EPSILON, HistogramParams, MAX_BINS, MAX_EPSILON,
    MAX_MODEL_BYTES, ValidHistogramParams,
};
