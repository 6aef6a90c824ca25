//! Kinematic differential drive: velocity commands with speed and acceleration limits,
//! integrated exactly along circular arcs.

use nalgebra::{Isometry2, Vector2};

/// Limits and geometry of a kinematic differential-drive robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveLimits {
    /// Forward speed limit (m/s); 0.4 m/s for exploration runs (spec).
    pub max_linear: f64,
    /// Turn rate limit (rad/s); 1.5 rad/s, a typical indoor base.
    pub max_angular: f64,
    /// Linear acceleration limit (m/s^2); 1.0 m/s^2: reaches 0.4 m/s in 0.4 s.
    pub max_linear_acc: f64,
    /// Angular acceleration limit (rad/s^2); 3.0 rad/s^2.
    pub max_angular_acc: f64,
}

impl Default for DriveLimits {
    fn default() -> Self {
        DriveLimits {
            max_linear: 0.4,
            max_angular: 1.5,
            max_linear_acc: 1.0,
            max_angular_acc: 3.0,
        }
    }
}

impl DriveLimits {
    /// Rejects non-positive or non-finite limits, naming the field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("max_linear", self.max_linear),
            ("max_angular", self.max_angular),
            ("max_linear_acc", self.max_linear_acc),
            ("max_angular_acc", self.max_angular_acc),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, got {v}"));
            }
        }
        Ok(())
    }
}

/// Body velocity (forward m/s, counter-clockwise rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist2 {
    pub v: f64,
    pub w: f64,
}

impl Twist2 {
    /// Whether both components are finite.
    pub fn is_finite(&self) -> bool {
        self.v.is_finite() && self.w.is_finite()
    }
}

fn approach(current: f64, target: f64, max_step: f64) -> f64 {
    current + (target - current).clamp(-max_step, max_step)
}

/// The velocity after `dt` seconds of following `command` from `current` under `limits`
/// (targets clamped to the speed limits, changes to the acceleration limits).
pub fn limit_velocity(current: Twist2, command: Twist2, limits: &DriveLimits, dt: f64) -> Twist2 {
    let v_target = command.v.clamp(-limits.max_linear, limits.max_linear);
    let w_target = command.w.clamp(-limits.max_angular, limits.max_angular);
    Twist2 {
        v: approach(current.v, v_target, limits.max_linear_acc * dt),
        w: approach(current.w, w_target, limits.max_angular_acc * dt),
    }
}

/// Moves `pose` (map_from_base) by the body twist for `dt` seconds along the exact arc.
pub fn integrate(pose: &Isometry2<f64>, twist: Twist2, dt: f64) -> Isometry2<f64> {
    let dtheta = twist.w * dt;
    let ds = twist.v * dt;
    // Displacement in the body frame at the start of the step.
    let (dx, dy) = if dtheta.abs() < 1e-9 {
        (ds * (1.0 - dtheta * dtheta / 6.0), ds * dtheta / 2.0)
    } else {
        let r = ds / dtheta;
        (r * dtheta.sin(), r * (1.0 - dtheta.cos()))
    };
    let step = Isometry2::new(Vector2::new(dx, dy), dtheta);
    pose * step
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn straight_and_turn_in_place() {
        let p = Isometry2::new(Vector2::new(1.0, 2.0), PI / 2.0);
        let q = integrate(&p, Twist2 { v: 0.5, w: 0.0 }, 2.0);
        assert!((q.translation.vector - Vector2::new(1.0, 3.0)).norm() < 1e-12);
        let r = integrate(&p, Twist2 { v: 0.0, w: 1.0 }, PI / 2.0);
        assert!((r.translation.vector - p.translation.vector).norm() < 1e-12);
        assert!((r.rotation.angle() - PI).abs() < 1e-12 || (r.rotation.angle() + PI).abs() < 1e-12);
    }

    #[test]
    fn arc_closes_a_circle() {
        // v / w = 1 m radius; 100 steps of a full turn end where they began.
        let mut p = Isometry2::identity();
        let tw = Twist2 { v: 1.0, w: 1.0 };
        for _ in 0..100 {
            p = integrate(&p, tw, 2.0 * PI / 100.0);
        }
        assert!(p.translation.vector.norm() < 1e-9, "{:?}", p.translation);
        // A quarter turn ends at (1, 1).
        let q = integrate(&Isometry2::identity(), tw, PI / 2.0);
        assert!((q.translation.vector - Vector2::new(1.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn limits_clamp_speed_and_acceleration() {
        let l = DriveLimits::default();
        let mut v = Twist2::default();
        let cmd = Twist2 { v: 2.0, w: -9.0 };
        v = limit_velocity(v, cmd, &l, 0.1);
        assert!((v.v - 0.1).abs() < 1e-12 && (v.w + 0.3).abs() < 1e-12);
        for _ in 0..100 {
            v = limit_velocity(v, cmd, &l, 0.1);
        }
        assert_eq!((v.v, v.w), (0.4, -1.5));
        assert!(DriveLimits {
            max_linear: 0.0,
            ..l
        }
        .validate()
        .is_err());
        assert!(DriveLimits {
            max_angular_acc: f64::NAN,
            ..l
        }
        .validate()
        .is_err());
    }
}
