//! Errors of the glue library.

/// Why a node could not start or an operation failed.
#[derive(Debug, thiserror::Error)]
pub enum GlueError {
    /// A malformed ROS command line.
    #[error("bad ROS arguments: {0}")]
    Args(String),
    /// A params file that cannot be read or parsed, or an unknown parameter.
    #[error("{0}")]
    Params(String),
    /// A parameter value that is refused.
    #[error("{0}")]
    Invalid(#[from] crate::params::Invalid),
    /// A bad environment variable (`ROS_DOMAIN_ID`, `ROS_AUTOMATIC_DISCOVERY_RANGE`).
    #[error("environment: {0}")]
    Env(String),
    /// A topic, service or node name that ROS does not accept.
    #[error("bad name '{name}': {reason}")]
    Name { name: String, reason: String },
    /// DDS entity creation failed.
    #[error("DDS: {0}")]
    Dds(String),
}

impl From<ros2_client::CreateError> for GlueError {
    fn from(e: ros2_client::CreateError) -> Self {
        GlueError::Dds(format!("{e:?}"))
    }
}
