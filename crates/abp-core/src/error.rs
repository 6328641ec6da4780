//! The error type of `abp-core`.

/// Errors raised when a class space, grid or contact is built from bad values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A location axis field has a value that cannot describe a grid.
    #[error("location axis `{axis}`: field `{field}` {reason}")]
    InvalidAxis {
        /// Axis name (or its position when unnamed).
        axis: String,
        /// Offending field of the axis.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The identity description is inconsistent.
    #[error("identity `{name}`: field `{field}` {reason}")]
    InvalidIdentity {
        /// Identity name.
        name: String,
        /// Offending field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A class index is outside its range.
    #[error("{what} index {index} is out of range (there are {count})")]
    IndexOutOfRange {
        /// Which index (e.g. `location axis "x"`, `identity`, `joint class`).
        what: String,
        /// The index given.
        index: usize,
        /// Number of valid values.
        count: usize,
    },
    /// A contact or contact set has values inconsistent with its shape.
    #[error("contact shape mismatch: expected {expected} values, found {found}")]
    ShapeMismatch {
        /// Number of values the shape asks for.
        expected: usize,
        /// Number of values given.
        found: usize,
    },
    /// A contact holds a NaN or infinite sample.
    #[error("contact sample {sample}, channel {channel} is not finite ({value})")]
    NonFiniteSample {
        /// Time-sample index.
        sample: usize,
        /// Channel index.
        channel: usize,
        /// The offending value.
        value: f64,
    },
}

/// Result alias of `abp-core`.
pub type Result<T, E = CoreError> = std::result::Result<T, E>;
