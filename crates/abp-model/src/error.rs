//! The error type of `abp-model`.

use std::path::PathBuf;

use abp_core::CoreError;

/// Errors raised when training, evaluating, saving or loading a histogram model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// An error from `abp-core` (class spaces, contacts).
    #[error(transparent)]
    Core(#[from] CoreError),

    /// A histogram parameter is outside its range.
    #[error("histogram parameter `{name}` {reason}")]
    InvalidParam {
        /// Parameter name (`bins`, `epsilon`).
        name: &'static str,
        /// What is wrong with the given value.
        reason: String,
    },

    /// The training set holds no contact.
    #[error("the training set is empty")]
    EmptyTrainingSet,

    /// A joint class of the class space has no training contact, so [P000 Eq. 1] has no data.
    #[error(
        "joint class {class} (location classes {location:?}, identity {identity:?}) has no training contacts"
    )]
    EmptyClass {
        /// Joint class index `n`.
        class: usize,
        /// Per-axis location classes of the joint class (empty for identity-only tasks).
        location: Vec<usize>,
        /// Identity label of the joint class.
        identity: String,
    },

    /// A training contact is labelled with a joint class outside the class space.
    #[error(
        "training contact {contact} has joint class {class}, but the class space has {classes}"
    )]
    ClassOutOfRange {
        /// Index of the contact in the training set.
        contact: usize,
        /// Its joint class label.
        class: usize,
        /// Number of joint classes in the space.
        classes: usize,
    },

    /// A contact, set or output buffer does not have the model's shape.
    #[error("{what}: expected {expected}, found {found}")]
    ShapeMismatch {
        /// Which dimension (e.g. `contact channels`, `output length`).
        what: &'static str,
        /// Value the model expects.
        expected: usize,
        /// Value given.
        found: usize,
    },

    /// A log-likelihood row has no finite maximum (every class impossible, or NaN), so it
    /// cannot be scaled into a likelihood row.
    #[error("log-likelihood row {row} has no finite maximum")]
    NonFiniteLikelihood {
        /// Row (contact) index.
        row: usize,
    },

    /// Reading or writing a model file failed.
    #[error("model file {}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },

    /// The header of a model file could not be written.
    #[error("model file {}: cannot serialise the header: {source}", file.display())]
    SerialiseHeader {
        /// The file.
        file: PathBuf,
        /// The RON error.
        #[source]
        source: Box<ron::Error>,
    },

    /// The file does not start with the model magic bytes.
    #[error("model file {}: not an abp histogram model (magic bytes {found:?})", file.display())]
    BadMagic {
        /// The file.
        file: PathBuf,
        /// The first bytes found.
        found: Vec<u8>,
    },

    /// The file has a format version this build cannot read.
    #[error("model file {}: format version {found} is not supported (this build reads {supported})", file.display())]
    UnsupportedVersion {
        /// The file.
        file: PathBuf,
        /// Version found in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },

    /// The file ends before the data its header announces.
    #[error("model file {}: truncated, expected {expected} bytes, found {found}", file.display())]
    Truncated {
        /// The file.
        file: PathBuf,
        /// Bytes the file should hold.
        expected: usize,
        /// Bytes it holds.
        found: usize,
    },

    /// The file holds bytes after the data its header announces.
    #[error("model file {}: {found} bytes, but the header announces {expected}", file.display())]
    TrailingBytes {
        /// The file.
        file: PathBuf,
        /// Bytes the file should hold.
        expected: usize,
        /// Bytes it holds.
        found: usize,
    },

    /// The RON header of a model file cannot be parsed.
    #[error("model file {}: bad header: {source}", file.display())]
    BadHeader {
        /// The file.
        file: PathBuf,
        /// The RON error.
        #[source]
        source: Box<ron::error::SpannedError>,
    },

    /// A header field is inconsistent (with the class space, the parameters or itself).
    #[error("model file {}: header field `{field}` {reason}", file.display())]
    BadHeaderField {
        /// The file.
        file: PathBuf,
        /// Offending field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },

    /// A stored bin range is not finite or has `lower > upper`.
    #[error("model file {}: channel {channel} has bad bin range [{lower}, {upper}]", file.display())]
    BadRange {
        /// The file.
        file: PathBuf,
        /// Channel index.
        channel: usize,
        /// Lower edge.
        lower: f64,
        /// Upper edge.
        upper: f64,
    },

    /// A stored log-probability is not finite or is positive.
    #[error(
        "model file {}: log P(bin {bin} | class {class}, channel {channel}) = {value} is not a finite log-probability",
        file.display()
    )]
    BadLogProb {
        /// The file.
        file: PathBuf,
        /// Joint class index.
        class: usize,
        /// Channel index.
        channel: usize,
        /// Bin index.
        bin: usize,
        /// The stored value.
        value: f64,
    },

    /// A stored histogram does not sum to one ([P000 Eq. 1] violated).
    #[error("model file {}: P(b | class {class}, channel {channel}) sums to {sum}, not 1", file.display())]
    NotNormalised {
        /// The file.
        file: PathBuf,
        /// Joint class index.
        class: usize,
        /// Channel index.
        channel: usize,
        /// Sum over bins of the stored probabilities.
        sum: f64,
    },
}

/// Result alias of `abp-model`.
pub type Result<T, E = ModelError> = std::result::Result<T, E>;
