//! Parameters of the controller node (every field is a ROS parameter).

use multibot_control::nav::{
    GlobalPlannerConfig, LocalCostmapConfig, LocalPlannerConfig, NavigatorConfig, RecoveryConfig,
    SafetyConfig, TeamConfig,
};
use multibot_control::{ControllerKind, FollowerConfig, WheelLoopConfig};
use multibot_ros::{require, require_namespace_names, ArrayKind, Invalid, NodeConfig};
use serde::{Deserialize, Serialize};

/// What the node publishes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// `wheel_effort` through the torque loops (the simulator's dynamic drive).
    Dynamic,
    /// The references as `cmd_vel` (the simulator's kinematic drive, a real base's driver).
    Kinematic,
}

/// The message type of `pose_topic`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseType {
    /// nav_msgs/Odometry.
    Odometry,
    /// geometry_msgs/PoseWithCovarianceStamped.
    PoseWithCovariance,
}

/// What follows the plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LocalPlannerKind {
    /// The team navigation layer (`multibot_control::nav`).
    Dwa,
    /// The pure-pursuit follower alone.
    PurePursuit,
}

impl std::fmt::Display for Mode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Mode::Dynamic => "dynamic",
            Mode::Kinematic => "kinematic",
        })
    }
}

/// Controller node configuration; follower and loop defaults are those of
/// `multibot-control` (documented there). The enums are parameters by their snake_case
/// names (`controller:=smc`, `local_planner:=pure_pursuit`); an unknown name is refused
/// with the names it may take.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Torque controller family for both loops: `sfsmnn` (the paper's), `smc` or `pid`.
    pub controller: ControllerKind,
    /// `dynamic`: publish `wheel_effort` through the torque loops (the simulator's dynamic
    /// drive); `kinematic`: publish the follower's references as `cmd_vel`.
    pub mode: Mode,
    /// Where the pose comes from: `odom` (the odometry's own pose, odom frame), or a
    /// topic of type `pose_type` (e.g. `rtls/pose`, `coop/pose`, `slam/pose`).
    pub pose_topic: String,
    /// `odometry` (nav_msgs/Odometry) or `pose_with_covariance`
    /// (geometry_msgs/PoseWithCovarianceStamped); ignored when `pose_topic` is `odom`.
    pub pose_type: PoseType,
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
    // Its slow-down distance and turn-in-place angle also shape `dwa`'s carrot, and its
    // yaw-rate limit bounds the teleop references.
    /// `pure_pursuit`: the path follower.
    pub follower: FollowerConfig,
    /// What follows the plan: `dwa` (the team navigation layer: local costmap, dynamic
    /// window planner, safety layer, recoveries, right of way; `multibot_control::nav`) or
    /// `pure_pursuit` (the follower above, which stops for nothing).
    pub local_planner: LocalPlannerKind,
    /// Teammates' namespaces (e.g. `[robot2, robot3]`): their `nav/status` is read for the
    /// local costmap and the right of way (`dwa` only).
    pub team: Vec<String>,
    /// The global (team) map for the local costmap's static layer; empty: none.
    pub map_topic: String,
    /// The laser's mount ahead of `base_link` (m); 0.1 (the simulator's `N/laser`).
    pub laser_offset_x: f64,
    /// Footprint radius (m); 0.18 (the simulator's robots).
    pub robot_radius: f64,
    /// `dwa`: the carrot's distance ahead on the plan (m); 0.8.
    pub carrot_distance: f64,
    /// `dwa`: arrival radius around the plan's end (m); 0.2.
    pub arrival_tolerance: f64,
    /// `dwa`: the rolling local costmap.
    pub costmap: LocalCostmapConfig,
    /// `dwa`: the dynamic-window planner (speed and acceleration limits, critics).
    pub planner: LocalPlannerConfig,
    /// `dwa`: the safety layer on the raw laser points.
    pub safety: SafetyConfig,
    /// `dwa`: right of way between teammates.
    pub coordination: TeamConfig,
    /// `dwa`: progress checking and recoveries.
    pub recovery: RecoveryConfig,
    /// The global planner that turns a `goal_pose` into a plan on the map of `map_topic`.
    pub global_planner: GlobalPlannerConfig,
}

impl Default for Config {
    fn default() -> Self {
        let l = WheelLoopConfig::default();
        let n = NavigatorConfig::default();
        Config {
            controller: ControllerKind::Sfsmnn,
            mode: Mode::Dynamic,
            pose_topic: "odom".into(),
            pose_type: PoseType::Odometry,
            feedback_timeout: 0.5,
            reference_timeout: 0.5,
            pose_jump: 1.0,
            effort_limit: l.effort_limit,
            max_reference_accel: l.max_reference_accel,
            follower: FollowerConfig::default(),
            local_planner: LocalPlannerKind::Dwa,
            team: vec![],
            map_topic: String::new(),
            laser_offset_x: 0.1,
            robot_radius: n.robot_radius,
            carrot_distance: n.follower.lookahead,
            arrival_tolerance: n.follower.goal_tolerance,
            costmap: n.costmap,
            planner: n.planner,
            safety: n.safety,
            coordination: n.team,
            recovery: n.recovery,
            global_planner: GlobalPlannerConfig::default(),
        }
    }
}

