//! The error type of `abp-bridge`.

/// What went wrong configuring a session or handling a message.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BridgeError {
    /// A message field (or session option) is missing, of the wrong type or out of range.
    #[error("field `{field}`: {reason}")]
    Field {
        /// The field's name as the client spells it, e.g. `"tap"` or `"theta_id"`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A line is not a JSON object.
    #[error("the message is not a JSON object: {reason}")]
    NotJson {
        /// The parser's message.
        reason: String,
    },
    /// The session loop refused the contact, move or parameters.
    #[error(transparent)]
    Loop(#[from] abp_loop::LoopError),
    /// Reading or training the served model failed.
    #[error(transparent)]
    Model(#[from] abp_model::ModelError),
    /// Reading the served dataset failed.
    #[error(transparent)]
    Data(#[from] abp_data::DataError),
    /// A policy could not be built from the session options.
    #[error("field `{field}`: {source}")]
    Policy {
        /// The option the policy error is about.
        field: &'static str,
        /// The policy's error.
        source: abp_policy::PolicyError,
    },
    /// Reading from or writing to a client failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The io error.
        source: std::io::Error,
    },
}

impl BridgeError {
    /// A [`BridgeError::Field`] error.
    pub fn field(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Field {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// The message field this error is about, when it is about one.
    pub fn field_name(&self) -> Option<&str> {
        match self {
            Self::Field { field, .. } => Some(field),
            Self::Policy { field, .. } => Some(field),
            Self::Loop(abp_loop::LoopError::InvalidParams { field, .. }) => Some(field),
            _ => None,
        }
    }
}

/// Result alias of `abp-bridge`.
pub type Result<T, E = BridgeError> = std::result::Result<T, E>;
