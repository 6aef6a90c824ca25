//! The two estimators behind one interface: rows `a^T p0 = b` in, `p0` out.

use multibot_rtls::{KalmanConfig, KalmanFilter, Rtls, RtlsConfig};
use nalgebra::{DVector, Matrix2, Vector2};

use crate::{Error, LocalizerConfig};

/// A solver of the localizer's rows for the 2-vector `p0`.
pub trait PositionSolver {
    /// Folds in one row with its equation-error variance `r_var` and the process-noise
    /// variance `q_var` accumulated since the previous row (solvers that model neither
    /// ignore them).
    fn push_row(&mut self, a: [f64; 2], b: f64, r_var: f64, q_var: f64) -> Result<(), String>;
    /// The current solution, if determined.
    fn position(&self) -> Option<Vector2<f64>>;
    /// Whether the last solution needed a lowered rank (near-parallel rows).
    fn degenerate(&self) -> bool;
}

/// Recursive TLS with forgetting ([`multibot_rtls::Rtls`]).
pub struct RtlsSolver {
    rtls: Rtls,
}

impl RtlsSolver {
    /// A solver with the localizer's tolerances and forgetting factor.
    pub fn new(cfg: &LocalizerConfig) -> Result<RtlsSolver, Error> {
        let config = RtlsConfig {
            zero_tolerance: cfg.zero_tolerance,
            gap_tolerance: cfg.gap_tolerance,
            forgetting: cfg.forgetting,
            ..RtlsConfig::default()
        };
        let rtls = Rtls::new(2, config).map_err(|e| Error::BadParameter("rtls", e.to_string()))?;
        Ok(RtlsSolver { rtls })
    }

    /// The RTLS solver.
    pub fn rtls(&self) -> &Rtls {
        &self.rtls
    }
}

impl PositionSolver for RtlsSolver {
    fn push_row(&mut self, a: [f64; 2], b: f64, _r_var: f64, _q_var: f64) -> Result<(), String> {
        self.rtls.push(&a, b).map_err(|e| e.to_string())
    }

    fn position(&self) -> Option<Vector2<f64>> {
        let s = self.rtls.solution().ok()?;
        let x = Vector2::new(s.x[0], s.x[1]);
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    fn degenerate(&self) -> bool {
        self.rtls
            .solution()
            .map(|s| s.rank_lowered > 0 || s.noise_dim > 1)
            .unwrap_or(true)
    }
}

/// The Kalman filter on the same rows: state `p0`, a random walk of the odometry drift's
/// variance between rows, measurement variance per row.
pub struct KfSolver {
    kf: KalmanFilter,
}

impl KfSolver {
    /// A filter starting at the configured prior.
    pub fn new(cfg: &LocalizerConfig) -> KfSolver {
        let config = KalmanConfig {
            initial_std: cfg.kf_initial_stddev,
            process_noise_std: 0.0,
            measurement_std: 1.0,
        };
        let x0 = DVector::from_vec(vec![cfg.kf_initial_x, cfg.kf_initial_y]);
        let kf = KalmanFilter::from_config(2, Some(x0), &config).expect("validated config");
        KfSolver { kf }
    }

    /// Restarts the filter at the prior `x` with covariance `p` (symmetric PSD).
    pub fn set_prior(&mut self, x: Vector2<f64>, p: Matrix2<f64>) -> Result<(), String> {
        let kf = KalmanFilter::new(
            DVector::from_vec(vec![x.x, x.y]),
            nalgebra::DMatrix::from_row_slice(2, 2, &[p[(0, 0)], p[(0, 1)], p[(1, 0)], p[(1, 1)]]),
            nalgebra::DMatrix::zeros(2, 2),
            1.0,
        )
        .map_err(|e| e.to_string())?;
        self.kf = kf;
        Ok(())
    }

    /// State and covariance.
    pub fn state(&self) -> (Vector2<f64>, Matrix2<f64>) {
        let x = self.kf.state();
        let p = self.kf.covariance();
        (
            Vector2::new(x[0], x[1]),
            Matrix2::new(p[(0, 0)], p[(0, 1)], p[(1, 0)], p[(1, 1)]),
        )
    }
}

impl PositionSolver for KfSolver {
    fn push_row(&mut self, a: [f64; 2], b: f64, r_var: f64, q_var: f64) -> Result<(), String> {
        if !(r_var.is_finite() && q_var.is_finite() && q_var >= 0.0) {
            return Err("non-finite noise variance".into());
        }
        // Prediction with this row's process noise: P <- P + q I (the filter's own Q is a
        // constant per step; the odometry drift grows with the distance travelled).
        let grown = self.kf.covariance() + nalgebra::DMatrix::identity(2, 2) * q_var;
        let x = self.kf.state().clone();
        let zero = nalgebra::DMatrix::zeros(2, 2);
        self.kf = KalmanFilter::new(x, grown, zero, r_var.max(1e-12)).map_err(|e| e.to_string())?;
        self.kf.update(&a, b).map(|_| ()).map_err(|e| e.to_string())
    }

    fn position(&self) -> Option<Vector2<f64>> {
        Some(self.state().0)
    }

    fn degenerate(&self) -> bool {
        false
    }
}
