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
    /// A count parameter is outside its range (e.g. no actions at all).
    #[error("`{name}` is {value}; it must be {range}")]
    InvalidCount {
        /// Parameter name (e.g. `"n_actions"`, `"max_hypotheses"`).
        name: &'static str,
        /// The value given.
        value: usize,
        /// The valid range, in words.
        range: &'static str,
    },
    /// An initial exploration sequence has more entries than there are actions.
    #[error(
        "the initial exploration has {len} actions but only {n_actions} actions exist; each action may appear once"
    )]
    InitialExplorationTooLong {
        /// Number of entries in the initial exploration.
        len: usize,
        /// Number of actions available.
        n_actions: usize,
    },
    /// An action index names no action.
    #[error("{what} names action {action}, but the actions are 0..{n_actions}")]
    UnknownAction {
        /// Where the index came from (e.g. `"initial exploration"`, `"observed action"`).
        what: &'static str,
        /// The index given.
        action: usize,
        /// Number of actions available.
        n_actions: usize,
    },
    /// An initial exploration names the same action twice.
    #[error("the initial exploration names action {action} twice (positions {first} and {second})")]
    RepeatedAction {
        /// The repeated action.
        action: usize,
        /// Its first position in the sequence.
        first: usize,
        /// Its second position in the sequence.
        second: usize,
    },
    /// A contact predictor, a row given to it, or a belief given to an
    /// information-gain policy has the wrong size.
    #[error("{what}: expected {expected}, found {found}")]
    PredictorShape {
        /// What was measured (e.g. `"belief classes"`, `"log-likelihood row entries"`).
        what: &'static str,
        /// The size the predictor or policy needs.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// The posterior over a contact's informativeness lost its normaliser
    /// (zero or not finite) after a contact: cannot happen for finite beliefs,
    /// reported instead of a belief that is not normalised.
    #[error(
        "the informativeness posterior has normaliser {value} after contact {contact}; it must be finite and > 0"
    )]
    ReliabilityNormaliser {
        /// The contact of the trial (0-based) whose update lost the normaliser.
        contact: usize,
        /// The normaliser found.
        value: f64,
    },
    /// A row given to a contact predictor names an action or class it does not have.
    #[error("predicted {what} {index} is out of range 0..{count}")]
    PredictorIndex {
        /// `"action"` or `"class"`.
        what: &'static str,
        /// The index given.
        index: usize,
        /// Number of actions or classes of the predictor.
        count: usize,
    },
    /// A predicted log-likelihood row holds a NaN or infinite entry.
    #[error(
        "predicted log-likelihood row of action {action}, class {class} has entry {index} = {value}; entries must be finite"
    )]
    NonFinitePrediction {
        /// Action of the row.
        action: usize,
        /// Hypothesis class of the row.
        class: usize,
        /// Entry (belief class) of the first offending value.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A contact predictor has no row for an (action, class) pair.
    #[error("the contact predictor has no row for action {action}, class {class}")]
    MissingPrediction {
        /// The action without rows.
        action: usize,
        /// The hypothesis class without rows.
        class: usize,
    },
    /// A candidate-target stride is zero.
    #[error("candidate stride on axis `{axis}` is 0; it must be >= 1")]
    InvalidStride {
        /// Axis name.
        axis: String,
    },
    /// A move policy has no candidate move to choose from.
    #[error("no candidate moves: the target list is empty and `stay` is false")]
    NoCandidates,
}

/// Result alias of `abp-policy`.
pub type Result<T, E = PolicyError> = std::result::Result<T, E>;
