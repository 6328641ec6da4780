//! The error type of `abp-hw`: what a hardware backend (real or simulated) can report.

use abp_core::CoreError;

/// A driver's own error (an I/O error, a fieldbus or ROS error, ...), kept as
/// the `source()` of an [`HwError`] so that the chain reaches the caller.
/// Cheap to clone (shared); two are equal when they are the same error value.
#[derive(Debug, Clone)]
pub struct DriverError(std::sync::Arc<dyn std::error::Error + Send + Sync>);

impl DriverError {
    /// Wraps a driver's error.
    pub fn new(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self(std::sync::Arc::new(error))
    }
}

impl std::fmt::Display for DriverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for DriverError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.0)
    }
}

impl PartialEq for DriverError {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Errors raised by tappers, hands, object changers and data-collection protocols.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HwError {
    /// A move target lies outside the workspace on one axis (values in mm).
    /// The backend did not move.
    #[error("axis `{axis}`: target {requested} mm is outside [{min}, {max}] mm")]
    OutOfRange {
        /// Axis name, e.g. `"x"`.
        axis: String,
        /// Requested coordinate in mm (may be non-finite).
        requested: f64,
        /// Lowest reachable coordinate in mm.
        min: f64,
        /// Highest reachable coordinate in mm.
        max: f64,
    },
    /// A wrist orientation outside the reachable range (values in degrees).
    /// The wrist did not move.
    #[error("wrist orientation {requested_deg} deg is outside [{min_deg}, {max_deg}] deg")]
    WristOutOfRange {
        /// Requested orientation in degrees (may be non-finite).
        requested_deg: f64,
        /// Lowest reachable orientation in degrees.
        min_deg: f64,
        /// Highest reachable orientation in degrees.
        max_deg: f64,
    },
    /// A position has a different number of axes than the workspace.
    #[error("position has {found} axes but the workspace has {expected}")]
    AxisMismatch {
        /// Axes of the workspace.
        expected: usize,
        /// Axes of the position given.
        found: usize,
    },
    /// A workspace or wrist range is malformed.
    #[error("workspace axis `{axis}`: {reason}")]
    InvalidWorkspace {
        /// Offending axis.
        axis: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The device did not answer in time.
    #[error("device `{device}` timed out after {after_ms} ms")]
    Timeout {
        /// Device name.
        device: String,
        /// Time waited, in milliseconds.
        after_ms: u64,
        /// The driver's own error, when it gave one (kept as the source).
        #[source]
        cause: Option<DriverError>,
    },
    /// The device is not connected (or the link dropped).
    #[error("device `{device}` is disconnected")]
    Disconnected {
        /// Device name.
        device: String,
        /// The driver's own error (socket, serial port, fieldbus), kept as the source.
        #[source]
        cause: Option<DriverError>,
    },
    /// Any other failure of a driver, with the driver's own error as the source.
    #[error("device `{device}`: {what}")]
    Driver {
        /// Device name.
        device: String,
        /// What the backend was doing, e.g. "reading the taxels".
        what: String,
        /// The driver's own error.
        #[source]
        cause: DriverError,
    },
    /// A hand closed fully without touching anything.
    #[error("device `{device}` closed without detecting a contact")]
    NoContact {
        /// Device name.
        device: String,
    },
    /// A contact of the wrong shape (samples x channels) was produced.
    #[error(
        "contact shape {found_samples}x{found_channels}, expected {expected_samples}x{expected_channels}"
    )]
    ContactShape {
        /// Samples the backend declares.
        expected_samples: usize,
        /// Channels the backend declares.
        expected_channels: usize,
        /// Samples found.
        found_samples: usize,
        /// Channels found.
        found_channels: usize,
    },
    /// An object (identity) index outside the objects a backend or protocol knows.
    #[error("object index {index} is out of range (there are {count})")]
    UnknownObject {
        /// Object index requested.
        index: usize,
        /// Number of objects.
        count: usize,
    },
    /// A replay backend has no recorded contact for the joint class it is at.
    #[error(
        "no recorded contact for joint class {joint_class} (location {location}, identity {identity})"
    )]
    NoRecording {
        /// Joint class index `n = l * N_id + i`.
        joint_class: usize,
        /// Flat location index `l`.
        location: usize,
        /// Identity index `i`.
        identity: usize,
    },
    /// A protocol parameter is unusable (e.g. a step that does not divide the range).
    #[error("protocol field `{field}`: {reason}")]
    InvalidProtocol {
        /// Offending field, e.g. `"axes[0].tap_step_mm"`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A protocol does not fit the class space it is asked to label for.
    #[error(
        "protocol does not match the class space: {what} is {protocol} in the protocol but {space} in the space"
    )]
    SpaceMismatch {
        /// What differs, e.g. `"number of location axes"`.
        what: String,
        /// Value on the protocol side.
        protocol: String,
        /// Value on the class-space side.
        space: String,
    },
    /// A scripted test double was given no contact to replay.
    #[error("a scripted {device} needs at least one contact")]
    EmptyScript {
        /// `"tapper"` or `"hand"`.
        device: &'static str,
    },
    /// A lower-level error from `abp-core` (bad contact values, bad class index).
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// Result alias of `abp-hw`.
pub type Result<T, E = HwError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error;

    #[test]
    fn driver_errors_keep_their_source_chain() {
        let io = std::io::Error::new(std::io::ErrorKind::ConnectionReset, "link reset by peer");
        let e = HwError::Disconnected {
            device: "ur5".into(),
            cause: Some(DriverError::new(io)),
        };
        assert_eq!(e.to_string(), "device `ur5` is disconnected");
        let mut chain = Vec::new();
        let mut next = e.source();
        while let Some(s) = next {
            chain.push(s.to_string());
            next = s.source();
        }
        assert!(chain.iter().any(|m| m == "link reset by peer"), "{chain:?}");
        assert_eq!(e.clone(), e);
        let timeout = HwError::Timeout {
            device: "skin".into(),
            after_ms: 50,
            cause: None,
        };
        assert!(timeout.source().is_none());
        assert!(timeout.to_string().contains("`skin` timed out after 50 ms"));
    }
}
