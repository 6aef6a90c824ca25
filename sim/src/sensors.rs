//! Landmark bearings (a camera) and robot-to-robot range and bearing, with noise. Line of
//! sight is a caller-supplied test (the simulator casts a ray in its world), so this module
//! is pure geometry and noise.

use nalgebra::{Isometry2, Point2, Vector2};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Angle error model of a bearing sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AngleNoise {
    /// Zero-mean Gaussian with this standard deviation (rad).
    Gaussian { stddev: f64 },
    /// Uniform in [-half_width, +half_width] (rad): the RTLS experiments' "+-k degrees".
    Uniform { half_width: f64 },
}

impl AngleNoise {
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match *self {
            AngleNoise::Gaussian { stddev } => {
                stddev * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng)
            }
            AngleNoise::Uniform { half_width } if half_width > 0.0 => {
                rng.random_range(-half_width..=half_width)
            }
            AngleNoise::Uniform { .. } => 0.0,
        }
    }
    /// (`multibot_msgs/LandmarkBearing` noise_model, bearing_error).
    pub fn as_msg(&self) -> (u8, f64) {
        match *self {
            AngleNoise::Gaussian { stddev } => (0, stddev),
            AngleNoise::Uniform { half_width } => (1, half_width),
        }
    }
}

/// Angles wrap to (-pi, pi], the stack's one convention (`multibot_core::angle`).
pub use multibot_core::wrap_angle;

/// A landmark bearing sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BearingSensor {
    /// Direction of the optical axis in the base frame (rad); 0 = forward, pi/2 = a camera
    /// looking left (the RTLS paper's second experiment).
    pub axis: f64,
    /// Full field of view (rad); 2 pi = omnidirectional (default).
    pub fov: f64,
    /// Range limit (m); 10 m.
    pub max_range: f64,
    /// Angle error; uniform +-2 degrees by default (an RTLS error group).
    pub noise: AngleNoise,
    /// Standard deviation of the error in the reported measurement time (s); 0 by default
    /// (the RTLS groups use 0, 0.05 and 0.1 in units of the measurement period).
    pub timing_jitter: f64,
}

impl Default for BearingSensor {
    fn default() -> Self {
        BearingSensor {
            axis: 0.0,
            fov: std::f64::consts::TAU,
            max_range: 10.0,
            noise: AngleNoise::Uniform {
                half_width: 2f64.to_radians(),
            },
            timing_jitter: 0.0,
        }
    }
}

/// One bearing measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct Bearing {
    /// Index of the landmark in the list given.
    pub landmark: usize,
    /// Measured bearing in the base frame (rad, counter-clockwise, wrapped).
    pub bearing: f64,
}

fn in_fov(angle: f64, axis: f64, fov: f64) -> bool {
    fov >= std::f64::consts::TAU - 1e-12 || wrap_angle(angle - axis).abs() <= fov / 2.0
}

impl BearingSensor {
    /// Bearings from `map_from_base` to every landmark in range, field of view and line of
    /// sight; and the error of the reported time (s) for this frame.
    pub fn measure<R: Rng + ?Sized>(
        &self,
        map_from_base: &Isometry2<f64>,
        landmarks: &[Point2<f64>],
        line_of_sight: impl Fn(Point2<f64>, Point2<f64>) -> bool,
        rng: &mut R,
    ) -> (Vec<Bearing>, f64) {
        let eye = Point2::from(map_from_base.translation.vector);
        let mut out = Vec::new();
        for (i, lm) in landmarks.iter().enumerate() {
            let local = map_from_base.inverse_transform_point(lm);
            let dist = local.coords.norm();
            let angle = local.y.atan2(local.x);
            if dist > self.max_range
                || dist < 1e-9
                || !in_fov(angle, self.axis, self.fov)
                || !line_of_sight(eye, *lm)
            {
                continue;
            }
            out.push(Bearing {
                landmark: i,
                bearing: wrap_angle(angle + self.noise.sample(rng)),
            });
        }
        let dt = if self.timing_jitter > 0.0 {
            self.timing_jitter * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng)
        } else {
            0.0
        };
        (out, dt)
    }
}

/// Range and bearing sensor of a high-level robot, observing the other robots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeSensor {
    /// Range limit (m); 5 m.
    pub max_range: f64,
    /// Full field of view (rad); omnidirectional by default.
    pub fov: f64,
    /// Range noise standard deviation (m); 0.05.
    pub range_stddev: f64,
    /// Bearing noise standard deviation (rad); 2 degrees.
    pub bearing_stddev: f64,
}

impl Default for RelativeSensor {
    fn default() -> Self {
        RelativeSensor {
            max_range: 5.0,
            fov: std::f64::consts::TAU,
            range_stddev: 0.05,
            bearing_stddev: 2f64.to_radians(),
        }
    }
}

/// One robot-to-robot observation.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeObservation {
    /// Index of the observed robot in the list given.
    pub target: usize,
    /// Measured range (m, >= 0).
    pub range: f64,
    /// Measured bearing in the observer's base frame (rad, wrapped).
    pub bearing: f64,
}

