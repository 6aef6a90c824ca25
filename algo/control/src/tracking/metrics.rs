//! Tracking and chattering measures.

/// Distance from `p` to the polyline `path` (a single point for one-point paths).
pub fn distance_to_polyline(path: &[(f64, f64)], p: (f64, f64)) -> f64 {
    let point_dist = |q: (f64, f64)| ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
    if path.len() < 2 {
        return path.first().map_or(f64::INFINITY, |&q| point_dist(q));
    }
    path.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            point_dist((a.0 + t * dx, a.1 + t * dy))
        })
        .fold(f64::INFINITY, f64::min)
}

/// Counts sign changes of a signal read through a dead band `band` (Schmitt trigger:
/// inside `|x| <= band` the previous sign is kept; `band = 0` counts strict sign changes
/// and skips zeros).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SignChanges {
    band: f64,
    last_sign: f64,
    /// Sign changes so far.
    pub count: usize,
}

impl SignChanges {
    /// A counter with dead band `band` (>= 0).
    pub fn new(band: f64) -> Self {
        SignChanges {
            band: band.max(0.0),
            ..SignChanges::default()
        }
    }

    /// Adds a sample.
    pub fn push(&mut self, x: f64) {
        let sign = if x > self.band {
            1.0
        } else if x < -self.band {
            -1.0
        } else {
            return;
        };
        if self.last_sign * sign < 0.0 {
            self.count += 1;
        }
        self.last_sign = sign;
    }
}

/// The figures of one tracking run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackingMetrics {
    /// Time the run lasted (arrival or time-out) (s).
    pub duration: f64,
    /// Whether the follower arrived at the end of the path.
    pub arrived: bool,
    /// RMS cross-track distance to the path over the whole run (m).
    pub rms_cross_track: f64,
    /// Largest cross-track distance after the settling time (m).
    pub max_cross_track: f64,
    /// RMS of `v - v_ref` (ramped reference) after the settling time (m/s).
    pub rms_velocity_error: f64,
    /// Sign changes per second of the velocity sliding variable (through the dead band
    /// `TrackingConfig::band_s_v`).
    pub s_v_flips_per_s: f64,
    /// Sign changes per second of the azimuth sliding variable (dead band `band_s_phi`).
    pub s_phi_flips_per_s: f64,
    /// Strict sign changes per second of the azimuth sliding variable (no dead band;
    /// dominated by encoder noise for the smooth controllers).
    pub s_phi_raw_flips_per_s: f64,
    /// Total variation of both wheel torques per second (N m / s).
    pub torque_tv_per_s: f64,
    /// Integral of `u_r^2 + u_l^2` (N^2 m^2 s).
    pub energy_u2: f64,
    /// Integral of `|u_r w_r| + |u_l w_l|`, the absolute actuator work (J).
    pub work: f64,
    /// Distance from the final position to the last path point (m).
    pub final_goal_distance: f64,
    /// Final speed (m/s).
    pub final_speed: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyline_distance_and_sign_changes() {
        let path = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)];
        assert_eq!(distance_to_polyline(&path, (1.0, 0.5)), 0.5);
        assert_eq!(distance_to_polyline(&path, (3.0, 1.0)), 1.0);
        assert!((distance_to_polyline(&path, (-3.0, 4.0)) - 5.0).abs() < 1e-12);
        assert_eq!(distance_to_polyline(&[(1.0, 1.0)], (1.0, 4.0)), 3.0);
        let mut c = SignChanges::default();
        for x in [1.0, -1.0, 0.0, -2.0, 3.0, 0.0, 4.0, -1.0] {
            c.push(x);
        }
        assert_eq!(c.count, 3);
        let mut h = SignChanges::new(0.5);
        for x in [1.0, -0.4, 0.3, -0.4, -1.0, 0.2, 1.0] {
            h.push(x);
        }
        assert_eq!(h.count, 2);
    }
}
