//! Wheel odometry with noise: the robot's own estimate of its motion, drifting from the truth.
//!
//! Noise model (spec: "standard deviation 5 cm per metre travelled in x, y and 1 degree per
//! 45 degrees turned"): each step's true body-frame displacement (dx, dy, dtheta) is
//! corrupted by independent zero-mean Gaussian errors with variances proportional to the
//! distance travelled and the angle turned in that step, so that over a path the error
//! standard deviation grows with the square root of distance: after 1 m of travel the x and
//! y errors have a standard deviation of `translation_stddev_per_m`, after 45 degrees of
//! turning the heading error has `rotation_stddev_per_45deg`.

use nalgebra::{Isometry2, Vector2};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Odometry noise parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryNoise {
    /// Standard deviation of x and y error after 1 m of travel (m); default 0.05.
    pub translation_stddev_per_m: f64,
    /// Standard deviation of heading error after 45 degrees of turning (rad); default 1 degree.
    pub rotation_stddev_per_45deg: f64,
}

impl Default for OdometryNoise {
    fn default() -> Self {
        OdometryNoise {
            translation_stddev_per_m: 0.05,
            rotation_stddev_per_45deg: 1f64.to_radians(),
        }
    }
}

impl OdometryNoise {
    /// No noise (perfect odometry).
    pub fn none() -> Self {
        OdometryNoise {
            translation_stddev_per_m: 0.0,
            rotation_stddev_per_45deg: 0.0,
        }
    }

    /// Rejects negative or non-finite values, naming the field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("translation_stddev_per_m", self.translation_stddev_per_m),
            ("rotation_stddev_per_45deg", self.rotation_stddev_per_45deg),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} must be >= 0, got {v}"));
            }
        }
        Ok(())
    }
}

/// Accumulates a noisy odometry pose (`odom_from_base`) from true motion increments.
#[derive(Debug, Clone)]
pub struct Odometry {
    noise: OdometryNoise,
    pose: Isometry2<f64>,
    distance: f64,
    turned: f64,
}

impl Odometry {
    /// Odometry starting at the identity (the `odom` frame is where the robot started).
    pub fn new(noise: OdometryNoise) -> Self {
        Odometry {
            noise,
            pose: Isometry2::identity(),
            distance: 0.0,
            turned: 0.0,
        }
    }

    /// The current odometry pose (`odom_from_base`).
    pub fn pose(&self) -> &Isometry2<f64> {
        &self.pose
    }

    /// Total distance travelled (m, true).
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// Total angle turned (rad, true, absolute).
    pub fn turned(&self) -> f64 {
        self.turned
    }

    /// Variances of the accumulated (x, y) and heading errors under this noise model
    /// (m^2, rad^2): what an `Odometry` message's covariance should say.
    pub fn variances(&self) -> (f64, f64) {
        let kt2 = self.noise.translation_stddev_per_m.powi(2);
        let kr2 = self.noise.rotation_stddev_per_45deg.powi(2) / std::f64::consts::FRAC_PI_4;
        (kt2 * self.distance, kr2 * self.turned)
    }

    /// Restarts at the identity (a reset of the robot).
    pub fn reset(&mut self) {
        self.pose = Isometry2::identity();
        self.distance = 0.0;
        self.turned = 0.0;
    }

    /// Adds one step of true motion `before -> after` (both `map_from_base`), with noise.
    pub fn step<R: Rng + ?Sized>(
        &mut self,
        before: &Isometry2<f64>,
        after: &Isometry2<f64>,
        rng: &mut R,
    ) {
        let delta = before.inverse() * after; // true body-frame increment
        let (dx, dy, dth) = (
            delta.translation.x,
            delta.translation.y,
            delta.rotation.angle(),
        );
        let dist = (dx * dx + dy * dy).sqrt();
        let kt = self.noise.translation_stddev_per_m; // stddev after 1 m -> variance kt^2 per m
        let kr2 = self.noise.rotation_stddev_per_45deg.powi(2) / std::f64::consts::FRAC_PI_4;
        let st = kt * dist.sqrt();
        let sr = (kr2 * dth.abs()).sqrt();
        let n = |rng: &mut R| -> f64 { StandardNormal.sample(rng) };
        let noisy = Isometry2::new(
            Vector2::new(dx + st * n(rng), dy + st * n(rng)),
            dth + sr * n(rng),
        );
        self.pose *= noisy;
        self.distance += dist;
        self.turned += dth.abs();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive::{integrate, Twist2};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn stats(xs: &[f64]) -> (f64, f64) {
        let m = xs.iter().sum::<f64>() / xs.len() as f64;
        let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64;
        (m, v.sqrt())
    }

    #[test]
    fn error_statistics_match_the_configured_noise() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut ex, mut ey, mut eth) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..2000 {
            // 1 m straight in 100 steps, then 45 degrees in place in 50 steps.
            let mut odo = Odometry::new(OdometryNoise::default());
            let mut truth = Isometry2::identity();
            for _ in 0..100 {
                let next = integrate(&truth, Twist2 { v: 0.1, w: 0.0 }, 0.1);
                odo.step(&truth, &next, &mut rng);
                truth = next;
            }
            ex.push(odo.pose().translation.x - truth.translation.x);
            ey.push(odo.pose().translation.y - truth.translation.y);
            let before_turn = odo.pose().rotation.angle();
            let mut t2 = truth;
            for _ in 0..50 {
                let next = integrate(
                    &t2,
                    Twist2 {
                        v: 0.0,
                        w: std::f64::consts::FRAC_PI_4 / 5.0,
                    },
                    0.1,
                );
                odo.step(&t2, &next, &mut rng);
                t2 = next;
            }
            eth.push(odo.pose().rotation.angle() - before_turn - std::f64::consts::FRAC_PI_4);
        }
        let (mx, sx) = stats(&ex);
        let (_, sy) = stats(&ey);
        let (mth, sth) = stats(&eth);
        // 2000 samples: the stddev estimate is within ~5 % (3 sigma ~ 4.7 %).
        assert!(mx.abs() < 0.005, "mean x error {mx}");
        assert!((sx - 0.05).abs() < 0.003, "x stddev {sx}");
        // y also collects the heading noise of the straight part: none, as w = 0.
        assert!((sy - 0.05).abs() < 0.003, "y stddev {sy}");
        assert!(mth.abs() < 0.001, "mean heading error {mth}");
        assert!(
            (sth - 1f64.to_radians()).abs() < 0.06 * 1f64.to_radians(),
            "heading stddev {}",
            sth.to_degrees()
        );
    }

    #[test]
    fn no_noise_is_exact_and_seeds_repeat() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut odo = Odometry::new(OdometryNoise::none());
        let start = Isometry2::new(Vector2::new(3.0, -1.0), 0.7);
        let mut truth = start;
        for _ in 0..50 {
            let next = integrate(&truth, Twist2 { v: 0.3, w: 0.2 }, 0.1);
            odo.step(&truth, &next, &mut rng);
            truth = next;
        }
        let rel = start.inverse() * truth;
        assert!((odo.pose().translation.vector - rel.translation.vector).norm() < 1e-12);
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut o = Odometry::new(OdometryNoise::default());
            let a = Isometry2::identity();
            let b = integrate(&a, Twist2 { v: 0.4, w: 0.1 }, 1.0);
            o.step(&a, &b, &mut rng);
            *o.pose()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
        assert!(OdometryNoise {
            translation_stddev_per_m: -1.0,
            ..Default::default()
        }
        .validate()
        .is_err());
    }
}
