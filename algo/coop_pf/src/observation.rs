//! Relative range-and-bearing observations: prediction for a particle, the likelihood with
//! the other robot's pose uncertainty folded in, the swarm fitness, and sampling the ring of
//! poses an observation implies.
//!
//! Measurement model (spec): the observer at `(x_o, y_o, theta_o)` sees the target at
//! `(x_t, y_t)` with range `d = |p_t - p_o|` and bearing `atan2(y_t - y_o, x_t - x_o) -
//! theta_o`, wrapped, plus independent Gaussian noise `R = diag(sigma_d^2, sigma_b^2)`.
//! The other robot's pose is known only as a Gaussian `(mu, Sigma)`; linearising the model in
//! that pose gives the innovation covariance `S = R + H Sigma H^T`, `H` the Jacobian of
//! `(d, bearing)` with respect to the other robot's pose, evaluated at the particle.

use nalgebra::{Matrix2, Matrix2x3, Vector2};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, CoopPfError, Result};
use crate::pose::{wrap_angle, Pose2, PoseEstimate};

/// Smallest range used in the Jacobians (m): keeps `1/d` finite when a particle sits on
/// the other robot.
const MIN_RANGE: f64 = 1e-3;

/// A measured range and bearing with their noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    /// Range (m, >= 0).
    pub range: f64,
    /// Bearing in the observer's base frame (rad; any value, wrapped on use).
    pub bearing: f64,
    /// Range noise standard deviation (m, > 0).
    pub range_stddev: f64,
    /// Bearing noise standard deviation (rad, > 0).
    pub bearing_stddev: f64,
}

impl Measurement {
    /// Rejects non-finite values, a negative range and non-positive standard deviations.
    pub fn validate(&self) -> Result<()> {
        check_finite(
            "measurement",
            &[
                self.range,
                self.bearing,
                self.range_stddev,
                self.bearing_stddev,
            ],
        )?;
        if self.range < 0.0 {
            return Err(CoopPfError::BadUncertainty {
                what: "measurement".into(),
                reason: format!("negative range {}", self.range),
            });
        }
        if !(self.range_stddev > 0.0 && self.bearing_stddev > 0.0) {
            return Err(CoopPfError::BadUncertainty {
                what: "measurement".into(),
                reason: "range_stddev and bearing_stddev must be > 0".into(),
            });
        }
        Ok(())
    }
}

/// The filter's robot's part in an observation, with the other robot's pose estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Geometry {
    /// The filter's robot was the target, seen by an observer with this pose estimate.
    SeenBy(PoseEstimate),
    /// The filter's robot was the observer and saw a robot with this pose estimate.
    Saw(PoseEstimate),
}

/// One observation as a particle filter uses it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// What was measured.
    pub measurement: Measurement,
    /// Who saw whom, and the other robot's pose.
    pub geometry: Geometry,
}

/// Range and bearing of the point `(tx, ty)` seen from `from` (m, rad wrapped).
pub fn range_bearing(from: &Pose2, tx: f64, ty: f64) -> (f64, f64) {
    let (dx, dy) = (tx - from.x, ty - from.y);
    (dx.hypot(dy), wrap_angle(dy.atan2(dx) - from.theta))
}

/// The predicted measurement for one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Predicted range (m).
    pub range: f64,
    /// Predicted bearing (rad, wrapped).
    pub bearing: f64,
    /// Innovation `(z_d - d, wrap(z_b - b))`.
    pub innovation: Vector2<f64>,
    /// Innovation covariance `S = R + H Sigma H^T`.
    pub covariance: Matrix2<f64>,
}

impl Observation {
    /// Rejects bad measurements and bad pose estimates.
    pub fn validate(&self) -> Result<()> {
        self.measurement.validate()?;
        match &self.geometry {
            Geometry::SeenBy(e) => e.validate("observer pose"),
            Geometry::Saw(e) => e.validate("target pose"),
        }
    }

    /// The other robot's pose estimate.
    pub fn other(&self) -> &PoseEstimate {
        match &self.geometry {
            Geometry::SeenBy(e) | Geometry::Saw(e) => e,
        }
    }

    /// Measurement noise covariance `R`.
    pub fn noise(&self) -> Matrix2<f64> {
        let m = &self.measurement;
        Matrix2::new(m.range_stddev.powi(2), 0.0, 0.0, m.bearing_stddev.powi(2))
    }

