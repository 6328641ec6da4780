//! The error type of `abp-py` and its mapping onto the Python exception `abp.AbpError`.

use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

pyo3::create_exception!(
    abp,
    AbpError,
    PyValueError,
    "Every error abp raises: a bad argument, a bad file, a failed computation.\n\nA subclass of `ValueError`; the message is the Rust error's message."
);

/// What went wrong in a call from Python. Every variant becomes an [`AbpError`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PyAbpError {
    /// An argument the caller gave is unusable (wrong type, shape, dtype or value).
    #[error("`{argument}`: {reason}")]
    Argument {
        /// The argument's Python name, e.g. `"tap"`.
        argument: String,
        /// What is wrong with it.
        reason: String,
    },
    /// From the shared vocabulary (class spaces, contacts, moves).
    #[error(transparent)]
    Core(#[from] abp_core::CoreError),
    /// From reading, checking or writing a dataset.
    #[error(transparent)]
    Data(#[from] abp_data::DataError),
    /// From training, scoring, saving or loading a histogram model.
    #[error(transparent)]
    Model(#[from] abp_model::ModelError),
    /// From the Bayes filter.
    #[error(transparent)]
    Filter(#[from] abp_filter::FilterError),
    /// From a sweep.
    #[error(transparent)]
    Experiment(#[from] abp_experiment::ExperimentError),
}

impl PyAbpError {
    /// An [`PyAbpError::Argument`] naming `argument`.
    pub(crate) fn arg(argument: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Argument {
            argument: argument.into(),
            reason: reason.into(),
        }
    }
}

impl From<PyAbpError> for PyErr {
    fn from(err: PyAbpError) -> Self {
        // The full chain, so a wrapped cause (e.g. an io error) is not lost.
        let mut text = err.to_string();
        let mut source = std::error::Error::source(&err);
        while let Some(s) = source {
            let part = s.to_string();
            if !text.contains(&part) {
                text.push_str(": ");
                text.push_str(&part);
            }
            source = s.source();
        }
        AbpError::new_err(text)
    }
}

/// Result alias of `abp-py`.
pub type Result<T, E = PyAbpError> = std::result::Result<T, E>;
