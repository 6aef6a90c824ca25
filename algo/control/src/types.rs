//! Signals shared by the loops, the follower and the tracking simulation.

use serde::{Deserialize, Serialize};

use crate::error::{finite, ControlError};

/// Angles wrap to (-pi, pi], the stack's one convention (`multibot_core::angle`).
pub use multibot_core::wrap_angle;

/// The stack's planar pose (`multibot_core::pose`); here `map_from_base`: position (m) and
/// heading `theta` (rad, counter-clockwise from +x).
pub use multibot_core::Pose2;

/// Error unless all three components of a pose are finite.
pub fn check_pose(pose: &Pose2) -> Result<(), ControlError> {
    finite("pose.x", pose.x)?;
    finite("pose.y", pose.y)?;
    finite("pose.theta", pose.theta)
}

/// What the torque loops track: a forward speed, an azimuth and the azimuth's rate
/// (feed-forward for the azimuth error rate).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MotionReference {
    /// Reference forward speed (m/s).
    pub v: f64,
    /// Reference azimuth (rad; wrapped internally).
    pub azimuth: f64,
    /// Reference yaw rate (rad/s); the azimuth error rate is `yaw_rate_measured - yaw_rate`.
    pub yaw_rate: f64,
}

impl MotionReference {
    /// Error unless all components are finite.
    pub fn check(&self) -> Result<(), ControlError> {
        finite("reference.v", self.v)?;
        finite("reference.azimuth", self.azimuth)?;
        finite("reference.yaw_rate", self.yaw_rate)
    }
}

/// Measured motion (from odometry or a pose estimate).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Feedback {
    /// Forward speed (m/s).
    pub v: f64,
    /// Yaw rate (rad/s).
    pub yaw_rate: f64,
    /// Azimuth (rad).
    pub azimuth: f64,
}

impl Feedback {
    /// Error unless all components are finite.
    pub fn check(&self) -> Result<(), ControlError> {
        finite("feedback.v", self.v)?;
        finite("feedback.yaw_rate", self.yaw_rate)?;
        finite("feedback.azimuth", self.azimuth)
    }
}

/// Wheel torque commands (N m, as the simulator's `wheel_effort [right, left]`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WheelEffort {
    /// Right wheel (N m).
    pub right: f64,
    /// Left wheel (N m).
    pub left: f64,
}

impl WheelEffort {
    /// As `[right, left]`, the order of `multibot_sim::dynamics::step`.
    pub fn as_array(&self) -> [f64; 2] {
        [self.right, self.left]
    }
}
