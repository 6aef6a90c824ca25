//! The library's error type.

use std::path::PathBuf;

/// Everything the learners, the agents, the training loop and the checkpoints can refuse.
#[derive(Debug, thiserror::Error)]
pub enum LearningError {
    /// A configuration value is impossible; `name` is the parameter's path
    /// (e.g. `learner.lambda`).
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter path.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An input value is NaN or infinite.
    #[error("input `{what}` is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A feature set or vector has the wrong size.
    #[error("size mismatch in `{what}`: expected {expected}, got {got}")]
    SizeMismatch {
        /// What was sized wrongly.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Size received.
        got: usize,
    },
    /// An action index outside the action set.
    #[error("action {action} out of range (have {actions})")]
    BadAction {
        /// The refused index.
        action: usize,
        /// Number of actions.
        actions: usize,
    },
    /// The operation needs a learning agent but the agent's brain does not learn.
    #[error("agent brain `{brain}` has no learner")]
    NoLearner {
        /// The brain kind.
        brain: &'static str,
    },
    /// The game arena refused a command.
    #[error("game: {0}")]
    Game(String),
    /// A policy file could not be read or written.
    #[error("policy file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A policy file exists but is not a valid checkpoint (bad magic, checksum, truncation).
    #[error("policy file {path} is corrupt: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A policy file of a format version this build does not read.
    #[error("policy file {path} has format version {found}, this build reads {supported}")]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, LearningError>;

/// An `InvalidParameter` error.
pub(crate) fn invalid(name: &str, reason: impl Into<String>) -> LearningError {
    LearningError::InvalidParameter {
        name: name.to_string(),
        reason: reason.into(),
    }
}

// The parameter checks every crate shares (name first, then the value).
pub(crate) use multibot_core::check::{in_range as check_range, positive as check_positive};

impl From<multibot_core::Invalid> for LearningError {
    fn from(e: multibot_core::Invalid) -> Self {
        invalid(&e.name, e.reason)
    }
}
