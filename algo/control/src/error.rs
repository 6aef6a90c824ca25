//! The library's error type.

/// Everything the controllers, the follower and the tracking simulation can refuse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A configuration value is impossible; `name` is the parameter's path (e.g.
    /// `azimuth.sfsmnn.slope`).
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter path.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An input signal is NaN or infinite.
    #[error("input `{what}` is not finite")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
    },
    /// The time step is not a finite positive number.
    #[error("time step must be finite and positive, got {dt}")]
    InvalidTimeStep {
        /// The refused step (s).
        dt: f64,
    },
    /// A path with no points.
    #[error("the path is empty")]
    EmptyPath,
    /// A path point with a NaN or infinite coordinate.
    #[error("path point {index} is not finite")]
    NonFinitePoint {
        /// Index of the first bad point.
        index: usize,
    },
    /// The simulated plant refused its parameters.
    #[error("plant: {0}")]
    Plant(String),
}

/// Shorthand for a parameter error.
pub(crate) fn invalid(name: impl Into<String>, reason: impl Into<String>) -> ControlError {
    ControlError::InvalidParameter {
        name: name.into(),
        reason: reason.into(),
    }
}

// The parameter checks every crate shares (name first, then the value).
pub(crate) use multibot_core::check::{non_negative, positive};

impl From<multibot_core::Invalid> for ControlError {
    fn from(e: multibot_core::Invalid) -> Self {
        invalid(e.name, e.reason)
    }
}

/// Prefixes the parameter path of an `InvalidParameter` error with `prefix.`.
pub(crate) fn prefixed(prefix: &str, e: ControlError) -> ControlError {
    match e {
        ControlError::InvalidParameter { name, reason } => ControlError::InvalidParameter {
            name: format!("{prefix}.{name}"),
            reason,
        },
        other => other,
    }
}

/// `Ok` when `dt` is a usable time step.
pub(crate) fn check_dt(dt: f64) -> Result<(), ControlError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(ControlError::InvalidTimeStep { dt })
    }
}

/// `Ok` when `v` is finite, else a `NonFiniteInput` naming `what`.
pub(crate) fn finite(what: &'static str, v: f64) -> Result<(), ControlError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ControlError::NonFiniteInput { what })
    }
}
