//! Parameters of the controller node (every field is a ROS parameter).

use multibot_control::{ControllerKind, FollowerConfig, WheelLoopConfig};
use multibot_ros::{require, Invalid, NodeConfig};
use serde::{Deserialize, Serialize};

/// Controller node configuration; follower and loop defaults are those of
/// `multibot-control` (documented there).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Torque controller family for both loops: `sfsmnn` (the paper's), `smc` or `pid`.
    pub controller: String,
    /// `dynamic`: publish `wheel_effort` through the torque loops (the simulator's dynamic
    /// drive); `kinematic`: publish the follower's references as `cmd_vel`.
    pub mode: String,
    /// Where the pose comes from: `odom` (the odometry's own pose, odom frame), or a
    /// topic of type `pose_type` (e.g. `rtls/pose`, `coop/pose`, `slam/pose`).
    pub pose_topic: String,
    /// `odometry` (nav_msgs/Odometry) or `pose_with_covariance`
    /// (geometry_msgs/PoseWithCovarianceStamped); ignored when `pose_topic` is `odom`.
    pub pose_type: String,
    /// Stop (zero effort) when odometry or the pose is older than this (s of message time
    /// against the node clock).
    pub feedback_timeout: f64,
    /// A `cmd_vel` reference (teleop) is dropped after this long without a new one (s).
    pub reference_timeout: f64,
    /// A pose that jumps further than this between two updates (m) makes the robot hold
    /// (zero effort) and the loops restart.
    pub pose_jump: f64,
    /// Wheel effort limit (N m).
    pub effort_limit: f64,
    /// Reference acceleration limit (m/s^2).
    pub max_reference_accel: f64,
    /// Pure pursuit: lookahead (m), arrival radius (m), cruise and creep speeds (m/s),
    /// slow-down distance (m), yaw-rate limit (rad/s), turn-in-place angle (rad).
    pub lookahead: f64,
    pub goal_tolerance: f64,
    pub max_speed: f64,
    pub min_speed: f64,
    pub slow_down_distance: f64,
    pub max_yaw_rate: f64,
    pub rotate_in_place_angle: f64,
}

impl Default for Config {
    fn default() -> Self {
        let f = FollowerConfig::default();
        let l = WheelLoopConfig::default();
        Config {
            controller: "sfsmnn".into(),
            mode: "dynamic".into(),
            pose_topic: "odom".into(),
            pose_type: "odometry".into(),
            feedback_timeout: 0.5,
            reference_timeout: 0.5,
            pose_jump: 1.0,
            effort_limit: l.effort_limit,
            max_reference_accel: l.max_reference_accel,
            lookahead: f.lookahead,
            goal_tolerance: f.goal_tolerance,
            max_speed: f.max_speed,
            min_speed: f.min_speed,
            slow_down_distance: f.slow_down_distance,
            max_yaw_rate: f.max_yaw_rate,
            rotate_in_place_angle: f.rotate_in_place_angle,
        }
    }
}

impl Config {
    /// The controller family.
    pub fn kind(&self) -> ControllerKind {
        match self.controller.as_str() {
            "smc" => ControllerKind::Smc,
            "pid" => ControllerKind::Pid,
            _ => ControllerKind::Sfsmnn,
        }
    }

    /// The loops' configuration.
    pub fn loops(&self) -> WheelLoopConfig {
        WheelLoopConfig {
            effort_limit: self.effort_limit,
            max_reference_accel: self.max_reference_accel,
            ..WheelLoopConfig::for_kind(self.kind())
        }
    }

    /// The follower's configuration.
    pub fn follower(&self) -> FollowerConfig {
        FollowerConfig {
            lookahead: self.lookahead,
            goal_tolerance: self.goal_tolerance,
            max_speed: self.max_speed,
            min_speed: self.min_speed,
            slow_down_distance: self.slow_down_distance,
            max_yaw_rate: self.max_yaw_rate,
            rotate_in_place_angle: self.rotate_in_place_angle,
        }
    }
}

impl NodeConfig for Config {
    fn validate(&self) -> Result<(), Invalid> {
        require(
            ["sfsmnn", "smc", "pid"].contains(&self.controller.as_str()),
            "controller",
            "must be sfsmnn, smc or pid",
        )?;
        require(
            ["dynamic", "kinematic"].contains(&self.mode.as_str()),
            "mode",
            "must be dynamic or kinematic",
        )?;
        require(
            !self.pose_topic.is_empty(),
            "pose_topic",
            "must not be empty",
        )?;
        require(
            ["odometry", "pose_with_covariance"].contains(&self.pose_type.as_str()),
            "pose_type",
            "must be odometry or pose_with_covariance",
        )?;
        for (name, v) in [
            ("feedback_timeout", self.feedback_timeout),
            ("reference_timeout", self.reference_timeout),
            ("pose_jump", self.pose_jump),
        ] {
            require(v > 0.0 && v.is_finite(), name, "must be a positive number")?;
        }
        // The library's checks name the field; map them to our flat names.
        let named = |e: multibot_control::ControlError| {
            let text = e.to_string();
            // The name mentioned first is the refused one ("min_speed: must be <= max_speed").
            let param = Config::default_names()
                .into_iter()
                .filter_map(|n| text.find(n).map(|i| (i, n)))
                .min()
                .map(|(_, n)| n)
                .unwrap_or("controller");
            Invalid {
                param: param.into(),
                reason: text,
            }
        };
        self.loops().validate().map_err(named)?;
        self.follower().validate().map_err(named)?;
        Ok(())
    }
}

impl Config {
    fn default_names() -> Vec<&'static str> {
        vec![
            "effort_limit",
            "max_reference_accel",
            "lookahead",
            "goal_tolerance",
            "max_speed",
            "min_speed",
            "slow_down_distance",
            "max_yaw_rate",
            "rotate_in_place_angle",
        ]
    }
}
