//! Pure-pursuit path following: turns a path (or one goal) and the robot pose into a
//! [`MotionReference`] for the torque loops.
//!
//! Each update projects the robot on the path (searching forward from the last projection,
//! so a path that comes back near itself is not short-cut), takes the point `lookahead`
//! metres further along the path (the last point when past the end) and returns
//!
//! * azimuth reference: the bearing of that point, `phi_ref = atan2(dy, dx)`;
//! * yaw-rate reference: the pure-pursuit arc, `w_ref = v_ref * kappa`,
//!   `kappa = 2 sin(alpha) / L_d` (`alpha` = bearing - yaw, `L_d` = distance to the point);
//! * speed: `max_speed * min(1, d_end / slow_down_distance)`, at least `min_speed`, at most
//!   `max_yaw_rate / |kappa|`, and 0 while `|alpha| > rotate_in_place_angle` (turn first),
//!   with `d_end = max(remaining path length, distance to the last point)`.
//!
//! The follower arrives (and then commands zero speed holding the arrival azimuth) once
//! the robot is within `goal_tolerance` of the last point with less than
//! `goal_tolerance + lookahead` of path left.

use serde::{Deserialize, Serialize};

use crate::error::{invalid, positive, ControlError};
use crate::types::{wrap_angle, MotionReference, Pose2};

/// Pure-pursuit parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FollowerConfig {
    /// Lookahead distance L_d (m).
    pub lookahead: f64,
    /// Arrival radius around the last point (m).
    pub goal_tolerance: f64,
    /// Cruise speed (m/s).
    pub max_speed: f64,
    /// Slowest speed while following (m/s), so the robot does not stall short of the goal.
    pub min_speed: f64,
    /// Distance before the end over which the speed ramps down (m).
    pub slow_down_distance: f64,
    /// Yaw-rate limit of the reference (rad/s).
    pub max_yaw_rate: f64,
    /// Above this bearing error the speed reference is zero (turn in place) (rad).
    pub rotate_in_place_angle: f64,
}

impl Default for FollowerConfig {
    /// Lookahead 0.6 m (about 1.5 s at cruise: smooth on 1.5 m radius bends); tolerance
    /// 0.1 m; cruise 0.4 m/s (the exploration speed of the spec) and creep 0.05 m/s;
    /// slow down over the last 1 m; yaw rate 1.5 rad/s (the kinematic base's limit);
    /// turn in place beyond 1.2 rad (~70 degrees) of bearing error.
    fn default() -> Self {
        FollowerConfig {
            lookahead: 0.6,
            goal_tolerance: 0.1,
            max_speed: 0.4,
            min_speed: 0.05,
            slow_down_distance: 1.0,
            max_yaw_rate: 1.5,
            rotate_in_place_angle: 1.2,
        }
    }
}

impl FollowerConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("lookahead", self.lookahead)?;
        positive("goal_tolerance", self.goal_tolerance)?;
        positive("max_speed", self.max_speed)?;
        positive("slow_down_distance", self.slow_down_distance)?;
        positive("max_yaw_rate", self.max_yaw_rate)?;
        positive("rotate_in_place_angle", self.rotate_in_place_angle)?;
        if !(self.min_speed.is_finite()
            && self.min_speed >= 0.0
            && self.min_speed <= self.max_speed)
        {
            return Err(invalid(
                "min_speed",
                format!("must be in [0, max_speed], got {}", self.min_speed),
            ));
        }
        Ok(())
    }
}

/// Where the follower stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FollowStatus {
    /// No path: the reference is a stop at the current azimuth.
    Idle,
    /// Following the path.
    Following,
    /// Within tolerance of the last point: stop.
    Arrived,
}

/// One follower update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerOutput {
    /// The reference for the torque loops.
    pub reference: MotionReference,
    /// Status after this update.
    pub status: FollowStatus,
    /// Path length left after the projection (m).
    pub remaining: f64,
    /// Distance from the robot to its projection on the path (m).
    pub cross_track: f64,
    /// The pursued point.
    pub target: (f64, f64),
}

/// The path follower.
#[derive(Debug, Clone)]
pub struct PathFollower {
    cfg: FollowerConfig,
    path: Vec<(f64, f64)>,
    arc: Vec<f64>,
    segment: Option<usize>,
    status: FollowStatus,
    hold_azimuth: Option<f64>,
    /// Arc length of the last projection (m).
    s_proj: f64,
}

