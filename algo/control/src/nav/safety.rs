//! The safety layer (Nav2's collision monitor, for a disc robot): works on the raw laser
//! points of the latest scan, in the robot's frame, independent of any planner, and
//! limits the command that goes to the wheels. The most restrictive action wins:
//!
//! * **stop**: at least `min_points` points inside the stop zone (the robot's disc grown
//!   by `stop_margin`, the half ahead of the motion) make the forward (or backward) speed
//!   zero; turning in place stays allowed (a disc sweeps nothing);
//! * **slowdown**: points in the rectangle `slowdown_distance` ahead of the disc, as wide
//!   as the robot plus `stop_margin`, scale the speed by `slowdown_ratio`;
//! * **approach**: the command's arc is projected `time_before_collision` s ahead; if the
//!   disc would touch a point at `t_c` before that, v and w are scaled by
//!   `t_c / time_before_collision` (Nav2's approach: keep that much time to impact).
//!
//! The laser sees 270 degrees: backwards the layer knows nothing, so reversing is only
//! ever done by the recoveries, slowly and after checking the local costmap behind.

use serde::{Deserialize, Serialize};

use super::dwa::rollout;
use crate::error::{invalid, positive, ControlError};
use crate::types::Pose2;

/// Safety layer parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SafetyConfig {
    /// Robot radius (m); 0.18. Not a parameter of its own: the navigator sets it from
    /// [`super::NavigatorConfig::robot_radius`].
    #[serde(skip)]
    pub robot_radius: f64,
    /// Stop zone: the disc grown by this (m); 0.02 (less than the planner's hard
    /// clearance, so that only what the planner did not foresee stops the robot).
    pub stop_margin: f64,
    /// Slowdown zone length ahead of the disc (m); 0.25.
    pub slowdown_distance: f64,
    /// Speed factor in the slowdown zone; 0.5 (Nav2's).
    pub slowdown_ratio: f64,
    /// Time to impact to keep (s); 1.2 (Nav2's lower default).
    pub time_before_collision: f64,
    /// Points needed to trigger a zone (debounce); 2.
    pub min_points: usize,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            robot_radius: 0.18,
            stop_margin: 0.02,
            slowdown_distance: 0.25,
            slowdown_ratio: 0.5,
            time_before_collision: 1.2,
            min_points: 2,
        }
    }
}

impl SafetyConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("robot_radius", self.robot_radius)?;
        positive("stop_margin", self.stop_margin)?;
        positive("slowdown_distance", self.slowdown_distance)?;
        positive("time_before_collision", self.time_before_collision)?;
        if !(self.slowdown_ratio > 0.0 && self.slowdown_ratio <= 1.0) {
            return Err(invalid("slowdown_ratio", "must be in (0, 1]"));
        }
        if self.min_points == 0 {
            return Err(invalid("min_points", "must be at least 1"));
        }
        Ok(())
    }
}

/// What the safety layer did to a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SafetyAction {
    /// The command passed unchanged.
    None,
    /// Approach: scaled to keep the time to impact.
    Approach,
    /// Slowed down.
    Slowdown,
    /// Stopped (translation).
    Stop,
}

/// The safety layer.
#[derive(Debug, Clone)]
pub struct SafetyLayer {
    cfg: SafetyConfig,
}

impl SafetyLayer {
    /// A layer with a validated configuration.
    pub fn new(cfg: SafetyConfig) -> Result<SafetyLayer, ControlError> {
        cfg.validate()?;
        Ok(SafetyLayer { cfg })
    }

    /// The configuration.
    pub fn config(&self) -> &SafetyConfig {
        &self.cfg
    }

    /// Limits command `(v, w)` given laser `points` (m, robot frame: x ahead, y left).
    /// Non-finite commands become a stop.
    pub fn limit(&self, points: &[(f64, f64)], v: f64, w: f64) -> (f64, f64, SafetyAction) {
        if !(v.is_finite() && w.is_finite()) {
            return (0.0, 0.0, SafetyAction::Stop);
        }
        if v == 0.0 {
            return (0.0, w, SafetyAction::None);
        }
        let c = &self.cfg;
        let dir = v.signum();
        let r_stop = c.robot_radius + c.stop_margin;
        let half_width = c.robot_radius + c.stop_margin;
        let mut in_stop = 0usize;
        let mut in_slow = 0usize;
        for &(x, y) in points {
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            let ahead = x * dir;
            if ahead > 0.0 && x.hypot(y) <= r_stop {
                in_stop += 1;
            } else if ahead > 0.0
                && ahead <= c.robot_radius + c.slowdown_distance
                && y.abs() <= half_width
            {
                in_slow += 1;
            }
        }
        if in_stop >= c.min_points {
            return (0.0, w, SafetyAction::Stop);
        }
        // Approach: time to the first contact along the arc.
        let step = 0.05;
        let arc = rollout(Pose2::default(), v, w, c.time_before_collision, step);
        let touch = c.robot_radius + 0.01;
        let mut t_contact = None;
        'arc: for (k, p) in arc.iter().enumerate() {
            let mut n = 0;
            for &(x, y) in points {
                if (x - p.x).hypot(y - p.y) <= touch {
                    n += 1;
                    if n >= c.min_points {
                        t_contact = Some((k + 1) as f64 * step);
                        break 'arc;
                    }
                }
            }
        }
        let (mut v2, mut w2, mut action) = (v, w, SafetyAction::None);
        if in_slow >= c.min_points {
            v2 = v * c.slowdown_ratio;
            action = SafetyAction::Slowdown;
        }
        if let Some(tc) = t_contact {
            let k = (tc / c.time_before_collision).clamp(0.0, 1.0);
            if v * k * dir < v2 * dir {
                v2 = v * k;
                w2 = w * k.max(0.5);
                action = SafetyAction::Approach;
            }
        }
        (v2, w2, action)
    }
}

