//! Parameters of the simulator node. Robots are configured by parallel arrays (ROS
//! parameters are flat): `robots[i]` with `robot_x[i]`, `robot_y[i]`, `robot_yaw[i]`,
//! `robot_drive[i]`, `high_level[i]`; empty pose arrays take the world's spawn poses.

use multibot_ros::{require, require_namespace_names, ArrayKind, Invalid, NodeConfig};
use serde::{Deserialize, Serialize};

/// The landmark camera's angle error (`bearing_noise`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BearingNoise {
    /// Uniform in +- `bearing_error_deg` (the RTLS paper's).
    Uniform,
    /// Gaussian of standard deviation `bearing_error_deg`.
    Gaussian,
}

/// Simulator node configuration (every field is a ROS parameter).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Embedded world: office, cave, lab or arena.
    pub world: String,
    /// A map_server YAML file; when set it replaces `world`.
    pub world_file: String,
    /// Seed of every random draw (noise, randomised parameters).
    pub seed: i64,
    /// Simulated seconds per wall-clock second; 0 = as fast as possible, lock-stepped:
    /// after each step that published, the simulator waits until every matched *reliable*
    /// subscription has acknowledged it (best-effort subscriptions opt out).
    pub real_time_factor: f64,
    /// Lock-step (real_time_factor 0): longest wait for acknowledgements per step (s); a
    /// subscriber that stays silent longer (stopped, or stuck) is warned about and the
    /// simulation goes on. 1 s.
    pub lockstep_timeout: f64,
    /// Physics step (s); 0.01.
    pub step: f64,
    /// Command watchdog (s of sim time): a robot whose `cmd_vel` / `wheel_effort` stopped
    /// coming for this long is stopped (zero velocity or torque), as a base driver's
    /// watchdog does when its controller dies. 0 (the default) = off: the last command
    /// holds until the next, as before.
    pub command_timeout: f64,
    /// Pacing (s of simulated time; 0, the default, = off): while a robot's navigation
    /// status (`<robot>/nav/status`, stamped with the odometry time it acted on) is more than
    /// this far behind, the simulator holds its next step (at most 0.5 s of wall-clock time
    /// per hold; a robot that stays silent longer is ignored until its status moves). The
    /// real-time factor becomes a ceiling: a machine too slow for it slows the simulation
    /// instead of letting the robots drive on commands computed from stale sensing.
    pub max_lag: f64,
    /// Threads for per-robot sensor work (the laser fans, cast in parallel); 0 = all
    /// cores. Default 1: the node shares the machine with the rest of the stack, and over
    /// DDS the casting is not what sets its pace (8 robots at real_time_factor 0 on the
    /// 2-core VM: 69x real time on 1 thread, 66x on both cores). Results do not depend on it.
    pub threads: i64,
    /// Robot names (namespaces).
    pub robots: Vec<String>,
    /// Start x of each robot (m); empty: the world's spawn poses.
    pub robot_x: Vec<f64>,
    /// Start y of each robot (m).
    pub robot_y: Vec<f64>,
    /// Start yaw of each robot (rad).
    pub robot_yaw: Vec<f64>,
    /// `kinematic` (cmd_vel) or `dynamic` (wheel_effort) per robot; empty: all kinematic.
    pub robot_drive: Vec<String>,
    /// Whether each robot is high-level (measures the others' range and bearing); empty:
    /// none.
    pub high_level: Vec<bool>,
    /// `cmd_vel` is geometry_msgs/TwistStamped (true, the contract) or plain Twist.
    pub cmd_vel_stamped: bool,
    /// Laser scan rate (Hz).
    pub laser_rate: f64,
    /// Odometry, ground truth, joint states and tf rate (Hz).
    pub odom_rate: f64,
    /// Landmark bearing rate (Hz).
    pub landmark_rate: f64,
    /// Relative observation rate (Hz).
    pub relative_rate: f64,
    /// Per-run randomisation of the dynamic model's parameters (fraction, 0 = none).
    pub randomize_wheels: f64,
    /// Start paused (advance with the `/sim/step` service).
    pub paused: bool,
    /// Most physics steps one `/sim/step` request may ask for; more is refused with the
    /// reason (the node steps them all before it answers or does anything else, so one
    /// request for 4e9 steps would hold it for hours). 6000 (a minute at the default step).
    pub max_steps_per_request: i64,
    /// Run the adversarial game arena: `/game/state`, targets on `/attacker/goal` and
    /// `/defender/goal` (geometry_msgs/PoseStamped, map frame). The goal circle is at the
    /// world's centre.
    pub game: bool,
    /// Game trial time limit (s); 10 s in the paper.
    pub game_trial_duration: f64,
    /// Odometry: x/y error standard deviation after 1 m (m); the spec's 0.05.
    pub odom_translation_stddev_per_m: f64,
    /// Odometry: heading error standard deviation after 45 degrees turned (deg); the spec's 1.
    pub odom_rotation_stddev_per_45deg: f64,
    /// Laser: beams; 1080.
    pub laser_beams: i64,
    /// Laser: field of view (deg); 270.
    pub laser_fov_deg: f64,
    /// Laser: range (m); 10.
    pub laser_range: f64,
    /// Laser: Gaussian range noise (m); 0.01.
    pub laser_noise_stddev: f64,
    /// Landmark camera: `uniform` (+- bearing_error_deg) or `gaussian` (stddev bearing_error_deg).
    pub bearing_noise: BearingNoise,
    /// Landmark camera: angle error (deg); 2.
    pub bearing_error_deg: f64,
    /// Landmark camera: field of view (deg); 360 = omnidirectional.
    pub bearing_fov_deg: f64,
    /// Landmark camera: optical axis in the base frame (deg); 0 = forward, 90 = left.
    pub bearing_axis_deg: f64,
    /// Landmark camera: range (m); 10.
    pub bearing_range: f64,
    /// Landmark camera: standard deviation of the error in the reported time (s); 0.
    pub bearing_timing_jitter: f64,
    /// Relative sensor (high-level robots): range (m); 5.
    pub relative_range: f64,
    /// Relative sensor: range noise standard deviation (m); 0.05.
    pub relative_range_stddev: f64,
    /// Relative sensor: bearing noise standard deviation (deg); 2.
    pub relative_bearing_stddev_deg: f64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            world: "office".into(),
            world_file: String::new(),
            seed: 1,
            real_time_factor: 1.0,
            lockstep_timeout: 1.0,
            step: 0.01,
            command_timeout: 0.0,
            max_lag: 0.0,
            threads: 1,
            robots: vec!["robot1".into()],
            robot_x: vec![],
            robot_y: vec![],
            robot_yaw: vec![],
            robot_drive: vec![],
            high_level: vec![],
            cmd_vel_stamped: true,
            laser_rate: 10.0,
            odom_rate: 50.0,
            landmark_rate: 10.0,
            relative_rate: 10.0,
            randomize_wheels: 0.0,
            paused: false,
            max_steps_per_request: 6000,
            game: false,
            game_trial_duration: 10.0,
            odom_translation_stddev_per_m: 0.05,
            odom_rotation_stddev_per_45deg: 1.0,
            laser_beams: 1080,
            laser_fov_deg: 270.0,
            laser_range: 10.0,
            laser_noise_stddev: 0.01,
            bearing_noise: BearingNoise::Uniform,
            bearing_error_deg: 2.0,
            bearing_fov_deg: 360.0,
            bearing_axis_deg: 0.0,
            bearing_range: 10.0,
            bearing_timing_jitter: 0.0,
            relative_range: 5.0,
            relative_range_stddev: 0.05,
            relative_bearing_stddev_deg: 2.0,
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
            self.real_time_factor >= 0.0 && self.real_time_factor.is_finite(),
            "real_time_factor",
            "must be >= 0 (0: as fast as possible)",
        )?;
        require(
            self.lockstep_timeout > 0.0 && self.lockstep_timeout <= 60.0,
            "lockstep_timeout",
            "must be in (0, 60] s",
        )?;
        require(
            self.command_timeout >= 0.0 && self.command_timeout.is_finite(),
            "command_timeout",
            "must be >= 0 s (0: off)",
        )?;
        require(
            self.max_lag == 0.0 || (0.05..=10.0).contains(&self.max_lag),
            "max_lag",
            "must be 0 (off) or in [0.05, 10] s (the navigation status comes at 20 Hz)",
        )?;
        require(
            (1..=10_000_000).contains(&self.max_steps_per_request),
            "max_steps_per_request",
            "must be in [1, 1e7]",
        )?;
        require(
            (0..=256).contains(&self.threads),
            "threads",
            "must be in 0..=256 (0: all cores)",
        )?;
        require(
            self.step > 0.0 && self.step <= 0.1,
            "step",
            "must be in (0, 0.1] s",
        )?;
        require(
            !self.robots.is_empty(),
            "robots",
            "needs at least one robot name",
        )?;
        let n = self.robots.len();
        for (name, len) in [
            ("robot_x", self.robot_x.len()),
            ("robot_y", self.robot_y.len()),
            ("robot_yaw", self.robot_yaw.len()),
        ] {
            require(
                len == 0 || len == n,
                name,
                format!("must be empty or have one entry per robot ({n})"),
            )?;
        }
        require(
            (self.robot_x.is_empty() && self.robot_y.is_empty() && self.robot_yaw.is_empty())
                || (!self.robot_x.is_empty() && !self.robot_y.is_empty()),
            "robot_x",
            "robot_x and robot_y must be given together",
        )?;
        require(
            self.robot_drive.is_empty() || self.robot_drive.len() == n,
            "robot_drive",
            format!("must be empty or have {n} entries"),
        )?;
        require(
            self.robot_drive
                .iter()
                .all(|d| d == "kinematic" || d == "dynamic"),
            "robot_drive",
            "entries must be kinematic or dynamic",
        )?;
        require(
            self.high_level.is_empty() || self.high_level.len() == n,
            "high_level",
            format!("must be empty or have {n} entries"),
        )?;
        for (name, rate) in [
            ("laser_rate", self.laser_rate),
            ("odom_rate", self.odom_rate),
            ("landmark_rate", self.landmark_rate),
            ("relative_rate", self.relative_rate),
        ] {
            require(
                rate > 0.0 && rate <= 1.0 / self.step + 1e-9,
                name,
                "must be in (0, 1/step] Hz",
            )?;
        }
        require(
            (0.0..0.9).contains(&self.randomize_wheels),
            "randomize_wheels",
            "must be in [0, 0.9)",
        )?;
        require_namespace_names(&self.robots, "robots")
    }

    fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
        vec![
            ("robot_x", ArrayKind::Double),
            ("robot_y", ArrayKind::Double),
            ("robot_yaw", ArrayKind::Double),
            ("robot_drive", ArrayKind::String),
            ("high_level", ArrayKind::Bool),
        ]
    }
}

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_sim", "/**/sim");