impl Config {
    /// The loops' configuration.
    pub fn loops(&self) -> WheelLoopConfig {
        WheelLoopConfig {
            effort_limit: self.effort_limit,
            max_reference_accel: self.max_reference_accel,
            ..WheelLoopConfig::for_kind(self.controller)
        }
    }

    /// Whether the navigation layer follows the plan.
    pub fn dwa(&self) -> bool {
        self.local_planner == LocalPlannerKind::Dwa
    }

    /// The navigation layer's configuration.
    pub fn navigator(&self) -> NavigatorConfig {
        NavigatorConfig {
            robot_radius: self.robot_radius,
            costmap: self.costmap.clone(),
            planner: self.planner.clone(),
            safety: self.safety.clone(),
            team: self.coordination.clone(),
            recovery: self.recovery.clone(),
            follower: FollowerConfig {
                lookahead: self.carrot_distance,
                goal_tolerance: self.arrival_tolerance,
                max_speed: self.planner.max_speed,
                min_speed: self.planner.min_speed,
                slow_down_distance: self.follower.slow_down_distance,
                max_yaw_rate: self.planner.max_yaw_rate,
                rotate_in_place_angle: self.follower.rotate_in_place_angle,
            },
        }
    }
}

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
    fn validate(&self) -> Result<(), Invalid> {
        require(
            !self.pose_topic.is_empty(),
            "pose_topic",
            "must not be empty",
        )?;
        for (name, v) in [
            ("feedback_timeout", self.feedback_timeout),
            ("reference_timeout", self.reference_timeout),
            ("pose_jump", self.pose_jump),
        ] {
            require(v > 0.0 && v.is_finite(), name, "must be a positive number")?;
        }
        // Each section's own check names its field: prefix the section.
        let section = |prefix: &'static str| {
            move |e: multibot_control::ControlError| match e {
                multibot_control::ControlError::InvalidParameter { name, reason } => Invalid {
                    name: format!("{prefix}.{name}"),
                    reason,
                },
                e => Invalid {
                    name: prefix.into(),
                    reason: e.to_string(),
                },
            }
        };
        // The loops' two node-level fields are flat: their checks name them as they are.
        self.loops().validate().map_err(|e| match e {
            multibot_control::ControlError::InvalidParameter { name, reason } => {
                Invalid { name, reason }
            }
            e => Invalid {
                name: "controller".into(),
                reason: e.to_string(),
            },
        })?;
        self.follower.validate().map_err(section("follower"))?;
        require_namespace_names(&self.team, "team")?;
        for (name, v) in [
            ("laser_offset_x", self.laser_offset_x),
            ("robot_radius", self.robot_radius),
            ("carrot_distance", self.carrot_distance),
            ("arrival_tolerance", self.arrival_tolerance),
        ] {
            require(
                v.is_finite() && (v > 0.0 || name == "laser_offset_x"),
                name,
                "must be a positive number",
            )?;
        }
        let nav = self.navigator();
        nav.costmap.validate().map_err(section("costmap"))?;
        let mut planner = nav.planner.clone();
        planner.robot_radius = self.robot_radius;
        planner.validate().map_err(section("planner"))?;
        let mut safety = nav.safety.clone();
        safety.robot_radius = self.robot_radius;
        safety.validate().map_err(section("safety"))?;
        nav.team.validate().map_err(section("coordination"))?;
        nav.recovery.validate().map_err(section("recovery"))?;
        self.global_planner
            .validate()
            .map_err(section("global_planner"))?;
        // The navigator's own follower is built from flat and sectioned names.
        nav.follower.validate().map_err(|e| match e {
            multibot_control::ControlError::InvalidParameter { name, reason } => Invalid {
                name: match name.as_str() {
                    "lookahead" => "carrot_distance".into(),
                    "goal_tolerance" => "arrival_tolerance".into(),
                    "max_speed" | "min_speed" | "max_yaw_rate" => format!("planner.{name}"),
                    other => format!("follower.{other}"),
                },
                reason,
            },
            e => Invalid {
                name: "carrot_distance".into(),
                reason: e.to_string(),
            },
        })?;
        nav.validate().map_err(section("navigator"))?;
        Ok(())
    }

    fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
        vec![("team", ArrayKind::String)]
    }
}

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_controller", "/**/controller");
