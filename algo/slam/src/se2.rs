//! SE(2) helpers on nalgebra's `Isometry2`: vectors (x, y, theta), angle wrapping, the
//! relative-pose error of an edge and its Jacobians.

use nalgebra::{Isometry2, Matrix3, Vector2, Vector3};

/// An element of SE(2) as nalgebra's `Isometry2<f64>`, the back end's pose (the rest of the
/// stack uses `multibot_core::Pose2`; `Pose2::to_isometry` / `from_isometry` convert). The
/// variable's name says the direction, e.g. `map_from_base`.
pub type Se2 = Isometry2<f64>;

/// Angles wrap to (-pi, pi], the stack's one convention (`multibot_core::angle`).
pub use multibot_core::wrap_angle;

/// A pose from (x, y, theta).
pub fn pose(x: f64, y: f64, theta: f64) -> Se2 {
    Isometry2::new(Vector2::new(x, y), theta)
}

/// (x, y, theta) of a pose, theta in (-pi, pi].
pub fn to_vector(p: &Se2) -> Vector3<f64> {
    Vector3::new(p.translation.x, p.translation.y, p.rotation.angle())
}

/// The pose of a vector (x, y, theta).
pub fn from_vector(v: &Vector3<f64>) -> Se2 {
    pose(v.x, v.y, v.z)
}

/// Whether all three components are finite.
pub fn is_finite(p: &Se2) -> bool {
    p.translation.x.is_finite()
        && p.translation.y.is_finite()
        && p.rotation.re.is_finite()
        && p.rotation.im.is_finite()
}

/// The error of a relative-pose measurement `z` (`a_from_b`) between `a` and `b`:
/// `e = log(z^-1 a^-1 b)` as (x, y, theta) of `z^-1 (a^-1 b)`, and its Jacobians with
/// respect to the vectors of `a` and `b` (x, y, theta, global increments).
pub fn relative_error(a: &Se2, b: &Se2, z: &Se2) -> (Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
    // Error in the g2o convention: e = [R_z^T (R_a^T (t_b - t_a) - t_z); th_b - th_a - th_z].
    let ta = a.translation.vector;
    let tb = b.translation.vector;
    let tha = a.rotation.angle();
    let (s, c) = tha.sin_cos();
    let ra_t = nalgebra::Matrix2::new(c, s, -s, c); // R_a^T
    let rz_t = z.rotation.inverse().to_rotation_matrix().into_inner();
    let d = tb - ta;
    let local = ra_t * d;
    let et = rz_t * (local - z.translation.vector);
    let eth = wrap_angle(b.rotation.angle() - tha - z.rotation.angle());
    let e = Vector3::new(et.x, et.y, eth);
    // d(R_a^T d)/d th_a = dR_a^T/dth * d
    let dra_t = nalgebra::Matrix2::new(-s, c, -c, -s);
    let dlocal_dth = dra_t * d;
    let m = rz_t * ra_t;
    let mut ja = Matrix3::zeros();
    ja.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-m));
    ja.fixed_view_mut::<2, 1>(0, 2)
        .copy_from(&(rz_t * dlocal_dth));
    ja[(2, 2)] = -1.0;
    let mut jb = Matrix3::zeros();
    jb.fixed_view_mut::<2, 2>(0, 0).copy_from(&m);
    jb[(2, 2)] = 1.0;
    (e, ja, jb)
}

/// Whether a symmetric 3x3 matrix is finite and positive definite.
pub fn is_positive_definite(m: &Matrix3<f64>) -> bool {
    m.iter().all(|v| v.is_finite())
        && (m - m.transpose()).abs().max() <= 1e-9 * m.abs().max().max(1e-300)
        && m.cholesky().is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_wrap_into_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5 - 4.0 * PI) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let a = pose(1.0, -2.0, 0.7);
        let b = pose(2.5, 0.3, -2.9);
        let z = pose(0.4, 1.1, 2.0);
        let (e0, ja, jb) = relative_error(&a, &b, &z);
        let h = 1e-6;
        for k in 0..3 {
            let mut va = to_vector(&a);
            va[k] += h;
            let (ea, _, _) = relative_error(&from_vector(&va), &b, &z);
            let mut vb = to_vector(&b);
            vb[k] += h;
            let (eb, _, _) = relative_error(&a, &from_vector(&vb), &z);
            for r in 0..3 {
                assert!(((ea[r] - e0[r]) / h - ja[(r, k)]).abs() < 1e-5, "ja {r}{k}");
                assert!(((eb[r] - e0[r]) / h - jb[(r, k)]).abs() < 1e-5, "jb {r}{k}");
            }
        }
        // Zero error for the exact measurement.
        let (e, _, _) = relative_error(&a, &b, &(a.inverse() * b));
        assert!(e.norm() < 1e-12);
    }
}
