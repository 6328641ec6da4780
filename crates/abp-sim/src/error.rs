//! The error type of `abp-sim`.

use abp_core::CoreError;
use abp_data::DataError;
use abp_hw::HwError;

/// Errors raised when simulator parameters, recipes or replay splits are unusable.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A simulator or recipe parameter is out of its range.
    #[error("parameter `{field}`: {reason}")]
    InvalidParam {
        /// Dotted path of the field, e.g. `rod_diameters_mm[2]` or `simulator.taxels`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A recipe file is not valid RON for [`Recipe`](crate::Recipe) (syntax, unknown field, ...).
    #[error("recipe `{origin}` line {line}, column {column}: {message}")]
    RecipeSyntax {
        /// File path or built-in name.
        origin: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The parser's message (names the unknown or missing field).
        message: String,
    },
    /// A recipe file could not be read.
    #[error("reading recipe `{path}`: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The lock that serialises builds of one dataset folder could not be taken.
    #[error("locking dataset build `{path}`: {source}")]
    BuildLock {
        /// The lock file.
        path: std::path::PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The recipe record of a built dataset could not be written or replaced.
    #[error("writing recipe record `{path}`: {source}")]
    RecipeWrite {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// No built-in recipe has this name.
    #[error("no built-in recipe `{name}` (known: {known})")]
    UnknownRecipe {
        /// The name asked for.
        name: String,
        /// The built-in names, comma-separated.
        known: String,
    },
    /// A replay split does not fit its class space.
    #[error("replay split: contact {contact} has joint class {class}, but the space has {count}")]
    ClassOutOfSpace {
        /// Index of the contact in the split.
        contact: usize,
        /// Its joint class.
        class: usize,
        /// Number of joint classes of the space.
        count: usize,
    },
    /// A replay hand needs a class space with one orientation axis in degrees.
    #[error("replay hand: {reason}")]
    NotAHandSpace {
        /// What is wrong with the space.
        reason: String,
    },
    /// A hardware-level error (out-of-range move, protocol mismatch, ...).
    #[error(transparent)]
    Hw(#[from] HwError),
    /// A core-level error (bad contact values, bad axis).
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A dataset-level error (manifest, empty class).
    #[error(transparent)]
    Data(#[from] DataError),
}

/// Result alias of `abp-sim`.
pub type Result<T, E = SimError> = std::result::Result<T, E>;

/// An [`SimError::InvalidParam`] for `field`.
pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SimError {
    SimError::InvalidParam {
        field: field.into(),
        reason: reason.into(),
    }
}
