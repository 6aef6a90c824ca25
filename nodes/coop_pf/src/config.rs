//! Parameters of the cooperative PF node (every field is a ROS parameter).

use multibot_coop_pf::{Algorithm, FilterConfig, TeamConfig};
use multibot_ros::{require, require_namespace_names, ArrayKind, Invalid, NodeConfig, RunTime};
use serde::{Deserialize, Serialize};

/// Cooperative PF node configuration; filter defaults are those of `multibot-coop-pf`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Low-level robots (odometry only): each gets a filter, `coop/pose` and
    /// `coop/particles`. Changing the list at run time adds and removes robots.
    pub low_level: Vec<String>,
    /// High-level robots: their pose estimates and relative observations are fused.
    pub high_level: Vec<String>,
    /// The high-level robots' pose topic (relative to each robot's namespace,
    /// geometry_msgs/PoseWithCovarianceStamped, map frame).
    pub high_level_pose_topic: String,
    /// `pdpso` (the paper's PDPSO-PF), `pso` (PSO-PF) or `pf` (plain particle filter).
    pub algorithm: Algorithm,
    /// Particles per low-level robot.
    pub particles: i64,
    /// Optional priors of the low-level robots (parallel to `low_level`; empty: none, the
    /// filter starts from the first observation's ring).
    pub initial_x: Vec<f64>,
    pub initial_y: Vec<f64>,
    pub initial_yaw: Vec<f64>,
    /// Prior standard deviations (m, rad).
    pub initial_stddev_xy: f64,
    pub initial_stddev_yaw: f64,
    /// Oldest usable high-level pose relative to an observation (s).
    pub max_pose_age: f64,
    /// Messages of all topics are applied in stamp order, each once it is this much older
    /// than the newest stamp seen (s of message time): DDS delivers topics in any order,
    /// and an observation must not be applied after newer odometry. The estimates lag by
    /// this much (they carry their own stamps).
    pub sequencer_delay: f64,
    /// Seed of the filters' random draws.
    pub seed: i64,
    /// Publish `map -> <robot>/odom` for the low-level robots.
    pub tf_authority: bool,
    /// The map frame.
    pub map_frame: String,
    /// Particle clouds are published at most this often (Hz, message time).
    pub particles_rate: f64,
}

impl Default for Config {
    fn default() -> Self {
        let t = TeamConfig::default();
        Config {
            low_level: vec!["robot2".into()],
            high_level: vec!["robot1".into()],
            high_level_pose_topic: "rtls/pose".into(),
            algorithm: Algorithm::PdpsoPf,
            particles: t.filter.particles as i64,
            initial_x: Vec::new(),
            initial_y: Vec::new(),
            initial_yaw: Vec::new(),
            initial_stddev_xy: 0.3,
            initial_stddev_yaw: 0.2,
            max_pose_age: t.max_pose_age,
            sequencer_delay: 0.3,
            seed: 1,
            tf_authority: true,
            map_frame: "map".into(),
            particles_rate: 5.0,
        }
    }
}

impl Config {
    /// The team's configuration.
    pub fn team(&self) -> TeamConfig {
        TeamConfig {
            filter: FilterConfig::with(self.algorithm, self.particles.max(1) as usize),
            max_pose_age: self.max_pose_age,
            ..TeamConfig::default()
        }
    }
}

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
    /// Every parameter change is applied (the node reconfigures itself).
    fn run_time() -> RunTime {
        RunTime::All
    }
    fn validate(&self) -> Result<(), Invalid> {
        require(
            (1..=100_000).contains(&self.particles),
            "particles",
            "must be in [1, 100000]",
        )?;
        require_namespace_names(&self.low_level, "low_level")?;
        require_namespace_names(&self.high_level, "high_level")?;
        require(
            !self.low_level.iter().any(|r| self.high_level.contains(r)),
            "low_level",
            "a robot cannot be both low-level and high-level",
        )?;
        let n = self.low_level.len();
        for (name, len) in [
            ("initial_x", self.initial_x.len()),
            ("initial_y", self.initial_y.len()),
            ("initial_yaw", self.initial_yaw.len()),
        ] {
            require(
                len == 0 || len == n,
                name,
                format!("must be empty or have {n} entries (one per low_level robot)"),
            )?;
        }
        require(
            self.initial_x.len() == self.initial_y.len(),
            "initial_y",
            "initial_x and initial_y must be given together",
        )?;
        for (name, v) in [
            ("initial_stddev_xy", self.initial_stddev_xy),
            ("initial_stddev_yaw", self.initial_stddev_yaw),
            ("particles_rate", self.particles_rate),
            ("sequencer_delay", self.sequencer_delay),
        ] {
            require(v > 0.0 && v.is_finite(), name, "must be a positive number")?;
        }
        require(
            !self.high_level_pose_topic.is_empty(),
            "high_level_pose_topic",
            "must not be empty",
        )?;
        self.team().validate().map_err(|e| Invalid {
            name: "particles".into(),
            reason: e.to_string(),
        })
    }

    fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
        vec![
            ("initial_x", ArrayKind::Double),
            ("initial_y", ArrayKind::Double),
            ("initial_yaw", ArrayKind::Double),
        ]
    }
}

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_coop_pf", "/**/coop_pf");