/// Point-to-segment projection: (parameter in [0, 1], distance).
fn project(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = (a.0 + t * dx, a.1 + t * dy);
    (t, ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt())
}

/// Checks a path: non-empty, all points finite.
pub fn check_path(path: &[(f64, f64)]) -> Result<(), ControlError> {
    if path.is_empty() {
        return Err(ControlError::EmptyPath);
    }
    match path
        .iter()
        .position(|p| !(p.0.is_finite() && p.1.is_finite()))
    {
        Some(index) => Err(ControlError::NonFinitePoint { index }),
        None => Ok(()),
    }
}

impl PathFollower {
    /// Validates the configuration; the follower starts idle.
    pub fn new(cfg: FollowerConfig) -> Result<Self, ControlError> {
        cfg.validate()?;
        Ok(PathFollower {
            cfg,
            path: Vec::new(),
            arc: Vec::new(),
            segment: None,
            status: FollowStatus::Idle,
            hold_azimuth: None,
            s_proj: 0.0,
        })
    }

    /// Replaces the path (empty or non-finite paths are refused, the old one is kept).
    pub fn set_path(&mut self, path: &[(f64, f64)]) -> Result<(), ControlError> {
        check_path(path)?;
        self.path = path.to_vec();
        self.arc = std::iter::once(0.0)
            .chain(path.windows(2).scan(0.0, |acc, w| {
                *acc += ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt();
                Some(*acc)
            }))
            .collect();
        self.segment = None;
        self.status = FollowStatus::Following;
        self.hold_azimuth = None;
        self.s_proj = 0.0;
        Ok(())
    }

    /// Drives to a single point.
    pub fn set_goal(&mut self, goal: (f64, f64)) -> Result<(), ControlError> {
        self.set_path(&[goal])
    }

    /// Drops the path (the follower idles: stop and hold azimuth).
    pub fn clear(&mut self) {
        self.path.clear();
        self.arc.clear();
        self.segment = None;
        self.status = FollowStatus::Idle;
        self.hold_azimuth = None;
        self.s_proj = 0.0;
    }

    /// Points every `spacing` m along the path from the last projection on, for `length`
    /// m (fewer at the path's end; the end itself included); empty when idle.
    pub fn points_ahead(&self, length: f64, spacing: f64) -> Vec<(f64, f64)> {
        if self.path.is_empty() || !(spacing > 0.0 && length >= 0.0) {
            return vec![];
        }
        let end = (self.s_proj + length).min(self.total_length());
        let mut out = vec![];
        let mut s = self.s_proj;
        while s < end {
            out.push(self.point_at(s));
            s += spacing;
        }
        out.push(self.point_at(end));
        out
    }

    /// Arc length of the last projection on the path (m).
    pub fn progress(&self) -> f64 {
        self.s_proj
    }

    /// The path's total length (m).
    pub fn length(&self) -> f64 {
        self.total_length()
    }

    /// The point `ahead` m along the path beyond the last projection (clamped to its end).
    pub fn point_ahead(&self, ahead: f64) -> Option<(f64, f64)> {
        (!self.path.is_empty()).then(|| self.point_at(self.s_proj + ahead))
    }

    /// The path being followed (empty when idle).
    pub fn path(&self) -> &[(f64, f64)] {
        &self.path
    }

    /// Current status.
    pub fn status(&self) -> FollowStatus {
        self.status
    }

    /// The configuration.
    pub fn config(&self) -> &FollowerConfig {
        &self.cfg
    }

    fn total_length(&self) -> f64 {
        self.arc.last().copied().unwrap_or(0.0)
    }