/// A scan's returns as points in the robot (base) frame, the laser `mount_x` ahead of the
/// centre; no-return and out-of-range beams are left out.
pub fn scan_points(
    ranges: &[f32],
    angle_min: f64,
    angle_increment: f64,
    mount_x: f64,
    range_max: f64,
) -> Vec<(f64, f64)> {
    ranges
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_finite() && (**r as f64) <= range_max && **r > 0.0)
        .filter_map(|(k, &r)| {
            let a = angle_min + k as f64 * angle_increment;
            let r = r as f64;
            // Only what is near matters to the safety layer.
            (r < 2.0).then(|| (mount_x + r * a.cos(), r * a.sin()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer() -> SafetyLayer {
        SafetyLayer::new(SafetyConfig::default()).unwrap()
    }

    /// A wall segment across x = d (points every 1 cm for |y| <= 0.5).
    fn wall(d: f64) -> Vec<(f64, f64)> {
        (-50..=50).map(|k| (d, k as f64 * 0.01)).collect()
    }

    #[test]
    fn zones_stop_slow_and_keep_the_time_to_impact() {
        let s = layer();
        // Nothing near: unchanged.
        assert_eq!(
            s.limit(&wall(3.0), 0.4, 0.1),
            (0.4, 0.1, SafetyAction::None)
        );
        // Inside the stop zone: no translation, turning allowed.
        let (v, w, a) = s.limit(&wall(0.19), 0.4, 0.3);
        assert_eq!((v, w, a), (0.0, 0.3, SafetyAction::Stop));
        // Behind the robot does not stop a forward command.
        assert_eq!(s.limit(&wall(-0.2), 0.4, 0.0).2, SafetyAction::None);
        // But it stops a backward one.
        assert_eq!(s.limit(&wall(-0.19), -0.1, 0.0).2, SafetyAction::Stop);
        // Slowdown zone (0.18 + 0.25 m): half speed at least.
        let (v, _, a) = s.limit(&wall(0.40), 0.4, 0.0);
        assert!((0.0..=0.2 + 1e-12).contains(&v), "{v}");
        assert!(matches!(a, SafetyAction::Slowdown | SafetyAction::Approach));
        // Approach: a wall 0.6 m ahead at 0.4 m/s is 1.0 s (less the radius) away: scaled.
        let (v, _, a) = s.limit(&wall(0.60), 0.4, 0.0);
        assert_eq!(a, SafetyAction::Approach);
        let t_c = (0.60 - 0.19) / 0.4;
        assert!(
            (v - 0.4 * t_c / 1.2).abs() < 0.03,
            "{v} vs {}",
            0.4 * t_c / 1.2
        );
        // One stray point is debounced.
        assert_eq!(s.limit(&[(0.19, 0.0)], 0.4, 0.0).2, SafetyAction::None);
        // NaN command: stop.
        assert_eq!(s.limit(&[], f64::NAN, 0.0), (0.0, 0.0, SafetyAction::Stop));
    }

    #[test]
    fn the_planner_cannot_drive_into_a_wall_through_it() {
        // Whatever a planner asks, stepping the limited command never touches the wall.
        let s = layer();
        let pts = wall(1.0);
        let mut x = 0.0;
        for _ in 0..400 {
            let world: Vec<(f64, f64)> = pts.iter().map(|p| (p.0 - x, p.1)).collect();
            let (v, _, _) = s.limit(&world, 0.4, 0.0);
            x += v * 0.02;
            assert!(1.0 - x > 0.18, "touched at x = {x}");
        }
        assert!(
            1.0 - x < 0.18 + 0.02 + 0.02,
            "stopped at the zone's edge: {x}"
        );
        assert!(SafetyLayer::new(SafetyConfig {
            slowdown_ratio: 0.0,
            ..Default::default()
        })
        .is_err());
    }
}
