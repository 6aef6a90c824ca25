//! Conversions between the message types and nalgebra: the only place they live.

use nalgebra::{Isometry2, Isometry3, Matrix3, Point2, Translation3, UnitQuaternion, Vector2};

use crate::geometry_msgs::{Point, Pose, PoseWithCovariance, Quaternion, Transform, Vector3};
use crate::FixedArray;

impl From<&Quaternion> for UnitQuaternion<f64> {
    /// Normalises; an all-zero quaternion (a common uninitialised value) becomes the identity.
    fn from(q: &Quaternion) -> Self {
        let raw = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
        if raw.norm() < 1e-12 || !raw.norm().is_finite() {
            UnitQuaternion::identity()
        } else {
            UnitQuaternion::from_quaternion(raw)
        }
    }
}

impl From<&UnitQuaternion<f64>> for Quaternion {
    fn from(q: &UnitQuaternion<f64>) -> Self {
        Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

impl From<&Pose> for Isometry3<f64> {
    fn from(p: &Pose) -> Self {
        Isometry3::from_parts(
            Translation3::new(p.position.x, p.position.y, p.position.z),
            (&p.orientation).into(),
        )
    }
}

impl From<&Isometry3<f64>> for Pose {
    fn from(iso: &Isometry3<f64>) -> Self {
        let t = iso.translation.vector;
        Pose {
            position: Point {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            orientation: (&iso.rotation).into(),
        }
    }
}

impl From<&Pose> for Isometry2<f64> {
    /// Planar projection: x, y and yaw.
    fn from(p: &Pose) -> Self {
        Isometry2::new(
            Vector2::new(p.position.x, p.position.y),
            p.orientation.yaw(),
        )
    }
}

impl From<&Isometry2<f64>> for Pose {
    fn from(iso: &Isometry2<f64>) -> Self {
        Pose::planar(iso.translation.x, iso.translation.y, iso.rotation.angle())
    }
}

impl From<&Isometry2<f64>> for Transform {
    fn from(iso: &Isometry2<f64>) -> Self {
        Transform {
            translation: Vector3 {
                x: iso.translation.x,
                y: iso.translation.y,
                z: 0.0,
            },
            rotation: Quaternion::from_yaw(iso.rotation.angle()),
        }
    }
}

impl From<&Transform> for Isometry2<f64> {
    fn from(t: &Transform) -> Self {
        Isometry2::new(
            Vector2::new(t.translation.x, t.translation.y),
            t.rotation.yaw(),
        )
    }
}

impl From<Point2<f64>> for Point {
    fn from(p: Point2<f64>) -> Self {
        Point {
            x: p.x,
            y: p.y,
            z: 0.0,
        }
    }
}

/// Indices of x, y and yaw in a row-major 6x6 ROS pose covariance.
const PLANAR: [usize; 3] = [0, 1, 5];

/// A ROS 6x6 pose covariance from a planar (x, y, yaw) covariance. The unobserved
/// z / roll / pitch variances are set to `unobserved_variance` (large: "not estimated").
pub fn covariance_from_planar(cov: &Matrix3<f64>, unobserved_variance: f64) -> FixedArray<f64, 36> {
    let mut out = [0.0; 36];
    for i in [2, 3, 4] {
        out[i * 6 + i] = unobserved_variance;
    }
    for (r, &ri) in PLANAR.iter().enumerate() {
        for (c, &ci) in PLANAR.iter().enumerate() {
            out[ri * 6 + ci] = cov[(r, c)];
        }
    }
    FixedArray(out)
}

/// The planar (x, y, yaw) block of a ROS 6x6 pose covariance.
pub fn planar_covariance(cov: &FixedArray<f64, 36>) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| cov[PLANAR[r] * 6 + PLANAR[c]])
}

impl PoseWithCovariance {
    /// A planar pose with its (x, y, yaw) covariance.
    pub fn planar(pose: &Isometry2<f64>, cov: &Matrix3<f64>) -> Self {
        PoseWithCovariance {
            pose: pose.into(),
            covariance: covariance_from_planar(cov, 1e6),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn yaw_round_trips_through_quaternion_and_isometry() {
        for k in -7..=7 {
            let yaw = k as f64 * PI / 7.0 * 0.999;
            let q = Quaternion::from_yaw(yaw);
            assert!((q.yaw() - yaw).abs() < 1e-12);
            let iso = Isometry2::new(Vector2::new(1.5, -2.0), yaw);
            let back: Isometry2<f64> = (&Pose::from(&iso)).into();
            assert!((back.rotation.angle() - yaw).abs() < 1e-12);
            assert!((back.translation.vector - iso.translation.vector).norm() < 1e-12);
            let iso3: Isometry3<f64> = (&Pose::from(&iso)).into();
            let p = Pose::from(&iso3);
            assert!((p.orientation.yaw() - yaw).abs() < 1e-12);
        }
    }

    #[test]
    fn zero_quaternion_is_identity() {
        let q = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert_eq!(UnitQuaternion::from(&q), UnitQuaternion::identity());
    }

    #[test]
    fn planar_covariance_round_trip() {
        let m = Matrix3::new(1.0, 0.1, 0.2, 0.1, 2.0, 0.3, 0.2, 0.3, 3.0);
        let full = covariance_from_planar(&m, 1e6);
        assert_eq!(full[0], 1.0);
        assert_eq!(full[5], 0.2);
        assert_eq!(full[35], 3.0);
        assert_eq!(full[14], 1e6);
        assert_eq!(planar_covariance(&full), m);
    }
}
