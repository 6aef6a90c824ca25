//! Localizer parameters (defaults documented per field).

use crate::Error;

/// Parameters of [`Localizer`](crate::Localizer).
#[derive(Debug, Clone, PartialEq)]
pub struct LocalizerConfig {
    /// Forgetting factor per measurement row, `0 < beta <= 1`; 0.98: rows older than ~50
    /// (about 10 s of bearings to 2-3 landmarks at 2 Hz) fade, so odometry drift is forgotten.
    pub forgetting: f64,
    /// RTLS zero tolerance (the paper uses 0).
    pub zero_tolerance: f64,
    /// RTLS gap tolerance on `|gamma|`; 1e-6 (below: the rank is lowered, the solution
    /// is an approximate one and flagged degenerate).
    pub gap_tolerance: f64,
    /// Map heading of the odometry frame's x axis (rad): the heading the robot started with,
    /// from a compass or the start pose. Corrected from the bearings once the position is known.
    pub initial_yaw: f64,
    /// Share of each frame's heading update applied (0 = never correct, 1 = the whole
    /// Kalman update of the heading offset, see `Localizer::on_bearings`); 0.2.
    pub heading_gain: f64,
    /// Heading correction runs only while the position standard deviation is below this (m); 0.3.
    pub heading_update_max_stddev: f64,
    /// Odometry heading drift: standard deviation per 45 degrees turned (rad); 1.5 degrees
    /// (the simulator's 1, with a margin). The heading offset's variance grows by it.
    pub heading_drift_per_45deg: f64,
    /// Odometry heading drift per metre travelled (rad); 0.25 degree (unequal wheels; the
    /// simulator has none).
    pub heading_drift_per_m: f64,
    /// Least position standard deviation (m) assumed when telling heading from position
    /// error in the bearings' residuals (the RTLS covariance can be optimistic); 0.05.
    pub heading_position_floor: f64,
    /// Odometry drift: position standard deviation per metre travelled (m); 0.05, the
    /// simulator's default.
    pub odom_stddev_per_m: f64,
    /// Bearing standard deviation used when a measurement states none (rad); 1 degree.
    pub default_bearing_stddev: f64,
    /// Kalman filter prior: position (m) and standard deviation (m); (0, 0) and 10 m.
    pub kf_initial_x: f64,
    pub kf_initial_y: f64,
    pub kf_initial_stddev: f64,
    /// Landmarks nearer than this are skipped (m): their bearing swings with tiny motions; 0.2.
    pub min_landmark_range: f64,
    /// Bearings stamped this far outside the odometry history are refused (s); 0.25.
    pub max_time_offset: f64,
    /// Rows needed before an estimate is published; 3 (two unknowns, one to spare).
    pub min_rows: usize,
    /// Position standard deviation (m) above which an estimate counts as "nothing known"
    /// and is published with this as its standard deviation; 1000.
    pub max_stddev: f64,
}

impl Default for LocalizerConfig {
    fn default() -> Self {
        LocalizerConfig {
            forgetting: 0.98,
            zero_tolerance: 0.0,
            gap_tolerance: 1e-6,
            initial_yaw: 0.0,
            heading_gain: 0.2,
            heading_update_max_stddev: 0.3,
            heading_drift_per_45deg: 1.5f64.to_radians(),
            heading_drift_per_m: 0.25f64.to_radians(),
            heading_position_floor: 0.05,
            odom_stddev_per_m: 0.05,
            default_bearing_stddev: 1f64.to_radians(),
            kf_initial_x: 0.0,
            kf_initial_y: 0.0,
            kf_initial_stddev: 10.0,
            min_landmark_range: 0.2,
            max_time_offset: 0.25,
            min_rows: 3,
            max_stddev: 1000.0,
        }
    }
}

impl LocalizerConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |name: &'static str, why: &str| Err(Error::BadParameter(name, why.to_string()));
        let finite = [
            ("initial_yaw", self.initial_yaw),
            ("kf_initial_x", self.kf_initial_x),
            ("kf_initial_y", self.kf_initial_y),
        ];
        for (n, v) in finite {
            if !v.is_finite() {
                return bad(n, "must be finite");
            }
        }
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return bad("forgetting", "must be in (0, 1]");
        }
        if !(self.zero_tolerance >= 0.0 && self.zero_tolerance.is_finite()) {
            return bad("zero_tolerance", "must be >= 0");
        }
        if !(self.gap_tolerance >= 0.0 && self.gap_tolerance < 1.0) {
            return bad("gap_tolerance", "must be in [0, 1)");
        }
        if !(0.0..=1.0).contains(&self.heading_gain) {
            return bad("heading_gain", "must be in [0, 1]");
        }
        for (n, v) in [
            ("heading_update_max_stddev", self.heading_update_max_stddev),
            ("default_bearing_stddev", self.default_bearing_stddev),
            ("kf_initial_stddev", self.kf_initial_stddev),
            ("max_time_offset", self.max_time_offset),
            ("max_stddev", self.max_stddev),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return bad(n, "must be a positive number");
            }
        }
        for (n, v) in [
            ("odom_stddev_per_m", self.odom_stddev_per_m),
            ("heading_position_floor", self.heading_position_floor),
            ("min_landmark_range", self.min_landmark_range),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return bad(n, "must be >= 0");
            }
        }
        if self.min_rows < 2 {
            return bad("min_rows", "must be >= 2 (two unknowns)");
        }
        Ok(())
    }
}
