//! The rotation-invariant task state and the action geometry.
//!
//! Frame: origin at the circle's centre `c`, unit axis `u` from `c` toward the attacker,
//! `v = (-u_y, u_x)` (the attacker always lies on the positive `u` ray; if it sits on the
//! centre, `u = (1, 0)`). The seven numbers, SI units:
//!
//! | # | name  | meaning                                   | kind     | clamp            |
//! |---|-------|-------------------------------------------|----------|------------------|
//! | 0 | `r_a` | attacker distance from `c`                | distance | `[0, max_distance]` |
//! | 1 | `d_u` | defender position along `u`               | distance | `±max_distance`  |
//! | 2 | `d_v` | defender position along `v`               | distance | `±max_distance`  |
//! | 3 | `a_u` | attacker velocity along `u`               | velocity | `±max_speed`     |
//! | 4 | `a_v` | attacker velocity along `v`               | velocity | `±max_speed`     |
//! | 5 | `e_u` | defender velocity along `u`               | velocity | `±max_speed`     |
//! | 6 | `e_v` | defender velocity along `v`               | velocity | `±max_speed`     |
//!
//! Actions: seven points evenly spread on the line through `c` along `v`, of length
//! `line_factor * r_a` (3 in the paper): `p_i = c + v (i / 6 - 1/2) line_factor r_a`, `i` in
//! `0..7` (point 3 is the centre). "The attacker's distance to the circle" is read as the
//! distance to the circle's centre. The defender goes to the point bisecting the segment
//! from the attacker to `p_i`: `(x_a + p_i) / 2`.

use nalgebra::Vector2;

use crate::error::{LearningError, Result};
use crate::tiles::{NUM_ACTIONS, STATE_DIMS};

/// Position and velocity of a robot (map frame, m and m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// Position (m).
    pub position: Vector2<f64>,
    /// Velocity (m/s).
    pub velocity: Vector2<f64>,
}

impl RobotState {
    /// Errors if any component is NaN or infinite.
    pub fn check(&self, what: &'static str) -> Result<()> {
        if self
            .position
            .iter()
            .chain(self.velocity.iter())
            .all(|x| x.is_finite())
        {
            Ok(())
        } else {
            Err(LearningError::NonFinite { what })
        }
    }
}

/// The 7-dimensional task state (see the module documentation for the order).
pub type TaskState = [f64; STATE_DIMS];

/// Clamping limits of the task state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateLimits {
    /// Largest distance magnitude (m).
    pub max_distance: f64,
    /// Largest velocity component magnitude (m/s).
    pub max_speed: f64,
}

/// The task frame: circle centre and the axes toward / across the attacker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskFrame {
    center: Vector2<f64>,
    u: Vector2<f64>,
    v: Vector2<f64>,
    attacker_distance: f64,
}

impl TaskFrame {
    /// The frame for an attacker at `attacker` (both inputs must be finite).
    pub fn new(center: Vector2<f64>, attacker: Vector2<f64>) -> Result<Self> {
        if !(center.iter().chain(attacker.iter()).all(|x| x.is_finite())) {
            return Err(LearningError::NonFinite {
                what: "frame centre or attacker position",
            });
        }
        let d = attacker - center;
        let r = d.norm();
        let u = if r > 1e-9 {
            d / r
        } else {
            Vector2::new(1.0, 0.0)
        };
        Ok(TaskFrame {
            center,
            u,
            v: Vector2::new(-u.y, u.x),
            attacker_distance: r,
        })
    }

    /// The attacker's distance from the centre (m).
    pub fn attacker_distance(&self) -> f64 {
        self.attacker_distance
    }

    /// Unit axis from the centre toward the attacker.
    pub fn u(&self) -> Vector2<f64> {
        self.u
    }

    /// The 7 numbers for these robot states, clamped to `limits`. Non-finite inputs are
    /// errors (checked by the caller's [`RobotState::check`]; here they clamp to 0).
    pub fn state(
        &self,
        attacker: &RobotState,
        defender: &RobotState,
        limits: &StateLimits,
    ) -> TaskState {
        let dd = defender.position - self.center;
        let cl = |x: f64, m: f64| if x.is_finite() { x.clamp(-m, m) } else { 0.0 };
        let (md, mv) = (limits.max_distance, limits.max_speed);
        [
            cl(self.attacker_distance, md).max(0.0),
            cl(dd.dot(&self.u), md),
            cl(dd.dot(&self.v), md),
            cl(attacker.velocity.dot(&self.u), mv),
            cl(attacker.velocity.dot(&self.v), mv),
            cl(defender.velocity.dot(&self.u), mv),
            cl(defender.velocity.dot(&self.v), mv),
        ]
    }

