//! The library's error type.

use thiserror::Error;

/// Why an exploration call failed.
#[derive(Debug, Error)]
pub enum ExploreError {
    /// A configuration value is out of range.
    #[error("bad parameter `{name}`: {reason}")]
    BadParameter {
        /// The parameter's name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An input had the wrong size.
    #[error("bad size of {what}: expected {expected}, got {got}")]
    BadSize {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An input held NaN or infinity, or a probability outside [0, 1].
    #[error("invalid value in {what}")]
    NotFinite {
        /// Which input.
        what: &'static str,
    },
    /// A covariance that is not symmetric positive definite.
    #[error("covariance of {what} is not symmetric positive definite")]
    BadCovariance {
        /// Which covariance.
        what: &'static str,
    },
    /// The pose-graph library refused a prediction graph.
    #[error("pose graph: {0}")]
    Slam(#[from] multibot_slam::SlamError),
    /// The simulator refused a scenario (bench and tests only).
    #[error("simulator: {0}")]
    Sim(String),
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, ExploreError>;

// The parameter checks every crate shares (name first, then the value).
pub(crate) use multibot_core::check::{positive, require as check};

impl From<multibot_core::Invalid> for ExploreError {
    fn from(e: multibot_core::Invalid) -> Self {
        ExploreError::BadParameter {
            name: e.name,
            reason: e.reason,
        }
    }
}