    /// Predicted measurement, innovation and its covariance for a particle.
    pub fn predict(&self, particle: &Pose2) -> Prediction {
        let (range, bearing, h) = match &self.geometry {
            Geometry::SeenBy(o) => {
                let (r, b) = range_bearing(&o.mean, particle.x, particle.y);
                let (dx, dy) = (particle.x - o.mean.x, particle.y - o.mean.y);
                let rr = r.max(MIN_RANGE);
                let q = rr * rr;
                // d(range, bearing) / d(x_o, y_o, theta_o).
                let h = Matrix2x3::new(-dx / rr, -dy / rr, 0.0, dy / q, -dx / q, -1.0);
                (r, b, h)
            }
            Geometry::Saw(t) => {
                let (r, b) = range_bearing(particle, t.mean.x, t.mean.y);
                let (dx, dy) = (t.mean.x - particle.x, t.mean.y - particle.y);
                let rr = r.max(MIN_RANGE);
                let q = rr * rr;
                // d(range, bearing) / d(x_t, y_t, theta_t).
                let h = Matrix2x3::new(dx / rr, dy / rr, 0.0, -dy / q, dx / q, 0.0);
                (r, b, h)
            }
        };
        let m = &self.measurement;
        let innovation = Vector2::new(m.range - range, wrap_angle(m.bearing - bearing));
        let covariance = self.noise() + h * self.other().covariance * h.transpose();
        Prediction {
            range,
            bearing,
            innovation,
            covariance,
        }
    }

