//! The error type of `abp-loop`.

/// What went wrong in the perception loop, a session or an environment.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoopError {
    /// A buffer, row or contact has the wrong number of entries.
    #[error("{what} has {found} entries, expected {expected}")]
    LengthMismatch {
        /// What was checked.
        what: String,
        /// Expected count.
        expected: usize,
        /// Found count.
        found: usize,
    },
    /// An action index outside `0..n_actions`.
    #[error("action {action} is out of range: there are {n_actions} actions")]
    UnknownAction {
        /// The action asked for.
        action: usize,
        /// Number of actions.
        n_actions: usize,
    },
    /// A session or episode parameter is out of its range.
    #[error("session parameter `{field}`: {reason}")]
    InvalidParams {
        /// The parameter.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The data set does not have the shape this loop needs.
    #[error("the data set does not fit an action-chosen loop: {reason}")]
    NotAnActionSpace {
        /// What is wrong.
        reason: String,
    },
    /// A model and the objects it is used on differ.
    #[error("the model was trained on a different object set than {source_name}: {difference}")]
    DifferentObjects {
        /// Where the other objects come from (e.g. "the test split").
        source_name: String,
        /// The first difference.
        difference: String,
    },
    /// A live hand cannot reach an action of the model.
    #[error(
        "the live hand cannot reach orientation {orientation_deg} deg (wrist range [{min_deg}, {max_deg}] deg)"
    )]
    Unreachable {
        /// The orientation the model needs.
        orientation_deg: f64,
        /// Lower end of the wrist range.
        min_deg: f64,
        /// Upper end of the wrist range.
        max_deg: f64,
    },
    /// A session asked the robot for a move and was given a contact before the
    /// robot said which move it executed.
    #[error(
        "the session asked for a move ({requested:?} classes per axis): report the executed move with `moved` before the next contact"
    )]
    MovePending {
        /// The move the policy requested.
        requested: Vec<i64>,
    },
    /// `moved` was called when no move was requested.
    #[error("no move was requested: `moved` follows a step whose `next_move` is set")]
    NoMoveRequested,
    /// The session has decided every threshold (or reached its contact cap).
    #[error("the session is done after {contacts} contacts: call `reset` to start a new trial")]
    SessionDone {
        /// Contacts used.
        contacts: u32,
    },
    /// An information-gain predictor has no training contact of some class.
    #[error("the information-gain predictor has no training contact of {what}")]
    NoPredictorRows {
        /// The class (or action and object) without contacts.
        what: String,
    },
    /// An environment's backend (simulator, replay, robot driver) failed.
    #[error("the environment failed: {0}")]
    Backend(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// Core vocabulary error.
    #[error(transparent)]
    Core(#[from] abp_core::CoreError),
    /// Measurement model error.
    #[error(transparent)]
    Model(#[from] abp_model::ModelError),
    /// Bayes filter error.
    #[error(transparent)]
    Filter(#[from] abp_filter::FilterError),
    /// Policy error.
    #[error(transparent)]
    Policy(#[from] abp_policy::PolicyError),
    /// Hardware backend error.
    #[error(transparent)]
    Hw(#[from] abp_hw::HwError),
}

impl LoopError {
    /// Wraps any backend error, keeping it as the source.
    pub fn backend(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self::Backend(Box::new(error))
    }
}

/// Result alias of `abp-loop`.
pub type Result<T, E = LoopError> = std::result::Result<T, E>;

/// Errors unless `found == expected`.
pub(crate) fn check_len(what: &str, expected: usize, found: usize) -> Result<()> {
    if found == expected {
        Ok(())
    } else {
        Err(LoopError::LengthMismatch {
            what: what.to_owned(),
            expected,
            found,
        })
    }
}
