//! The library's error type.

/// Why a configuration, an input or a request was refused. The state of the filter or team
/// is unchanged whenever one of these is returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CoopPfError {
    /// A configuration parameter is out of range.
    #[error("bad parameter `{parameter}`: {reason}")]
    BadParameter {
        /// The parameter's name (as in the config struct).
        parameter: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A non-finite (NaN or infinite) number in an input.
    #[error("non-finite {what}")]
    NotFinite {
        /// Which input.
        what: String,
    },
    /// A standard deviation or covariance that is negative, zero where it must be positive,
    /// or not symmetric positive semi-definite.
    #[error("bad uncertainty in {what}: {reason}")]
    BadUncertainty {
        /// Which input.
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// No robot of that id in the team.
    #[error("unknown robot '{0}'")]
    UnknownRobot(String),
    /// A robot of that id is already in the team.
    #[error("robot '{0}' is already in the team")]
    DuplicateRobot(String),
    /// The observer has no usable pose (a high-level robot without a pose estimate yet, or
    /// one older than the team's `max_pose_age`).
    #[error("observer '{observer}' has no usable pose: {reason}")]
    NoObserverPose {
        /// The observer's id.
        observer: String,
        /// Why not.
        reason: String,
    },
    /// An input stamped before the latest one already applied (beyond the tolerance).
    #[error("stale {what}: stamp {stamp} s is before {latest} s")]
    StaleStamp {
        /// Which input.
        what: String,
        /// Its stamp (s).
        stamp: f64,
        /// The latest stamp already applied (s).
        latest: f64,
    },
    /// An observation this library cannot use (a robot observing itself, two high-level or
    /// two low-level robots).
    #[error("unsupported observation: {0}")]
    Unsupported(String),
    /// The filter has no particles yet (not initialised).
    #[error("filter not initialised")]
    NotInitialised,
}

/// Result with [`CoopPfError`].
pub type Result<T> = std::result::Result<T, CoopPfError>;

/// Checks that every value is finite, naming `what` otherwise.
pub(crate) fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(CoopPfError::NotFinite { what: what.into() })
    }
}
