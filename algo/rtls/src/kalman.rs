//! Discrete Kalman filter for a static or slowly varying state observed through scalar
//! linear measurements `b_i = a_i^T x + v_i`, `v_i ~ N(0, R)` (the paper's comparison filter).
//!
//! State model `x_{k+1} = x_k + w_k`, `w_k ~ N(0, Q)` (identity transition). Equations:
//! predict `P <- P + Q`; update `S = a^T P a + R`, `K = P a / S`, `x <- x + K (b - a^T x)`,
//! `P <- (I - K a^T) P (I - K a^T)^T + K R K^T` (Joseph form: the same value as the textbook
//! `(I - K a^T) P` in exact arithmetic, but it stays symmetric positive semidefinite).
//! Unlike TLS, the filter treats `a_i` as exact.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, check_finite_len, check_matrix, invalid, RtlsError};

/// Isotropic Kalman filter parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KalmanConfig {
    /// Standard deviation of the initial state estimate (state units; the initial state is 0
    /// unless given). Default `1000.0`: a vague prior, larger than any start offset in the
    /// experiments and the maps (metres or millimetres alike), so the data dominate quickly.
    pub initial_std: f64,
    /// Process-noise standard deviation per prediction step (state units). Default `0.0`: the
    /// state is static (a start position); set it > 0 for a slowly varying state.
    pub process_noise_std: f64,
    /// Measurement-noise standard deviation of `b` (units of `b`). Default `1.0`; tune it to
    /// the equation error of the application (the experiments tune it from simulation).
    pub measurement_std: f64,
}

impl Default for KalmanConfig {
    fn default() -> Self {
        Self {
            initial_std: 1000.0,
            process_noise_std: 0.0,
            measurement_std: 1.0,
        }
    }
}

impl KalmanConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<(), RtlsError> {
        if !(self.initial_std.is_finite() && self.initial_std > 0.0) {
            return Err(invalid(
                "initial_std",
                format!("must be finite and > 0, got {}", self.initial_std),
            ));
        }
        if !(self.process_noise_std.is_finite() && self.process_noise_std >= 0.0) {
            return Err(invalid(
                "process_noise_std",
                format!("must be finite and >= 0, got {}", self.process_noise_std),
            ));
        }
        if !(self.measurement_std.is_finite() && self.measurement_std > 0.0) {
            return Err(invalid(
                "measurement_std",
                format!("must be finite and > 0, got {}", self.measurement_std),
            ));
        }
        Ok(())
    }
}

/// Kalman filter state `(x, P)` with process noise `Q` and measurement variance `R`.
#[derive(Debug, Clone)]
pub struct KalmanFilter {
    x: DVector<f64>,
    p: DMatrix<f64>,
    q: DMatrix<f64>,
    r: f64,
}

impl KalmanFilter {
    /// A filter from an initial state `x0`, covariance `p0` (n x n, symmetric PSD), process
    /// noise `q` (n x n, symmetric PSD) and measurement variance `r > 0`.
    pub fn new(
        x0: DVector<f64>,
        p0: DMatrix<f64>,
        q: DMatrix<f64>,
        r: f64,
    ) -> Result<Self, RtlsError> {
        let n = x0.len();
        if n == 0 {
            return Err(invalid("x0", "the state needs at least one entry"));
        }
        check_finite(x0.as_slice())?;
        check_matrix("p0", &p0, n, n)?;
        check_matrix("q", &q, n, n)?;
        check_psd("p0", &p0)?;
        check_psd("q", &q)?;
        if !(r.is_finite() && r > 0.0) {
            return Err(invalid("r", format!("must be finite and > 0, got {r}")));
        }
        Ok(Self { x: x0, p: p0, q, r })
    }

    /// An n-state filter from a [`KalmanConfig`], starting at `x0` (zeros when `None`).
    pub fn from_config(
        n: usize,
        x0: Option<DVector<f64>>,
        config: &KalmanConfig,
    ) -> Result<Self, RtlsError> {
        config.validate()?;
        let x0 = x0.unwrap_or_else(|| DVector::zeros(n));
        if x0.len() != n {
            return Err(RtlsError::WrongLength {
                expected: n,
                got: x0.len(),
            });
        }
        Self::new(
            x0,
            DMatrix::identity(n, n) * config.initial_std.powi(2),
            DMatrix::identity(n, n) * config.process_noise_std.powi(2),
            config.measurement_std.powi(2),
        )
    }

    /// Prediction step `P <- P + Q` (the state itself does not move).
    pub fn predict(&mut self) {
        self.p += &self.q;
    }

    /// Measurement update with `b = a^T x + v`; returns the innovation `b - a^T x`. A wrong
    /// length or a non-finite value is an error and leaves the state unchanged.
    pub fn update(&mut self, a: &[f64], b: f64) -> Result<f64, RtlsError> {
        let n = self.x.len();
        check_finite_len(a, n)?;
        check_finite(&[b])?;
        let a = DVector::from_column_slice(a);
        let pa = &self.p * &a;
        let s = a.dot(&pa) + self.r;
        let k = pa / s;
        let innovation = b - a.dot(&self.x);
        self.x += &k * innovation;
        let ika = DMatrix::identity(n, n) - &k * a.transpose();
        let p = &ika * &self.p * ika.transpose() + &k * k.transpose() * self.r;
        self.p = (&p + p.transpose()) * 0.5;
        Ok(innovation)
    }

    /// `predict` then `update`.
    pub fn step(&mut self, a: &[f64], b: f64) -> Result<f64, RtlsError> {
        let n = self.x.len();
        check_finite_len(a, n)?;
        check_finite(&[b])?;
        self.predict();
        self.update(a, b)
    }

    /// The state estimate.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    /// The state covariance `P`.
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// The measurement variance `R`.
    pub fn measurement_variance(&self) -> f64 {
        self.r
    }

    /// Sets the measurement variance `R` (> 0).
    pub fn set_measurement_variance(&mut self, r: f64) -> Result<(), RtlsError> {
        if !(r.is_finite() && r > 0.0) {
            return Err(invalid("r", format!("must be finite and > 0, got {r}")));
        }
        self.r = r;
        Ok(())
    }
}

/// Symmetric (to 1e-9 relative) with eigenvalues >= -1e-12 relative.
fn check_psd(name: &'static str, m: &DMatrix<f64>) -> Result<(), RtlsError> {
    let scale = m.amax().max(f64::MIN_POSITIVE);
    if (m - m.transpose()).amax() > 1e-9 * scale {
        return Err(RtlsError::NotPositiveDefinite { name });
    }
    let eig = m.clone().symmetric_eigen();
    if eig.eigenvalues.min() < -1e-12 * scale {
        return Err(RtlsError::NotPositiveDefinite { name });
    }
    Ok(())
}
