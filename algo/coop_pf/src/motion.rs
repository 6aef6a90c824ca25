//! Odometry motion model: a particle moves by the measured odometry increment, corrupted
//! by Gaussian noise whose variance grows with the distance travelled and the angle turned
//! in the increment (a random walk, as wheel odometry errors grow with the square root of
//! the path; the simulator's model, with cross terms).

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{CoopPfError, Result};
use crate::pose::Pose2;

/// Variances of the odometry increment's noise per unit of motion. For an increment of
/// `d` metres and `|dtheta|` radians the body-frame x and y errors have variance
/// `alpha_trans_per_m d + alpha_trans_per_rad |dtheta| + min_trans_var` and the heading
/// error `alpha_rot_per_rad |dtheta| + alpha_rot_per_m d + min_rot_var`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotionNoise {
    /// Translation variance per metre travelled (m^2/m); 0.0056 = (7.5 cm)^2: 1.5 times the
    /// simulator's 5 cm per metre standard deviation, a margin for unmodelled error.
    pub alpha_trans_per_m: f64,
    /// Translation variance per radian turned (m^2/rad); 1e-4 (1 cm per radian): wheel slip
    /// when turning on the spot.
    pub alpha_trans_per_rad: f64,
    /// Heading variance per radian turned (rad^2/rad); 8.7e-4: 1.5 times the simulator's 1
    /// degree per 45 degrees standard deviation.
    pub alpha_rot_per_rad: f64,
    /// Heading variance per metre travelled (rad^2/m); 7.6e-5 = (0.5 degree)^2: heading
    /// drift on straight runs (unequal wheels), which the simulator does not model.
    pub alpha_rot_per_m: f64,
    /// Translation variance added to every increment (m^2); 1e-6 = (1 mm)^2: keeps duplicate
    /// particles apart after resampling while the robot stands still.
    pub min_trans_var: f64,
    /// Heading variance added to every increment (rad^2); 3e-6 (0.1 degree)^2.
    pub min_rot_var: f64,
}

impl Default for MotionNoise {
    fn default() -> Self {
        let deg = 1f64.to_radians();
        MotionNoise {
            alpha_trans_per_m: 0.075f64.powi(2),
            alpha_trans_per_rad: 1e-4,
            alpha_rot_per_rad: (1.5 * deg).powi(2) / std::f64::consts::FRAC_PI_4,
            alpha_rot_per_m: (0.5 * deg).powi(2),
            min_trans_var: 1e-6,
            min_rot_var: (0.1 * deg).powi(2),
        }
    }
}

impl MotionNoise {
    /// Rejects negative or non-finite values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        for (parameter, v) in [
            ("alpha_trans_per_m", self.alpha_trans_per_m),
            ("alpha_trans_per_rad", self.alpha_trans_per_rad),
            ("alpha_rot_per_rad", self.alpha_rot_per_rad),
            ("alpha_rot_per_m", self.alpha_rot_per_m),
            ("min_trans_var", self.min_trans_var),
            ("min_rot_var", self.min_rot_var),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CoopPfError::BadParameter {
                    parameter,
                    reason: format!("must be a finite number >= 0, got {v}"),
                });
            }
        }
        Ok(())
    }

    /// Standard deviations (translation m, heading rad) of the noise on `increment`.
    pub fn stddevs(&self, increment: &Pose2) -> (f64, f64) {
        let d = increment.x.hypot(increment.y);
        let t = increment.theta.abs();
        let vt = self.alpha_trans_per_m * d + self.alpha_trans_per_rad * t + self.min_trans_var;
        let vr = self.alpha_rot_per_rad * t + self.alpha_rot_per_m * d + self.min_rot_var;
        (vt.sqrt(), vr.sqrt())
    }

    /// Moves `particle` by a noisy copy of the body-frame `increment`.
    pub fn sample<R: Rng + ?Sized>(
        &self,
        particle: &Pose2,
        increment: &Pose2,
        rng: &mut R,
    ) -> Pose2 {
        let (st, sr) = self.stddevs(increment);
        let mut n = || -> f64 { StandardNormal.sample(&mut *rng) };
        let noisy = Pose2::new(
            increment.x + st * n(),
            increment.y + st * n(),
            increment.theta + sr * n(),
        );
        particle.compose(&noisy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn spread_after_one_metre_matches_the_alpha() {
        let noise = MotionNoise {
            min_trans_var: 0.0,
            min_rot_var: 0.0,
            alpha_rot_per_m: 0.0,
            ..Default::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let n = 4000;
        let mut xs = Vec::with_capacity(n);
        for _ in 0..n {
            // 1 m in 10 steps straight ahead.
            let mut p = Pose2::default();
            for _ in 0..10 {
                p = noise.sample(&p, &Pose2::new(0.1, 0.0, 0.0), &mut rng);
            }
            assert_eq!(p.theta, 0.0);
            xs.push(p.x);
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        assert!((mean - 1.0).abs() < 0.005, "{mean}");
        // 4000 samples: the sd estimate is within ~3.4 % at 3 sigma.
        assert!((sd / 0.075 - 1.0).abs() < 0.04, "{sd}");
        assert!(MotionNoise {
            alpha_rot_per_m: -1.0,
            ..Default::default()
        }
        .validate()
        .is_err());
    }
}
