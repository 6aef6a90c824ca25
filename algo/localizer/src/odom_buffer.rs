//! A short history of odometry poses, interpolated at the stamps of bearing measurements.

use std::collections::VecDeque;

use nalgebra::{Isometry2, UnitComplex, Vector2};

/// Odometry poses (`odom_from_base`) by time, oldest first.
#[derive(Debug, Clone)]
pub struct OdomBuffer {
    poses: VecDeque<(f64, Isometry2<f64>)>,
    /// Seconds of history kept.
    horizon: f64,
    /// Distance travelled (m) since the buffer was created or reset, by time.
    travelled: VecDeque<f64>,
}

impl OdomBuffer {
    /// Keeps `horizon` seconds of poses.
    pub fn new(horizon: f64) -> OdomBuffer {
        OdomBuffer {
            poses: VecDeque::new(),
            horizon,
            travelled: VecDeque::new(),
        }
    }

    /// Appends a pose; a stamp older than the newest one restarts the history (the clock
    /// jumped back: a simulator reset or a replayed bag). Returns true when it restarted.
    pub fn push(&mut self, t: f64, pose: Isometry2<f64>) -> bool {
        let mut restarted = false;
        if let Some(&(last_t, last)) = self.poses.back() {
            if t < last_t {
                self.clear();
                restarted = true;
            } else {
                let d = (pose.translation.vector - last.translation.vector).norm();
                let total = self.travelled.back().copied().unwrap_or(0.0) + d;
                self.poses.push_back((t, pose));
                self.travelled.push_back(total);
                while self
                    .poses
                    .front()
                    .is_some_and(|&(t0, _)| t - t0 > self.horizon)
                {
                    self.poses.pop_front();
                    self.travelled.pop_front();
                }
                return false;
            }
        }
        self.poses.push_back((t, pose));
        self.travelled.push_back(0.0);
        restarted
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.poses.clear();
        self.travelled.clear();
    }

    /// The newest pose and its stamp.
    pub fn latest(&self) -> Option<(f64, Isometry2<f64>)> {
        self.poses.back().copied()
    }

    /// The oldest stamp kept.
    pub fn first(&self) -> Option<f64> {
        self.poses.front().map(|&(t, _)| t)
    }

    /// Distance travelled by the newest pose (m, since the history started).
    pub fn travelled(&self) -> f64 {
        self.travelled.back().copied().unwrap_or(0.0)
    }

    /// The pose at `t` (linear interpolation of position, shortest-arc interpolation of
    /// heading) and the distance travelled by then; `None` when `t` is more than `slack`
    /// seconds outside the history.
    pub fn at(&self, t: f64, slack: f64) -> Option<(Isometry2<f64>, f64)> {
        let (t0, p0) = *self.poses.front()?;
        let (t1, p1) = *self.poses.back()?;
        if t < t0 - slack || t > t1 + slack {
            return None;
        }
        if t <= t0 {
            return Some((p0, self.travelled[0]));
        }
        if t >= t1 {
            return Some((p1, self.travelled()));
        }
        // First index with stamp >= t.
        let k = self.poses.partition_point(|&(s, _)| s < t);
        let (ta, a) = self.poses[k - 1];
        let (tb, b) = self.poses[k];
        let f = if tb > ta { (t - ta) / (tb - ta) } else { 1.0 };
        let pos: Vector2<f64> = a.translation.vector.lerp(&b.translation.vector, f);
        let dyaw = (b.rotation * a.rotation.inverse()).angle();
        let yaw = UnitComplex::new(a.rotation.angle() + f * dyaw);
        let dist = self.travelled[k - 1] + f * (self.travelled[k] - self.travelled[k - 1]);
        Some((Isometry2::from_parts(pos.into(), yaw), dist))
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
