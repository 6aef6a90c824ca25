//! Parameters of the localizer node (every field is a ROS parameter).

use multibot_localizer::LocalizerConfig;
use multibot_ros::{require, ArrayKind, Invalid, NodeConfig, RunTime};
use serde::{Deserialize, Serialize};

/// Which estimate is the robot's `map -> odom` on /tf (`tf_authority`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TfAuthority {
    /// The recursive total least squares estimate.
    Rtls,
    /// The Kalman filter's.
    Kf,
    /// Neither: another node publishes it.
    None,
}

impl std::fmt::Display for TfAuthority {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TfAuthority::Rtls => "rtls",
            TfAuthority::Kf => "kf",
            TfAuthority::None => "none",
        })
    }
}

/// Localizer node configuration. Estimator defaults are those of [`LocalizerConfig`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Which estimate is published as `map -> odom` on /tf: `rtls`, `kf` or `none` (another
    /// node is the authority). Only one node per robot may publish it.
    pub tf_authority: TfAuthority,
    /// The map frame.
    pub map_frame: String,
    /// Pose and tf publishing rate (Hz); between bearings the pose follows the odometry.
    pub publish_rate: f64,
    /// Known landmarks (parallel arrays). Empty: trust the positions carried by each
    /// bearing message. Non-empty: bearings to other ids are skipped with a warning.
    pub landmark_ids: Vec<String>,
    pub landmark_x: Vec<f64>,
    pub landmark_y: Vec<f64>,
    /// Warn when no bearing has been folded in for this long (s of message time).
    pub stale_timeout: f64,
    /// RTLS forgetting factor per row (0, 1].
    pub forgetting: f64,
    /// RTLS zero tolerance (the paper: 0).
    pub zero_tolerance: f64,
    /// RTLS gap tolerance on |gamma|.
    pub gap_tolerance: f64,
    /// Map heading of the odom frame's x axis (rad): the start heading.
    pub initial_yaw: f64,
    /// Heading correction gain [0, 1].
    pub heading_gain: f64,
    /// Odometry drift per metre (m).
    pub odom_stddev_per_m: f64,
    /// Bearing standard deviation when a message states none (deg).
    pub default_bearing_stddev_deg: f64,
    /// Kalman filter prior position (m) and standard deviation (m).
    pub kf_initial_x: f64,
    pub kf_initial_y: f64,
    pub kf_initial_stddev: f64,
    /// Landmarks nearer than this are skipped (m).
    pub min_landmark_range: f64,
    /// Bearings stamped further than this outside the odometry history are refused (s).
    pub max_time_offset: f64,
    /// Rows before an RTLS estimate counts as determined.
    pub min_rows: i64,
    /// Standard deviation published when nothing is known (m).
    pub max_stddev: f64,
}

impl Default for Config {
    fn default() -> Self {
        let l = LocalizerConfig::default();
        Config {
            tf_authority: TfAuthority::Rtls,
            map_frame: "map".into(),
            publish_rate: 10.0,
            landmark_ids: Vec::new(),
            landmark_x: Vec::new(),
            landmark_y: Vec::new(),
            stale_timeout: 5.0,
            forgetting: l.forgetting,
            zero_tolerance: l.zero_tolerance,
            gap_tolerance: l.gap_tolerance,
            initial_yaw: l.initial_yaw,
            heading_gain: l.heading_gain,
            odom_stddev_per_m: l.odom_stddev_per_m,
            default_bearing_stddev_deg: l.default_bearing_stddev.to_degrees(),
            kf_initial_x: l.kf_initial_x,
            kf_initial_y: l.kf_initial_y,
            kf_initial_stddev: l.kf_initial_stddev,
            min_landmark_range: l.min_landmark_range,
            max_time_offset: l.max_time_offset,
            min_rows: l.min_rows as i64,
            max_stddev: l.max_stddev,
        }
    }
}

impl Config {
    /// The estimator's configuration.
    pub fn localizer(&self) -> LocalizerConfig {
        LocalizerConfig {
            forgetting: self.forgetting,
            zero_tolerance: self.zero_tolerance,
            gap_tolerance: self.gap_tolerance,
            initial_yaw: self.initial_yaw,
            heading_gain: self.heading_gain,
            odom_stddev_per_m: self.odom_stddev_per_m,
            default_bearing_stddev: self.default_bearing_stddev_deg.to_radians(),
            kf_initial_x: self.kf_initial_x,
            kf_initial_y: self.kf_initial_y,
            kf_initial_stddev: self.kf_initial_stddev,
            min_landmark_range: self.min_landmark_range,
            max_time_offset: self.max_time_offset,
            min_rows: self.min_rows.max(0) as usize,
            max_stddev: self.max_stddev,
            ..LocalizerConfig::default()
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
        require(!self.map_frame.is_empty(), "map_frame", "must not be empty")?;
        require(
            self.publish_rate > 0.0 && self.publish_rate <= 1000.0,
            "publish_rate",
            "must be in (0, 1000] Hz",
        )?;
        require(
            self.stale_timeout > 0.0 && self.stale_timeout.is_finite(),
            "stale_timeout",
            "must be a positive number of seconds",
        )?;
        let n = self.landmark_ids.len();
        for (name, len) in [
            ("landmark_x", self.landmark_x.len()),
            ("landmark_y", self.landmark_y.len()),
        ] {
            require(
                len == n,
                name,
                format!("needs one entry per landmark id ({n})"),
            )?;
        }
        require(
            self.landmark_x
                .iter()
                .chain(&self.landmark_y)
                .all(|v| v.is_finite()),
            "landmark_x",
            "landmark positions must be finite",
        )?;
        require(
            self.min_rows >= 2,
            "min_rows",
            "must be >= 2 (two unknowns)",
        )?;
        self.localizer().validate().map_err(|e| match e {
            multibot_localizer::Error::BadParameter(p, why) => Invalid {
                name: if p == "default_bearing_stddev" {
                    "default_bearing_stddev_deg".into()
                } else {
                    p.into()
                },
                reason: why,
            },
            other => Invalid {
                name: "localizer".into(),
                reason: other.to_string(),
            },
        })
    }

    fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
        vec![
            ("landmark_ids", ArrayKind::String),
            ("landmark_x", ArrayKind::Double),
            ("landmark_y", ArrayKind::Double),
        ]
    }
}

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_localizer", "/**/localizer");
