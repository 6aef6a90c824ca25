//! The library's error type.

/// Why a SLAM operation was refused.
#[derive(Debug, thiserror::Error)]
pub enum SlamError {
    /// A configuration parameter is out of range.
    #[error("bad parameter `{name}`: {reason}")]
    BadParameter {
        /// The parameter's name, e.g. `"node_distance"`.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A non-finite number where a finite one is needed.
    #[error("non-finite {what}")]
    NotFinite {
        /// What was not finite, e.g. `"odometry pose"`.
        what: String,
    },
    /// A scan whose beam count differs from the first scan's.
    #[error("scan has {got} beams, expected {expected} (beam count changed)")]
    BeamCount {
        /// Beams of the first scan.
        expected: usize,
        /// Beams of this scan.
        got: usize,
    },
    /// Scan geometry that cannot be used (e.g. zero angle increment, no beams).
    #[error("bad scan: {0}")]
    BadScan(String),
    /// A node id that is not in the graph.
    #[error("no node {0} in the pose graph")]
    UnknownNode(usize),
    /// An edge that connects a node to itself or has a non-positive-definite information.
    #[error("bad edge: {0}")]
    BadEdge(String),
    /// The normal equations are singular (e.g. a node with no constraint).
    #[error("the information matrix is not positive definite: {0}")]
    Singular(String),
    /// Maps that cannot be merged (empty, wrong size, mismatched resolution, bad values).
    #[error("bad map: {0}")]
    BadMap(String),
    /// A g2o or map file cannot be parsed.
    #[error("{path}:{line}: {reason}")]
    Parse {
        /// The file (or `"<string>"`).
        path: String,
        /// 1-based line number (0 if not line-based).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A file cannot be read or written.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, SlamError>;

// The parameter checks every crate shares (name first, then the value).
pub(crate) use multibot_core::check::{positive, require as check};

impl From<multibot_core::Invalid> for SlamError {
    fn from(e: multibot_core::Invalid) -> Self {
        SlamError::BadParameter {
            name: e.name,
            reason: e.reason,
        }
    }
}