    /// Action point `i` (0..7) on the line of length `line_factor * r_a`.
    pub fn action_point(&self, i: usize, line_factor: f64) -> Result<Vector2<f64>> {
        if i >= NUM_ACTIONS {
            return Err(LearningError::BadAction {
                action: i,
                actions: NUM_ACTIONS,
            });
        }
        let s = (i as f64 / (NUM_ACTIONS - 1) as f64 - 0.5) * line_factor * self.attacker_distance;
        Ok(self.center + self.v * s)
    }
}

/// The defender's navigation target for action point `point`: the midpoint of the segment
/// from the attacker to the point.
pub fn defender_target(attacker: Vector2<f64>, point: Vector2<f64>) -> Vector2<f64> {
    (attacker + point) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIM: StateLimits = StateLimits {
        max_distance: 6.0,
        max_speed: 4.0,
    };

    fn robot(x: f64, y: f64, vx: f64, vy: f64) -> RobotState {
        RobotState {
            position: Vector2::new(x, y),
            velocity: Vector2::new(vx, vy),
        }
    }

    #[test]
    fn state_is_rotation_invariant() {
        let c = Vector2::new(4.0, 3.0);
        let a = robot(1.5, 0.2, 0.3, -0.1);
        let d = robot(0.7, -0.4, -0.2, 0.5);
        let base = TaskFrame::new(c, c + a.position).unwrap().state(
            &RobotState {
                position: c + a.position,
                ..a
            },
            &RobotState {
                position: c + d.position,
                ..d
            },
            &LIM,
        );
        for angle in [0.7f64, 2.0, -2.9] {
            let rot = nalgebra::Rotation2::new(angle);
            let ra = RobotState {
                position: c + rot * a.position,
                velocity: rot * a.velocity,
            };
            let rd = RobotState {
                position: c + rot * d.position,
                velocity: rot * d.velocity,
            };
            let s = TaskFrame::new(c, ra.position)
                .unwrap()
                .state(&ra, &rd, &LIM);
            for k in 0..STATE_DIMS {
                assert!(
                    (s[k] - base[k]).abs() < 1e-12,
                    "dim {k}: {} vs {}",
                    s[k],
                    base[k]
                );
            }
        }
        assert!((base[0] - a.position.norm()).abs() < 1e-12);
    }

    #[test]
    fn action_points_span_three_times_the_distance_perpendicular() {
        let c = Vector2::new(1.0, 1.0);
        let f = TaskFrame::new(c, Vector2::new(1.0, 3.0)).unwrap(); // r_a = 2, u = +y
        let p0 = f.action_point(0, 3.0).unwrap();
        let p6 = f.action_point(6, 3.0).unwrap();
        assert!(((p6 - p0).norm() - 6.0).abs() < 1e-12);
        assert!((f.action_point(3, 3.0).unwrap() - c).norm() < 1e-12);
        for i in 0..7 {
            let p = f.action_point(i, 3.0).unwrap();
            assert!(
                (p - c).dot(&f.u()).abs() < 1e-12,
                "not on the perpendicular"
            );
        }
        assert!(f.action_point(7, 3.0).is_err());
        let t = defender_target(Vector2::new(1.0, 3.0), p6);
        assert!((t - (Vector2::new(1.0, 3.0) + p6) / 2.0).norm() < 1e-15);
    }

    #[test]
    fn out_of_range_states_clamp_and_degenerate_frames_do_not_panic() {
        let c = Vector2::zeros();
        let a = robot(50.0, 0.0, 30.0, 0.0);
        let d = robot(-40.0, 9.0, 0.0, -20.0);
        let s = TaskFrame::new(c, a.position).unwrap().state(&a, &d, &LIM);
        assert_eq!(s, [6.0, -6.0, 6.0, 4.0, 0.0, 0.0, -4.0]);
        // Attacker on the centre: a fixed axis.
        let f = TaskFrame::new(c, c).unwrap();
        assert_eq!(f.u(), Vector2::new(1.0, 0.0));
        assert!(TaskFrame::new(c, Vector2::new(f64::NAN, 0.0)).is_err());
        assert!(robot(0.0, f64::INFINITY, 0.0, 0.0).check("x").is_err());
    }
}
