//! The three simulated scenarios (geometry, error model, rows).
//!
//! Choices where the transcription is silent or lost its numbers are marked "choice".

use nalgebra::DVector;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::{ErrorGroup, Scenario, Trial};

/// Normal sample with standard deviation `std` (0 gives 0 without drawing).
fn normal(rng: &mut ChaCha8Rng, std: f64) -> f64 {
    if std > 0.0 {
        Normal::new(0.0, std).map(|n| n.sample(rng)).unwrap_or(0.0)
    } else {
        0.0
    }
}

/// Uniform sample in `[-half, half]` (0 gives 0 without drawing).
fn uniform(rng: &mut ChaCha8Rng, half: f64) -> f64 {
    if half > 0.0 {
        rng.random_range(-half..=half)
    } else {
        0.0
    }
}

/// Experiment 1: one landmark at (0, 0), straight run along +x.
#[derive(Debug, Clone, PartialEq)]
pub struct OneLandmark {
    /// True start (x, y).
    pub start: [f64; 2],
    /// Velocity per time unit.
    pub velocity: f64,
    /// Scale `gamma_s` of the leading column.
    pub column_scale: f64,
    /// Number of measurements.
    pub measurements: usize,
}

impl OneLandmark {
    /// The paper's setting: start (-460, -455), v = 20, gamma_s = 100, 15 measurements.
    pub fn paper() -> Self {
        Self {
            start: [-460.0, -455.0],
            velocity: 20.0,
            column_scale: 100.0,
            measurements: 15,
        }
    }
}

impl Scenario for OneLandmark {
    fn unknowns(&self) -> usize {
        2
    }

    /// Measurement k (0-based) is taken at time `k` (choice: the first at the start
    /// position); the robot is really at `x + (k + dt) v` with `dt ~ N(0, s^2)` while the
    /// filters use `b_k = -k v`; the bearing gets a uniform error.
    fn simulate(&self, group: &ErrorGroup, rng: &mut ChaCha8Rng) -> Trial {
        let [x0, y0] = self.start;
        let half = group.angle_error_deg.to_radians();
        let steps = (0..self.measurements)
            .map(|k| {
                let t = k as f64 + normal(rng, group.time_std);
                let px = x0 + t * self.velocity;
                let alpha = (-y0).atan2(-px) + uniform(rng, half);
                let a = vec![self.column_scale, -alpha.cos() / alpha.sin()];
                vec![(a, -(k as f64) * self.velocity)]
            })
            .collect();
        Trial {
            steps,
            true_state: DVector::from_vec(vec![x0 / self.column_scale, y0]),
            true_start: self.start,
        }
    }

    fn start_of(&self, state: &DVector<f64>) -> [f64; 2] {
        [state[0] * self.column_scale, state[1]]
    }

    fn unknown_scales(&self) -> Vec<f64> {
        vec![self.column_scale, 1.0]
    }
}

/// Experiment 2: camera at 90° to the heading, the paper's lab runs simulated.
///
/// Choices (the transcription lost the field of view and gives no noise figures): each run
/// draws the landmark's lateral distance `-y` uniformly in 2000..3000 mm and the start so
/// that the landmark passes the camera axis near the middle image (x offset ±150 mm); the
/// true mean velocity is uniform in 21.4..22.5 mm/s (the paper's range of run averages) and
/// each 12 s segment deviates from it by N(0, 0.3^2) mm/s; image times have N(0, 0.1^2) s
/// jitter; the bearing has a per-run bias (heading / mounting error) uniform in ±1° plus a
/// per-image uniform error of ±0.5°; a run whose bearings leave the ±22.5° field of view is
/// redrawn. The filters use the nominal 20 mm/s and the nominal image times.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraRuns {
    /// Images per run.
    pub images: usize,
    /// Seconds between images.
    pub interval: f64,
    /// Robot start time `tau_0` (s).
    pub t0: f64,
    /// Velocity the filters assume (mm/s).
    pub nominal_velocity: f64,
    /// Range of the true mean velocity (mm/s).
    pub true_velocity: [f64; 2],
    /// Std of the per-segment velocity deviation (mm/s).
    pub velocity_jitter: f64,
    /// Std of the image time error (s).
    pub time_std: f64,
    /// Half-width of the per-run bearing bias (deg).
    pub bias_deg: f64,
    /// Half-width of the per-image bearing error (deg).
    pub angle_error_deg: f64,
    /// Half field of view (deg).
    pub half_fov_deg: f64,
    /// Range of the lateral distance `-y` (mm).
    pub lateral: [f64; 2],
    /// Scale `gamma_s` of the leading column.
    pub column_scale: f64,
}

impl CameraRuns {
    /// The setting described in the type documentation.
    pub fn paper() -> Self {
        Self {
            images: 5,
            interval: 12.0,
            t0: 0.0,
            nominal_velocity: 20.0,
            true_velocity: [21.4, 22.5],
            velocity_jitter: 0.3,
            time_std: 0.1,
            bias_deg: 1.0,
            angle_error_deg: 0.5,
            half_fov_deg: 22.5,
            lateral: [2000.0, 3000.0],
            column_scale: 100.0,
        }
    }