impl RelativeSensor {
    /// Observations of `targets` (their `map_from_base` positions) from `observer`; the
    /// observer itself (same position) is skipped.
    pub fn measure<R: Rng + ?Sized>(
        &self,
        observer: &Isometry2<f64>,
        targets: &[Point2<f64>],
        line_of_sight: impl Fn(Point2<f64>, Point2<f64>) -> bool,
        rng: &mut R,
    ) -> Vec<RelativeObservation> {
        let eye = Point2::from(observer.translation.vector);
        let mut out = Vec::new();
        for (i, t) in targets.iter().enumerate() {
            let local: Vector2<f64> = observer.inverse_transform_point(t).coords;
            let range = local.norm();
            let angle = local.y.atan2(local.x);
            if range < 1e-9
                || range > self.max_range
                || !in_fov(angle, 0.0, self.fov)
                || !line_of_sight(eye, *t)
            {
                continue;
            }
            let n = |rng: &mut R| -> f64 { StandardNormal.sample(rng) };
            out.push(RelativeObservation {
                target: i,
                range: (range + self.range_stddev * n(rng)).max(0.0),
                bearing: wrap_angle(angle + self.bearing_stddev * n(rng)),
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn open(_: Point2<f64>, _: Point2<f64>) -> bool {
        true
    }

    #[test]
    fn noise_free_bearings_match_the_geometry() {
        let s = BearingSensor {
            noise: AngleNoise::Uniform { half_width: 0.0 },
            ..Default::default()
        };
        let pose = Isometry2::new(Vector2::new(1.0, 1.0), FRAC_PI_2);
        let lms = [
            Point2::new(1.0, 3.0),
            Point2::new(3.0, 1.0),
            Point2::new(-1.0, -1.0),
            Point2::new(20.0, 1.0),
        ];
        let (b, dt) = s.measure(&pose, &lms, open, &mut ChaCha8Rng::seed_from_u64(0));
        assert_eq!(dt, 0.0);
        assert_eq!(b.len(), 3); // the fourth is out of range
        assert!(b[0].bearing.abs() < 1e-12); // straight ahead (robot faces +y)
        assert!((b[1].bearing + FRAC_PI_2).abs() < 1e-12); // to the right
        assert!((b[2].bearing - 0.75 * PI).abs() < 1e-12, "{}", b[2].bearing); // behind, to the left
    }

    #[test]
    fn field_of_view_and_line_of_sight_filter() {
        let s = BearingSensor {
            axis: FRAC_PI_2,
            fov: 60f64.to_radians(),
            ..Default::default()
        };
        let pose = Isometry2::identity();
        let lms = [
            Point2::new(0.0, 2.0),
            Point2::new(2.0, 0.0),
            Point2::new(0.2, 2.0),
        ];
        let (b, _) = s.measure(&pose, &lms, open, &mut ChaCha8Rng::seed_from_u64(0));
        assert_eq!(b.iter().map(|x| x.landmark).collect::<Vec<_>>(), vec![0, 2]);
        let wall = |_: Point2<f64>, q: Point2<f64>| q.x < 0.1; // blocks the third
        let (b, _) = s.measure(&pose, &lms, wall, &mut ChaCha8Rng::seed_from_u64(0));
        assert_eq!(b.iter().map(|x| x.landmark).collect::<Vec<_>>(), vec![0]);
    }

    #[test]
    fn uniform_and_gaussian_errors_have_the_configured_spread() {
        let k = 4f64.to_radians();
        let pose = Isometry2::identity();
        let lm = [Point2::new(3.0, 0.0)];
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let uni = BearingSensor {
            noise: AngleNoise::Uniform { half_width: k },
            ..Default::default()
        };
        let errs: Vec<f64> = (0..20000)
            .map(|_| uni.measure(&pose, &lm, open, &mut rng).0[0].bearing)
            .collect();
        assert!(errs.iter().all(|e| e.abs() <= k + 1e-15));
        let var = errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64;
        assert!(
            (var / (k * k / 3.0) - 1.0).abs() < 0.05,
            "uniform variance ratio {}",
            var / (k * k / 3.0)
        );
        let gau = BearingSensor {
            noise: AngleNoise::Gaussian { stddev: k },
            timing_jitter: 0.1,
            ..Default::default()
        };
        let (mut sq, mut jit) = (0.0, 0.0);
        for _ in 0..20000 {
            let (b, dt) = gau.measure(&pose, &lm, open, &mut rng);
            sq += b[0].bearing.powi(2);
            jit += dt * dt;
        }
        assert!(((sq / 20000.0).sqrt() / k - 1.0).abs() < 0.03);
        assert!(((jit / 20000.0).sqrt() / 0.1 - 1.0).abs() < 0.03);
    }

    #[test]
    fn relative_observations_match_the_geometry() {
        let s = RelativeSensor {
            range_stddev: 0.0,
            bearing_stddev: 0.0,
            ..Default::default()
        };
        let obs = Isometry2::new(Vector2::new(1.0, 0.0), PI);
        let targets = [
            Point2::new(1.0, 0.0),
            Point2::new(-1.0, 0.0),
            Point2::new(1.0, 3.0),
            Point2::new(9.0, 0.0),
        ];
        let r = s.measure(&obs, &targets, open, &mut ChaCha8Rng::seed_from_u64(0));
        assert_eq!(r.len(), 2); // itself and the far one are skipped
        assert_eq!(r[0].target, 1);
        assert!((r[0].range - 2.0).abs() < 1e-12 && r[0].bearing.abs() < 1e-12);
        assert!((r[1].range - 3.0).abs() < 1e-12 && (r[1].bearing + FRAC_PI_2).abs() < 1e-12);
        let noisy = RelativeSensor::default();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let rs: Vec<f64> = (0..5000)
            .map(|_| noisy.measure(&obs, &targets[1..2], open, &mut rng)[0].range)
            .collect();
        let mean = rs.iter().sum::<f64>() / rs.len() as f64;
        let sd = (rs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / rs.len() as f64).sqrt();
        assert!((mean - 2.0).abs() < 0.005 && (sd / 0.05 - 1.0).abs() < 0.05);
    }
}
