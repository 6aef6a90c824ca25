//! Signals shared by the loops, the follower and the tracking simulation.

use serde::{Deserialize, Serialize};

use crate::error::{finite, ControlError};

/// Wraps an angle to [-pi, pi).
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    // rem_euclid can return exactly two_pi for tiny negative inputs.
    if w >= std::f64::consts::PI {
        w - two_pi
    } else {
        w
    }
}

/// A planar pose (map_from_base): position (m) and yaw (rad, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Yaw (rad).
    pub yaw: f64,
}

impl Pose2 {
    /// Error unless all three components are finite.
    pub fn check(&self) -> Result<(), ControlError> {
        finite("pose.x", self.x)?;
        finite("pose.y", self.y)?;
        finite("pose.yaw", self.yaw)
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_stays_in_range_and_keeps_the_direction() {
        for k in -20..=20 {
            let a = k as f64 * 0.7 - 0.3;
            let w = wrap_angle(a);
            assert!((-PI..PI).contains(&w), "{a} -> {w}");
            assert!((w.sin() - a.sin()).abs() < 1e-9 && (w.cos() - a.cos()).abs() < 1e-9);
        }
        assert_eq!(wrap_angle(PI), -PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!(wrap_angle(-1e-18) <= 0.0);
    }
}