    /// The per-image error part as an [`ErrorGroup`] (for labels).
    pub fn error_group(&self) -> ErrorGroup {
        ErrorGroup {
            angle_error_deg: self.angle_error_deg,
            time_std: self.time_std,
        }
    }
}

impl Scenario for CameraRuns {
    fn unknowns(&self) -> usize {
        2
    }

    fn simulate(&self, group: &ErrorGroup, rng: &mut ChaCha8Rng) -> Trial {
        let half_fov = self.half_fov_deg.to_radians();
        loop {
            let y0 = -rng.random_range(self.lateral[0]..=self.lateral[1]);
            let v_mean = rng.random_range(self.true_velocity[0]..=self.true_velocity[1]);
            let mid = (self.images - 1) as f64 / 2.0;
            let x0 = -(self.t0 + mid * self.interval) * v_mean + uniform(rng, 150.0);
            let bias = uniform(rng, self.bias_deg.to_radians());
            let mut px = x0;
            let mut t_prev = self.t0;
            let mut steps = Vec::with_capacity(self.images);
            let mut in_view = true;
            for i in 0..self.images {
                let nominal = self.t0 + i as f64 * self.interval;
                let t = nominal + normal(rng, group.time_std);
                let v = v_mean + normal(rng, self.velocity_jitter);
                px += v * (t - t_prev);
                t_prev = t;
                let beta_true = (px / y0).atan();
                in_view &= beta_true.abs() <= half_fov;
                let beta = beta_true + bias + uniform(rng, group.angle_error_deg.to_radians());
                let a = vec![self.column_scale, -beta.tan()];
                steps.push(vec![(a, -nominal * self.nominal_velocity)]);
            }
            if in_view {
                return Trial {
                    steps,
                    true_state: DVector::from_vec(vec![x0 / self.column_scale, y0]),
                    true_start: [x0, y0],
                };
            }
        }
    }

    fn start_of(&self, state: &DVector<f64>) -> [f64; 2] {
        [state[0] * self.column_scale, state[1]]
    }

    fn unknown_scales(&self) -> Vec<f64> {
        vec![self.column_scale, 1.0]
    }
}

/// Experiment 3: two landmarks, landmark 1 at (0, 0), landmark 2 at unknown (l, m).
#[derive(Debug, Clone, PartialEq)]
pub struct TwoLandmarks {
    /// True start (x, y).
    pub start: [f64; 2],
    /// True (l, m) of landmark 2 (choice: the transcription does not give it; (-600, 100)
    /// keeps the two bearings 60° apart along the run).
    pub landmark2: [f64; 2],
    /// Velocity per time unit.
    pub velocity: f64,
    /// Number of measurement steps (two rows each).
    pub measurements: usize,
}

impl TwoLandmarks {
    /// Start (-460, -455), v = 20, 15 steps, landmark 2 at (-600, 100).
    pub fn paper() -> Self {
        Self {
            start: [-460.0, -455.0],
            landmark2: [-600.0, 100.0],
            velocity: 20.0,
            measurements: 15,
        }
    }
}

impl Scenario for TwoLandmarks {
    fn unknowns(&self) -> usize {
        4
    }

    /// Step k at time k: both bearings from the true position `x + (k + dt) v` (one time
    /// error per step), each with its own uniform angle error; rows
    /// `[-sin a1, cos a1, 0, 0] = k v sin a1` and
    /// `[-sin a2, cos a2, sin a2, -cos a2] = k v sin a2`.
    fn simulate(&self, group: &ErrorGroup, rng: &mut ChaCha8Rng) -> Trial {
        let [x0, y0] = self.start;
        let [l, m] = self.landmark2;
        let half = group.angle_error_deg.to_radians();
        let steps = (0..self.measurements)
            .map(|k| {
                let t = k as f64 + normal(rng, group.time_std);
                let px = x0 + t * self.velocity;
                let a1 = (-y0).atan2(-px) + uniform(rng, half);
                let a2 = (m - y0).atan2(l - px) + uniform(rng, half);
                let d = k as f64 * self.velocity;
                vec![
                    (vec![-a1.sin(), a1.cos(), 0.0, 0.0], d * a1.sin()),
                    (vec![-a2.sin(), a2.cos(), a2.sin(), -a2.cos()], d * a2.sin()),
                ]
            })
            .collect();
        Trial {
            steps,
            true_state: DVector::from_vec(vec![x0, y0, l, m]),
            true_start: self.start,
        }
    }

    fn start_of(&self, state: &DVector<f64>) -> [f64; 2] {
        [state[0], state[1]]
    }

    fn unknown_scales(&self) -> Vec<f64> {
        vec![1.0; 4]
    }
}
