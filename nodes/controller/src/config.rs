//! Parameters of the controller node (every field is a ROS parameter).

use multibot_control::nav::{
    GlobalPlannerConfig, LocalCostmapConfig, LocalPlannerConfig, NavigatorConfig, RecoveryConfig,
    SafetyConfig, TeamConfig,
};
use multibot_control::{ControllerKind, FollowerConfig, WheelLoopConfig};
use multibot_ros::{require, require_namespace_names, ArrayKind, Invalid, NodeConfig};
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
    /// What follows the plan: `dwa` (the team navigation layer: local costmap, dynamic
    /// window planner, safety layer, recoveries, right of way; `multibot_control::nav`) or
    /// `pure_pursuit` (the follower above, which stops for nothing).
    pub local_planner: String,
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
        let f = FollowerConfig::default();
        let l = WheelLoopConfig::default();
        let n = NavigatorConfig::default();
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
            local_planner: "dwa".into(),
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

    /// Whether the navigation layer follows the plan.
    pub fn dwa(&self) -> bool {
        self.local_planner == "dwa"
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
                slow_down_distance: self.slow_down_distance,
                max_yaw_rate: self.planner.max_yaw_rate,
                rotate_in_place_angle: self.rotate_in_place_angle,
            },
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

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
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
                name: param.into(),
                reason: text,
            }
        };
        self.loops().validate().map_err(named)?;
        self.follower().validate().map_err(named)?;
        require(
            ["dwa", "pure_pursuit"].contains(&self.local_planner.as_str()),
            "local_planner",
            "must be dwa or pure_pursuit",
        )?;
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
        nav.validate().map_err(named)?;
        Ok(())
    }

    fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
        vec![("team", ArrayKind::String)]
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

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_controller", "/**/controller");
