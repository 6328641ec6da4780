//! The error type of `abp-filter`.

/// Errors raised by the Bayes filter. On any error the belief is left unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FilterError {
    /// A slice has the wrong number of entries for the belief's class space.
    #[error("{what} has {found} entries, expected {expected}")]
    ShapeMismatch {
        /// Which slice (e.g. `"log-likelihood row"`, `"location marginal"`).
        what: &'static str,
        /// Number of entries the class space asks for.
        expected: usize,
        /// Number of entries given.
        found: usize,
    },
    /// A log-likelihood row holds a NaN or infinite entry ([P000 Eq. 2] is always finite).
    #[error("log-likelihood row entry {index} is {value}; log-likelihoods must be finite")]
    NonFiniteLogLikelihood {
        /// Joint class index of the first offending entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A linear likelihood row holds a NaN, infinite or negative entry.
    #[error("likelihood row entry {index} is {value}; likelihoods must be finite and >= 0")]
    InvalidLikelihood {
        /// Joint class index of the first offending entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A probability vector given to build a belief holds a NaN, infinite or negative entry.
    #[error("probability entry {index} is {value}; probabilities must be finite and >= 0")]
    InvalidProbability {
        /// Joint class index of the first offending entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The normaliser of Bayes' rule [P000 Eq. 4] is zero or underflows
    /// (`< f64::MIN_POSITIVE`): no class with belief has any likelihood.
    /// (It is also raised, with an infinite `total_mass`, should the normaliser
    /// ever overflow.)
    #[error(
        "degenerate belief: the normaliser is {total_mass}, so no class with belief has likelihood"
    )]
    DegenerateBelief {
        /// The normaliser `sum_n P(z_t | c_n) P(c_n | z_{1:t-1})` (scaled as the row was given).
        total_mass: f64,
    },
    /// A move has a different number of axes than the belief's location grid.
    #[error("move has {found} axes but the belief's location grid has {expected}")]
    MoveAxes {
        /// Number of location axes of the belief.
        expected: usize,
        /// Number of axes of the move.
        found: usize,
    },
}

/// Result alias of `abp-filter`.
pub type Result<T, E = FilterError> = std::result::Result<T, E>;
