//! Parameters of the SLAM node (every field is a ROS parameter).

use multibot_ros::{require, Invalid, NodeConfig};
use multibot_slam::{MapConfig, OdometryNoiseModel, SlamConfig};
use serde::{Deserialize, Serialize};

/// SLAM node configuration; algorithm defaults are those of `multibot-slam`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Publish `map -> <odom frame>` on /tf (only one node per robot may).
    pub tf_authority: bool,
    /// The map frame.
    pub map_frame: String,
    /// A new pose node every this many metres or radians of motion.
    pub node_distance: f64,
    pub node_angle: f64,
    /// Laser mount in the base frame (m, m, rad); the simulator's default mount is x = 0.1.
    pub laser_x: f64,
    pub laser_y: f64,
    pub laser_yaw: f64,
    /// Map pose of the robot at the first scan (m, m, rad), as slam_toolbox's
    /// `map_start_pose`: 0 puts the map frame at the start pose; the start pose in the
    /// world's frame makes the map line up with the world's.
    pub initial_x: f64,
    pub initial_y: f64,
    pub initial_yaw: f64,
    /// Occupancy grid cell size (m).
    pub map_resolution: f64,
    /// `map` is re-rendered from the optimised poses at most this often (s, message time).
    pub map_interval: f64,
    /// `slam/pose_graph` (poses with marginals) at most this often (s, message time).
    pub graph_interval: f64,
    /// Odometry steps larger than this between two messages are jumps: reported, not applied (m).
    pub max_odometry_jump: f64,
    /// The wheel odometry's noise as the SLAM models it: x/y error standard deviation after
    /// 1 m (m). Set it to the robot's (the simulator's `odom_translation_stddev_per_m`): a
    /// model more confident than the odometry pulls laser matches towards the wheels and
    /// refuses true loop closures as inconsistent. 0.05, the spec's.
    pub odom_translation_stddev_per_m: f64,
    /// Heading error standard deviation after 45 degrees turned (deg), as
    /// `odom_translation_stddev_per_m`; the simulator's `odom_rotation_stddev_per_45deg`. 1.
    pub odom_rotation_stddev_per_45deg: f64,
    /// Map file (path without extension) written at shutdown and by `save_map` with an
    /// empty path; empty: no save at shutdown.
    pub map_file: String,
    /// Directory `save_map` requests write in: a request names a file relative to it (no
    /// absolute path, no `..`, at most 200 bytes; `multibot_files::name_inside`). Empty:
    /// the directory of `map_file` if that is set, else the working directory.
    pub map_dir: String,
    /// State file (the pose graph with every key scan, `multibot_slam::Slam::save_state`):
    /// written atomically every `autosave_period`, at shutdown and by `slam/save_state`;
    /// empty: no state kept.
    pub state_file: String,
    /// Autosave period of `state_file` (s of message time); 0: only at shutdown and on
    /// request. 5.
    pub autosave_period: f64,
    /// At start-up, go on from `state_file` when it exists, so that a restarted node keeps
    /// its map (a damaged file is set aside as `<state_file>.damaged` and the node starts a
    /// new map). false.
    pub resume: bool,
    /// Scans that may wait for the odometry of their stamp (`multibot_slam::OdometryGate`);
    /// beyond this many the oldest is used with the newest odometry. 0: no waiting.
    pub odom_wait_scans: u32,
}

impl Default for Config {
    fn default() -> Self {
        let s = SlamConfig::default();
        Config {
            tf_authority: true,
            map_frame: "map".into(),
            node_distance: s.node_distance,
            node_angle: s.node_angle,
            laser_x: 0.1,
            laser_y: 0.0,
            laser_yaw: 0.0,
            initial_x: 0.0,
            initial_y: 0.0,
            initial_yaw: 0.0,
            map_resolution: MapConfig::default().resolution,
            map_interval: 2.0,
            graph_interval: 2.0,
            max_odometry_jump: s.max_odometry_jump,
            odom_translation_stddev_per_m: s.odometry_noise.translation_stddev_per_m,
            odom_rotation_stddev_per_45deg: s.odometry_noise.rotation_stddev_per_45deg.to_degrees(),
            map_file: String::new(),
            map_dir: String::new(),
            odom_wait_scans: 3,
            state_file: String::new(),
            autosave_period: 5.0,
            resume: false,
        }
    }
}

impl Config {
    /// The directory `save_map` requests write in (see `map_dir`).
    pub fn save_dir(&self) -> std::path::PathBuf {
        if !self.map_dir.is_empty() {
            return self.map_dir.clone().into();
        }
        std::path::Path::new(&self.map_file)
            .parent()
            .filter(|p| !self.map_file.is_empty() && !p.as_os_str().is_empty())
            .map(|p| p.to_path_buf())
            .unwrap_or_else(|| ".".into())
    }

    /// The SLAM configuration.
    pub fn slam(&self) -> SlamConfig {
        SlamConfig {
            node_distance: self.node_distance,
            node_angle: self.node_angle,
            base_from_laser: multibot_slam::se2::pose(self.laser_x, self.laser_y, self.laser_yaw),
            max_odometry_jump: self.max_odometry_jump,
            odometry_noise: OdometryNoiseModel {
                translation_stddev_per_m: self.odom_translation_stddev_per_m,
                rotation_stddev_per_45deg: self.odom_rotation_stddev_per_45deg.to_radians(),
                ..OdometryNoiseModel::default()
            },
            initial_pose: multibot_slam::se2::pose(
                self.initial_x,
                self.initial_y,
                self.initial_yaw,
            ),
            ..SlamConfig::default()
        }
    }

    /// The map rendering configuration.
    pub fn map(&self) -> MapConfig {
        MapConfig {
            resolution: self.map_resolution,
            ..MapConfig::default()
        }
    }
}

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
    fn validate(&self) -> Result<(), Invalid> {
        require(!self.map_frame.is_empty(), "map_frame", "must not be empty")?;
        require(
            self.autosave_period >= 0.0 && self.autosave_period.is_finite(),
            "autosave_period",
            "must be >= 0 s (0: only at shutdown and on request)",
        )?;
        require(
            !self.resume || !self.state_file.is_empty(),
            "resume",
            "needs state_file",
        )?;
        require(
            self.odom_wait_scans <= 100,
            "odom_wait_scans",
            "must be at most 100",
        )?;
        for (name, v) in [
            ("node_distance", self.node_distance),
            ("node_angle", self.node_angle),
            ("map_resolution", self.map_resolution),
            ("map_interval", self.map_interval),
            ("graph_interval", self.graph_interval),
            ("max_odometry_jump", self.max_odometry_jump),
            (
                "odom_translation_stddev_per_m",
                self.odom_translation_stddev_per_m,
            ),
            (
                "odom_rotation_stddev_per_45deg",
                self.odom_rotation_stddev_per_45deg,
            ),
        ] {
            require(v > 0.0 && v.is_finite(), name, "must be a positive number")?;
        }
        for (name, v) in [
            ("laser_x", self.laser_x),
            ("laser_y", self.laser_y),
            ("laser_yaw", self.laser_yaw),
            ("initial_x", self.initial_x),
            ("initial_y", self.initial_y),
            ("initial_yaw", self.initial_yaw),
        ] {
            require(v.is_finite(), name, "must be finite")?;
        }
        let named = |e: multibot_slam::SlamError| Invalid {
            name: "slam".into(),
            reason: e.to_string(),
        };
        self.slam().validate().map_err(named)?;
        self.map().validate().map_err(named)
    }
}

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_slam", "/**/slam");
