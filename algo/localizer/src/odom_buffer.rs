//! A short history of odometry poses, interpolated at the stamps of bearing measurements.

use multibot_core::History;
use nalgebra::{Isometry2, UnitComplex, Vector2};

/// Odometry poses (`odom_from_base`) by time, oldest first, each with the distance
/// travelled (m) since the history started.
#[derive(Debug, Clone)]
pub struct OdomBuffer {
    poses: History<(Isometry2<f64>, f64)>,
}

impl OdomBuffer {
    /// Keeps `horizon` seconds of poses.
    pub fn new(horizon: f64) -> OdomBuffer {
        OdomBuffer {
            poses: History::new(horizon),
        }
    }

    /// Appends a pose; a stamp older than the newest one restarts the history (the clock
    /// jumped back: a simulator reset or a replayed bag). Returns true when it restarted.
    pub fn push(&mut self, t: f64, pose: Isometry2<f64>) -> bool {
        let total = match self.poses.latest() {
            Some(&(last_t, (last, travelled))) if t >= last_t => {
                travelled + (pose.translation.vector - last.translation.vector).norm()
            }
            _ => 0.0,
        };
        self.poses.push(t, (pose, total))
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.poses.clear();
    }

    /// The newest pose and its stamp.
    pub fn latest(&self) -> Option<(f64, Isometry2<f64>)> {
        self.poses.latest().map(|&(t, (p, _))| (t, p))
    }

    /// The oldest stamp kept.
    pub fn first(&self) -> Option<f64> {
        self.poses.first().map(|&(t, _)| t)
    }

    /// Distance travelled by the newest pose (m, since the history started).
    pub fn travelled(&self) -> f64 {
        self.poses.latest().map_or(0.0, |&(_, (_, d))| d)
    }

    /// The pose at `t` (linear interpolation of position, shortest-arc interpolation of
    /// heading) and the distance travelled by then; `None` when `t` is more than `slack`
    /// seconds outside the history.
    pub fn at(&self, t: f64, slack: f64) -> Option<(Isometry2<f64>, f64)> {
        let b = self.poses.bracket(t, slack)?;
        let (_, (a, da)) = *b.before;
        let (_, (c, dc)) = *b.after;
        if b.fraction == 0.0 {
            return Some((a, da));
        }
        if b.fraction == 1.0 {
            return Some((c, dc));
        }
        let f = b.fraction;
        let pos: Vector2<f64> = a.translation.vector.lerp(&c.translation.vector, f);
        let dyaw = (c.rotation * a.rotation.inverse()).angle();
        let yaw = UnitComplex::new(a.rotation.angle() + f * dyaw);
        Some((Isometry2::from_parts(pos.into(), yaw), da + f * (dc - da)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_position_heading_and_distance() {
        let mut b = OdomBuffer::new(10.0);
        b.push(0.0, Isometry2::new(Vector2::new(0.0, 0.0), 3.0));
        b.push(1.0, Isometry2::new(Vector2::new(1.0, 0.0), -3.0)); // across +-pi
        let (p, d) = b.at(0.25, 0.0).unwrap();
        assert!((p.translation.x - 0.25).abs() < 1e-12);
        assert!((d - 0.25).abs() < 1e-12);
        // Shortest arc: 3.0 -> -3.0 goes through pi (+0.283 rad), not through 0.
        let expect = 3.0 + 0.25 * (2.0 * std::f64::consts::PI - 6.0);
        assert!((p.rotation.angle() - expect).abs() < 1e-12);
        assert!(b.at(1.5, 0.2).is_none() && b.at(1.1, 0.2).is_some());
    }

    #[test]
    fn keeps_the_horizon_and_restarts_when_time_goes_back() {
        let mut b = OdomBuffer::new(2.0);
        for k in 0..50 {
            b.push(
                k as f64 * 0.1,
                Isometry2::new(Vector2::new(k as f64 * 0.1, 0.0), 0.0),
            );
        }
        assert!(b.at(2.0, 0.0).is_none() && b.at(3.0, 0.0).is_some());
        assert!((b.travelled() - 4.9).abs() < 1e-9);
        assert!(b.push(1.0, Isometry2::identity()));
        assert_eq!(b.travelled(), 0.0);
        assert!(b.at(1.0, 0.0).is_some() && b.at(3.0, 0.0).is_none());
    }
}
