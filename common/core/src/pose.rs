//! The planar pose shared by the filters, the controller and the navigation layer.

use nalgebra::{Isometry2, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::angle::wrap_angle;

/// A planar pose: x, y (m) and heading `theta` (rad, counter-clockwise from the frame's x
/// axis). As a transform it is `parent_from_body`; the variable's name says which frames.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Heading (rad).
    pub theta: f64,
}

impl Pose2 {
    /// A pose from its parts.
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose2 { x, y, theta }
    }

    /// Whether all three parts are finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// `self * other`: `other` expressed in `self`'s frame, moved to `self`'s parent frame
    /// (`map_from_a * a_from_b = map_from_b`). The heading is wrapped.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2 {
            x: self.x + c * other.x - s * other.y,
            y: self.y + s * other.x + c * other.y,
            theta: wrap_angle(self.theta + other.theta),
        }
    }

    /// `self^-1 * other`: the pose of `other` in `self`'s frame (an odometry increment when
    /// both are odometry poses, `before.between(after)`).
    pub fn between(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        let (dx, dy) = (other.x - self.x, other.y - self.y);
        Pose2 {
            x: c * dx + s * dy,
            y: -s * dx + c * dy,
            theta: wrap_angle(other.theta - self.theta),
        }
    }

    /// The inverse transform (`body_from_parent`).
    pub fn inverse(&self) -> Pose2 {
        self.between(&Pose2::default())
    }

    /// A point given in the body frame, in the parent frame.
    pub fn transform_point(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.theta.sin_cos();
        (self.x + c * x - s * y, self.y + s * x + c * y)
    }

    /// As a vector (x, y, theta).
    pub fn to_vector(&self) -> Vector3<f64> {
        Vector3::new(self.x, self.y, self.theta)
    }

    /// As nalgebra's isometry (what the SLAM back end works on).
    pub fn to_isometry(&self) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(self.x, self.y), self.theta)
    }

    /// From nalgebra's isometry (heading in (-pi, pi]).
    pub fn from_isometry(iso: &Isometry2<f64>) -> Pose2 {
        Pose2::new(
            iso.translation.x,
            iso.translation.y,
            wrap_angle(iso.rotation.angle()),
        )
    }

    /// Euclidean distance between the positions (m).
    pub fn distance(&self, other: &Pose2) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: &Pose2, b: &Pose2) -> bool {
        (a.x - b.x).abs() < 1e-12
            && (a.y - b.y).abs() < 1e-12
            && wrap_angle(a.theta - b.theta).abs() < 1e-12
    }

    #[test]
    fn compose_and_between_are_inverse_and_agree_with_nalgebra() {
        let a = Pose2::new(1.0, 2.0, 0.7);
        let d = Pose2::new(0.3, -0.2, 2.9);
        let b = a.compose(&d);
        assert!(close(&a.between(&b), &d));
        assert!(close(&a.compose(&a.inverse()), &Pose2::default()));
        let iso = a.to_isometry() * d.to_isometry();
        assert!(close(&Pose2::from_isometry(&iso), &b));
        let (px, py) = a.transform_point(0.3, -0.2);
        assert!((px - b.x).abs() < 1e-12 && (py - b.y).abs() < 1e-12);
        assert!(b.theta > -std::f64::consts::PI && b.theta <= std::f64::consts::PI);
        assert!((a.distance(&Pose2::new(4.0, 6.0, 0.0)) - 5.0).abs() < 1e-12);
        assert!(!Pose2::new(f64::NAN, 0.0, 0.0).is_finite());
        // Known answer: facing +y, one metre forward is +y.
        let q = Pose2::new(0.0, 0.0, FRAC_PI_2).compose(&Pose2::new(1.0, 0.0, 0.0));
        assert!(q.x.abs() < 1e-12 && (q.y - 1.0).abs() < 1e-12);
    }
}
