//! The error type of `abp-policy`.

use abp_filter::FilterError;

/// Errors raised when a policy is built from bad parameters or asked about a belief
/// of another shape.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolicyError {
    /// An error of the Bayes filter.
    #[error(transparent)]
    Filter(#[from] FilterError),
    /// A per-axis parameter has a different number of entries than the grid has axes.
    #[error("`{what}` has {found} entries but the location grid has {expected} axes")]
    AxisCount {
        /// Which parameter (e.g. `"target"`, `"sigma"`).
        what: &'static str,
        /// Number of location axes.
        expected: usize,
        /// Number of entries given.
        found: usize,
    },
    /// A fixation target coordinate lies outside its axis.
    #[error(
        "fixation target {value} {unit} on axis `{axis}` is outside the grid [{min}, {max}) {unit}"
    )]
    TargetOutsideGrid {
        /// Axis name.
        axis: String,
        /// The target coordinate given, in `unit`.
        value: f64,
        /// Axis unit.
        unit: String,
        /// Lower end of the axis (inclusive), in `unit`.
        min: f64,
        /// Upper end of the axis (exclusive), in `unit`.
        max: f64,
    },
    /// A scalar parameter is outside its range.
    #[error("parameter `{name}` is {value}; it must be {range}")]
    InvalidParameter {
        /// Parameter name (e.g. `"theta_loc"`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range, in words.
        range: &'static str,
    },
    /// A relocation noise standard deviation is negative or not finite.
    #[error("noise sigma on axis `{axis}` is {value} classes; it must be finite and >= 0")]
    InvalidSigma {
        /// Axis name.
        axis: String,
        /// The value given (class units).
        value: f64,
    },
    /// The belief's location grid differs from the one the policy was built for.
    #[error("belief has axis classes {found:?} but the policy was built for {expected:?}")]
    BeliefMismatch {
        /// Class counts per axis the policy was built for.
        expected: Vec<usize>,
        /// Class counts per axis of the belief.
        found: Vec<usize>,
    },
}

/// Result alias of `abp-policy`.
pub type Result<T, E = PolicyError> = std::result::Result<T, E>;
