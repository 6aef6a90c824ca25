//! Planar poses, their uncertainty, angle wrapping, weighted (circular) statistics.

use nalgebra::{Matrix3, Vector3};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, CoopPfError, Result};

/// Angles wrap to (-pi, pi], the stack's one convention (`multibot_core::angle`).
pub use multibot_core::wrap_angle;

/// The stack's planar pose (x, y, theta; `multibot_core::pose`).
pub use multibot_core::Pose2;

/// A pose estimate: mean and 3x3 covariance over (x, y, theta) (m^2, m rad, rad^2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseEstimate {
    /// Mean pose (heading: circular mean).
    pub mean: Pose2,
    /// Covariance of (x, y, theta).
    pub covariance: Matrix3<f64>,
}

impl PoseEstimate {
    /// An estimate with independent standard deviations (m, m, rad).
    pub fn with_stddevs(mean: Pose2, sx: f64, sy: f64, stheta: f64) -> Self {
        PoseEstimate {
            mean,
            covariance: Matrix3::from_diagonal(&Vector3::new(sx * sx, sy * sy, stheta * stheta)),
        }
    }

    /// Rejects non-finite values and covariances that are not symmetric positive
    /// semi-definite; `what` names the input in the error.
    pub fn validate(&self, what: &str) -> Result<()> {
        check_finite(
            &format!("{what} mean"),
            &[self.mean.x, self.mean.y, self.mean.theta],
        )?;
        check_finite(&format!("{what} covariance"), self.covariance.as_slice())?;
        let c = &self.covariance;
        let asym = (c - c.transpose()).abs().max();
        if asym > 1e-9 * (1.0 + c.abs().max()) {
            return Err(CoopPfError::BadUncertainty {
                what: what.into(),
                reason: "covariance is not symmetric".into(),
            });
        }
        let min_eig = c.symmetric_eigenvalues().min();
        if min_eig < -1e-12 * (1.0 + c.abs().max()) {
            return Err(CoopPfError::BadUncertainty {
                what: what.into(),
                reason: format!("covariance has a negative eigenvalue {min_eig:e}"),
            });
        }
        Ok(())
    }

    /// Draws a pose from this Gaussian (Cholesky factor of the covariance; the diagonal's
    /// square roots when it is only semi-definite).
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Pose2 {
        let l = self
            .covariance
            .cholesky()
            .map(|c| c.l())
            .unwrap_or_else(|| {
                Matrix3::from_diagonal(&self.covariance.diagonal().map(|v| v.max(0.0).sqrt()))
            });
        let mut n = || -> f64 { StandardNormal.sample(&mut *rng) };
        let d = l * Vector3::new(n(), n(), n());
        Pose2::new(
            self.mean.x + d.x,
            self.mean.y + d.y,
            wrap_angle(self.mean.theta + d.z),
        )
    }

    /// Position standard deviation: sqrt of the trace of the position block (m).
    pub fn position_stddev(&self) -> f64 {
        (self.covariance[(0, 0)] + self.covariance[(1, 1)])
            .max(0.0)
            .sqrt()
    }
}

/// Weighted mean (circular for the heading) and covariance (heading deviations wrapped
/// about the circular mean) of poses. `weights` need not be normalised but must have a
/// positive sum; returns `None` for an empty set or a zero total weight.
pub fn weighted_estimate(poses: &[Pose2], weights: &[f64]) -> Option<PoseEstimate> {
    let total: f64 = weights.iter().sum();
    if poses.is_empty() || poses.len() != weights.len() || !(total.is_finite() && total > 0.0) {
        return None;
    }
    let (mut mx, mut my, mut ms, mut mc) = (0.0, 0.0, 0.0, 0.0);
    for (p, w) in poses.iter().zip(weights) {
        mx += w * p.x;
        my += w * p.y;
        ms += w * p.theta.sin();
        mc += w * p.theta.cos();
    }
    let mean = Pose2::new(mx / total, my / total, ms.atan2(mc));
    let mut cov = Matrix3::zeros();
    for (p, w) in poses.iter().zip(weights) {
        let d = Vector3::new(p.x - mean.x, p.y - mean.y, wrap_angle(p.theta - mean.theta));
        cov += (d * d.transpose()) * (*w / total);
    }
    Some(PoseEstimate {
        mean,
        covariance: cov,
    })
}

/// A 3-D Gaussian over (x, y, theta) (heading deviations wrapped), for densities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian3 {
    mean: Pose2,
    inverse: Matrix3<f64>,
    log_norm: f64,
}

impl Gaussian3 {
    /// A Gaussian with this estimate's mean and covariance plus `floor` on the diagonal
    /// (regularisation: a collapsed cloud still has a density). `None` if not invertible.
    pub fn new(estimate: &PoseEstimate, floor: Vector3<f64>) -> Option<Gaussian3> {
        let cov = estimate.covariance + Matrix3::from_diagonal(&floor);
        let chol = cov.cholesky()?;
        let det = chol.determinant();
        if !(det > 0.0 && det.is_finite()) {
            return None;
        }
        let inverse = chol.inverse();
        let log_norm = -0.5 * (det.ln() + 3.0 * (std::f64::consts::TAU).ln());
        Some(Gaussian3 {
            mean: estimate.mean,
            inverse,
            log_norm,
        })
    }

    /// Log density at `p`.
    pub fn log_density(&self, p: &Pose2) -> f64 {
        let d = Vector3::new(
            p.x - self.mean.x,
            p.y - self.mean.y,
            wrap_angle(p.theta - self.mean.theta),
        );
        self.log_norm - 0.5 * (d.transpose() * self.inverse * d)[(0, 0)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn circular_mean_across_the_wrap() {
        let poses = [
            Pose2::new(0.0, 0.0, PI - 0.1),
            Pose2::new(2.0, 0.0, -PI + 0.1),
        ];
        let e = weighted_estimate(&poses, &[1.0, 1.0]).unwrap();
        assert!((e.mean.theta.abs() - PI).abs() < 1e-12, "{}", e.mean.theta);
        assert!((e.mean.x - 1.0).abs() < 1e-12);
        assert!((e.covariance[(2, 2)] - 0.01).abs() < 1e-12);
        assert!((e.covariance[(0, 0)] - 1.0).abs() < 1e-12);
        assert!(weighted_estimate(&poses, &[0.0, 0.0]).is_none());
    }

    #[test]
    fn estimate_validation_rejects_bad_covariances() {
        let mut e = PoseEstimate::with_stddevs(Pose2::default(), 0.1, 0.1, 0.1);
        assert!(e.validate("x").is_ok());
        e.covariance[(0, 1)] = 0.5;
        assert!(e.validate("x").is_err());
        e.covariance[(1, 0)] = 0.5; // symmetric but indefinite
        assert!(e.validate("x").is_err());
        e.covariance = Matrix3::identity();
        e.mean.x = f64::NAN;
        assert!(matches!(
            e.validate("x"),
            Err(CoopPfError::NotFinite { .. })
        ));
    }

    #[test]
    fn gaussian_density_known_answer() {
        let e = PoseEstimate::with_stddevs(Pose2::default(), 1.0, 2.0, 0.5);
        let g = Gaussian3::new(&e, Vector3::zeros()).unwrap();
        let expect = -0.5 * (3.0 * (2.0 * PI).ln() + (1.0f64 * 4.0 * 0.25).ln()) - 0.5 * 1.0;
        let got = g.log_density(&Pose2::new(1.0, 0.0, 0.0));
        assert!((got - expect).abs() < 1e-12, "{got} {expect}");
    }
}