    /// Squared Mahalanobis distance of the innovation, `e^T S^-1 e`, and `ln det S`.
    pub fn mahalanobis2(&self, particle: &Pose2) -> (f64, f64) {
        let p = self.predict(particle);
        let s = p.covariance;
        let det = s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)];
        let e = p.innovation;
        // Closed-form 2x2 inverse: S is symmetric positive definite (R > 0).
        let m = (s[(1, 1)] * e.x * e.x - 2.0 * s[(0, 1)] * e.x * e.y + s[(0, 0)] * e.y * e.y) / det;
        (m, det.ln())
    }

    /// Log likelihood `ln N(e; 0, S)` of the observation given the particle.
    pub fn log_likelihood(&self, particle: &Pose2) -> f64 {
        let (m, ln_det) = self.mahalanobis2(particle);
        -0.5 * m - 0.5 * ln_det - (std::f64::consts::TAU).ln()
    }

    /// The paper's fitness `f = exp(-e^T S^-1 e / c3)` (in (0, 1]; `S` includes the other
    /// robot's uncertainty, so with a perfectly known other robot it is the paper's `R`).
    pub fn fitness(&self, particle: &Pose2, c3: f64) -> f64 {
        (-self.mahalanobis2(particle).0 / c3).exp()
    }

    /// A pose drawn from the set of poses this observation implies: the other robot's pose
    /// from its Gaussian, range and bearing from their noise scaled by `spread`. Seen by an
    /// observer: the position follows from range and bearing; the heading, unobserved, is
    /// uniform. Saw a robot: the position lies on the circle of that range around it (the
    /// direction uniform) and the heading follows from the bearing.
    pub fn sample_ring<R: Rng + ?Sized>(&self, spread: f64, rng: &mut R) -> Pose2 {
        let o = self.other().sample(rng);
        let mut n = || -> f64 { StandardNormal.sample(&mut *rng) };
        let m = &self.measurement;
        let r = (m.range + spread * m.range_stddev * n()).max(0.0);
        let b = m.bearing + spread * m.bearing_stddev * n();
        let u: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        match &self.geometry {
            Geometry::SeenBy(_) => {
                let a = o.theta + b;
                Pose2::new(o.x + r * a.cos(), o.y + r * a.sin(), u)
            }
            Geometry::Saw(_) => Pose2::new(o.x - r * u.cos(), o.y - r * u.sin(), wrap_angle(u - b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn meas(range: f64, bearing: f64) -> Measurement {
        Measurement {
            range,
            bearing,
            range_stddev: 0.1,
            bearing_stddev: 0.05,
        }
    }

    #[test]
    fn range_bearing_known_answers() {
        let o = Pose2::new(1.0, 1.0, FRAC_PI_2);
        let (r, b) = range_bearing(&o, 4.0, 5.0);
        assert!((r - 5.0).abs() < 1e-12);
        assert!((b - (4.0f64.atan2(3.0) - FRAC_PI_2)).abs() < 1e-12);
        // Behind-left, across the wrap: observer faces -x (pi), target slightly below it.
        let o = Pose2::new(0.0, 0.0, PI);
        let (_, b) = range_bearing(&o, -1.0, -0.1);
        assert!((b - 0.1f64.atan2(1.0)).abs() < 1e-12, "{b}");
        let (_, b) = range_bearing(&o, -1.0, 0.1);
        assert!((b + 0.1f64.atan2(1.0)).abs() < 1e-12, "{b}");
    }

    #[test]
    fn likelihood_known_answer_and_bearing_wrap() {
        let obs = Observation {
            measurement: meas(2.0, PI - 0.01),
            geometry: Geometry::SeenBy(PoseEstimate::with_stddevs(
                Pose2::new(0.0, 0.0, 0.0),
                0.0,
                0.0,
                0.0,
            )),
        };
        // Particle at (-2, -tiny): predicted bearing just below -pi, i.e. near +pi - 0.
        let p = Pose2::new(-2.0, -2.0 * 0.01f64.tan(), 0.0);
        let pr = obs.predict(&p);
        assert!((pr.range - 2.0 / 0.01f64.cos()).abs() < 1e-12);
        // Innovation wraps: z = pi - 0.01, prediction = -pi + 0.01 -> innovation -0.02.
        assert!((pr.innovation.y + 0.02).abs() < 1e-9, "{}", pr.innovation.y);
        let (m, _) = obs.mahalanobis2(&p);
        let er = 2.0 - 2.0 / 0.01f64.cos();
        let expect = er * er / 0.01 + 0.02f64.powi(2) / 0.0025;
        assert!((m - expect).abs() < 1e-6, "{m} {expect}");
        let ll = obs.log_likelihood(&p);
        let expect_ll = -0.5 * expect - 0.5 * (0.01f64 * 0.0025).ln() - (2.0 * PI).ln();
        assert!((ll - expect_ll).abs() < 1e-6);
        assert!((obs.fitness(&p, 2.0) - (-expect / 2.0).exp()).abs() < 1e-9);
    }

    #[test]
    fn observer_uncertainty_inflates_the_covariance() {
        // Observer at the origin facing +x, target 2 m ahead: observer x-variance adds to
        // the range variance, its heading variance to the bearing variance, its y-variance
        // to the bearing variance divided by range^2.
        let cov = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.04, 0.09, 0.01));
        let obs = Observation {
            measurement: meas(2.0, 0.0),
            geometry: Geometry::SeenBy(PoseEstimate {
                mean: Pose2::default(),
                covariance: cov,
            }),
        };
        let s = obs.predict(&Pose2::new(2.0, 0.0, 0.3)).covariance;
        assert!((s[(0, 0)] - (0.01 + 0.04)).abs() < 1e-12);
        assert!((s[(1, 1)] - (0.0025 + 0.09 / 4.0 + 0.01)).abs() < 1e-12);
        assert!(s[(0, 1)].abs() < 1e-12);
        // Target pose uncertainty when the filter's robot is the observer: no heading term.
        let obs = Observation {
            measurement: meas(2.0, 0.0),
            geometry: Geometry::Saw(PoseEstimate {
                mean: Pose2::new(2.0, 0.0, 1.0),
                covariance: cov,
            }),
        };
        let s = obs.predict(&Pose2::new(0.0, 0.0, 0.0)).covariance;
        assert!((s[(0, 0)] - 0.05).abs() < 1e-12);
        assert!((s[(1, 1)] - (0.0025 + 0.09 / 4.0)).abs() < 1e-12);
    }

    #[test]
    fn ring_samples_reproduce_the_measurement() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let other = PoseEstimate::with_stddevs(Pose2::new(1.0, 2.0, 0.5), 0.0, 0.0, 0.0);
        for geometry in [Geometry::SeenBy(other), Geometry::Saw(other)] {
            let obs = Observation {
                measurement: Measurement {
                    range: 1.5,
                    bearing: -0.4,
                    range_stddev: 1e-9,
                    bearing_stddev: 1e-9,
                },
                geometry,
            };
            for _ in 0..50 {
                let p = obs.sample_ring(1.0, &mut rng);
                let pr = obs.predict(&p);
                assert!(pr.innovation.norm() < 1e-6, "{geometry:?} {pr:?}");
            }
        }
    }

    #[test]
    fn bad_measurements_are_refused() {
        assert!(meas(f64::NAN, 0.0).validate().is_err());
        assert!(meas(-1.0, 0.0).validate().is_err());
        let mut m = meas(1.0, 0.0);
        m.bearing_stddev = 0.0;
        assert!(m.validate().is_err());
        assert!(meas(1.0, 7.0).validate().is_ok());
    }
}