    /// Point at arc length `s` (clamped to the path).
    fn point_at(&self, s: f64) -> (f64, f64) {
        let n = self.path.len();
        if n == 1 || s <= 0.0 {
            return self.path[0];
        }
        if s >= self.total_length() {
            return self.path[n - 1];
        }
        let i = self
            .arc
            .partition_point(|&a| a <= s)
            .saturating_sub(1)
            .min(n - 2);
        let len = self.arc[i + 1] - self.arc[i];
        let t = if len > 0.0 {
            (s - self.arc[i]) / len
        } else {
            0.0
        };
        let (a, b) = (self.path[i], self.path[i + 1]);
        (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
    }

    /// Projection: (segment, arc length at the projection, distance).
    fn locate(&mut self, p: (f64, f64)) -> (usize, f64, f64) {
        let n = self.path.len();
        if n == 1 {
            let d = ((p.0 - self.path[0].0).powi(2) + (p.1 - self.path[0].1).powi(2)).sqrt();
            return (0, 0.0, d);
        }
        // First call: the whole path; then forward from the last segment over a window.
        let (start, horizon) = match self.segment {
            None => (0, f64::INFINITY),
            Some(i) => (i, self.arc[i] + 4.0 * self.cfg.lookahead + 1.0),
        };
        let mut best = (start, self.arc[start], f64::INFINITY);
        for i in start..n - 1 {
            if self.arc[i] > horizon {
                break;
            }
            let (t, d) = project(p, self.path[i], self.path[i + 1]);
            if d < best.2 {
                best = (i, self.arc[i] + t * (self.arc[i + 1] - self.arc[i]), d);
            }
        }
        self.segment = Some(best.0);
        best
    }

    /// The reference for the robot at `pose`. Non-finite poses are refused.
    pub fn update(&mut self, pose: &Pose2) -> Result<FollowerOutput, ControlError> {
        crate::types::check_pose(pose)?;
        let stop = |azimuth: f64, status, target| FollowerOutput {
            reference: MotionReference {
                v: 0.0,
                azimuth,
                yaw_rate: 0.0,
            },
            status,
            remaining: 0.0,
            cross_track: 0.0,
            target,
        };
        if self.status == FollowStatus::Idle || self.path.is_empty() {
            let hold = *self.hold_azimuth.get_or_insert(pose.theta);
            return Ok(stop(hold, FollowStatus::Idle, (pose.x, pose.y)));
        }
        let goal = self.path[self.path.len() - 1];
        if self.status == FollowStatus::Arrived {
            let hold = *self.hold_azimuth.get_or_insert(pose.theta);
            return Ok(stop(hold, FollowStatus::Arrived, goal));
        }
        let p = (pose.x, pose.y);
        let (_, s_proj, cross_track) = self.locate(p);
        self.s_proj = s_proj;
        let c = &self.cfg;
        let remaining = (self.total_length() - s_proj).max(0.0);
        let to_goal = ((goal.0 - p.0).powi(2) + (goal.1 - p.1).powi(2)).sqrt();
        if to_goal < c.goal_tolerance && remaining < c.goal_tolerance + c.lookahead {
            self.status = FollowStatus::Arrived;
            self.hold_azimuth = Some(pose.theta);
            let mut out = stop(pose.theta, FollowStatus::Arrived, goal);
            out.cross_track = cross_track;
            return Ok(out);
        }
        let target = self.point_at(s_proj + c.lookahead);
        let (dx, dy) = (target.0 - p.0, target.1 - p.1);
        let dist = (dx * dx + dy * dy).sqrt().max(1e-6);
        let bearing = dy.atan2(dx);
        let alpha = wrap_angle(bearing - pose.theta);
        let kappa = 2.0 * alpha.sin() / dist.max(c.goal_tolerance);
        let d_end = remaining.max(to_goal);
        let mut v = (c.max_speed * (d_end / c.slow_down_distance).min(1.0)).max(c.min_speed);
        if kappa.abs() > 1e-9 {
            v = v.min(c.max_yaw_rate / kappa.abs());
        }
        if alpha.abs() > c.rotate_in_place_angle {
            v = 0.0;
        }
        let yaw_rate = (v * kappa).clamp(-c.max_yaw_rate, c.max_yaw_rate);
        Ok(FollowerOutput {
            reference: MotionReference {
                v,
                azimuth: bearing,
                yaw_rate,
            },
            status: FollowStatus::Following,
            remaining,
            cross_track,
            target,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_empty_and_non_finite_paths() {
        let mut f = PathFollower::new(FollowerConfig::default()).unwrap();
        assert_eq!(f.set_path(&[]), Err(ControlError::EmptyPath));
        assert_eq!(
            f.set_path(&[(0.0, 0.0), (1.0, f64::NAN)]),
            Err(ControlError::NonFinitePoint { index: 1 })
        );
        assert_eq!(
            f.set_goal((f64::INFINITY, 0.0)),
            Err(ControlError::NonFinitePoint { index: 0 })
        );
        assert_eq!(f.status(), FollowStatus::Idle);
        let pose = Pose2 {
            x: 0.0,
            y: 0.0,
            theta: 0.3,
        };
        let out = f.update(&pose).unwrap();
        assert_eq!(out.reference.v, 0.0);
        assert_eq!(out.reference.azimuth, 0.3);
        assert!(f
            .update(&Pose2 {
                x: f64::NAN,
                ..pose
            })
            .is_err());
    }

    #[test]
    fn pursues_the_lookahead_point_and_slows_at_the_end() {
        let cfg = FollowerConfig::default();
        let mut f = PathFollower::new(cfg.clone()).unwrap();
        f.set_path(&[(0.0, 0.0), (10.0, 0.0)]).unwrap();
        // On the path heading along it: full speed, azimuth 0, no turn.
        let out = f
            .update(&Pose2 {
                x: 2.0,
                y: 0.0,
                theta: 0.0,
            })
            .unwrap();
        assert_eq!(out.target, (2.6, 0.0));
        assert!((out.reference.v - cfg.max_speed).abs() < 1e-12);
        assert!(out.reference.azimuth.abs() < 1e-12 && out.reference.yaw_rate.abs() < 1e-12);
        // 0.3 m to the right of the path: steer left towards (5.6, 0), kappa = 2 sin a / L.
        let out = f
            .update(&Pose2 {
                x: 5.0,
                y: -0.3,
                theta: 0.0,
            })
            .unwrap();
        let alpha = (0.3f64).atan2(0.6);
        let l = (0.36f64 + 0.09).sqrt();
        assert!((out.reference.azimuth - alpha).abs() < 1e-12);
        assert!((out.cross_track - 0.3).abs() < 1e-12);
        let kappa = 2.0 * alpha.sin() / l;
        assert!((out.reference.yaw_rate - out.reference.v * kappa).abs() < 1e-12);
        // 0.5 m before the end: half speed.
        let out = f
            .update(&Pose2 {
                x: 9.5,
                y: 0.0,
                theta: 0.0,
            })
            .unwrap();
        assert!((out.reference.v - 0.5 * cfg.max_speed).abs() < 1e-12);
        // Within tolerance: arrived and stopped, and it stays so.
        let out = f
            .update(&Pose2 {
                x: 9.95,
                y: 0.02,
                theta: 0.1,
            })
            .unwrap();
        assert_eq!(out.status, FollowStatus::Arrived);
        assert_eq!(out.reference.v, 0.0);
        let out = f
            .update(&Pose2 {
                x: 9.0,
                y: 0.0,
                theta: 0.2,
            })
            .unwrap();
        assert_eq!(out.status, FollowStatus::Arrived);
        assert_eq!((out.reference.v, out.reference.azimuth), (0.0, 0.1));
    }

    #[test]
    fn turns_in_place_when_the_goal_is_behind() {
        let mut f = PathFollower::new(FollowerConfig::default()).unwrap();
        f.set_goal((-3.0, 0.0)).unwrap();
        let out = f.update(&Pose2::default()).unwrap();
        assert_eq!(out.reference.v, 0.0);
        assert!((out.reference.azimuth.abs() - std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(out.status, FollowStatus::Following);
    }

    #[test]
    fn projection_moves_forward_only() {
        // A hairpin: the return leg passes 0.4 m from the outbound leg.
        let path = [(0.0, 0.0), (5.0, 0.0), (5.0, 0.4), (0.0, 0.4)];
        let mut f = PathFollower::new(FollowerConfig::default()).unwrap();
        f.set_path(&path).unwrap();
        let out = f
            .update(&Pose2 {
                x: 1.0,
                y: 0.1,
                theta: 0.0,
            })
            .unwrap();
        assert!(out.remaining > 9.0, "{}", out.remaining);
        // Near the return leg but the follower was on the outbound leg: no short cut.
        let out = f
            .update(&Pose2 {
                x: 1.5,
                y: 0.3,
                theta: 0.0,
            })
            .unwrap();
        assert!(out.remaining > 8.0, "{}", out.remaining);
    }
}
