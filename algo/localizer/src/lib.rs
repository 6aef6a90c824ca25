//! Landmark-bearing localization of one robot from bearings to known landmarks plus its
//! odometry, with the equations of `localizer-rtls.md` solved two ways side by side:
//! recursive total least squares ([`multibot_rtls`], errors in both A and b) and a Kalman
//! filter on the same rows.
//!
//! # Model
//! The unknown is `p0`, the map position of the odometry frame's origin (the translation of
//! `map_from_odom`). At a bearing's stamp the odometry says the robot is at `d` (odom frame);
//! with the heading offset `psi` (the map yaw of the odom x axis) its map position is
//! `p0 + R(psi) d`, and the global bearing to landmark `l` is
//! `phi = psi + odom_yaw + bearing`. The landmark lies on the ray, so
//! `[-sin phi, cos phi] . p0 = sin phi (D_x - l_x) - cos phi (D_y - l_y)` with `D = R(psi) d`:
//! one row `a^T p0 = b` per bearing, `a` noisy through the angle, `b` through the angle and
//! the odometry. A forgetting factor lets `p0` follow slow odometry drift.
//!
//! `psi` starts at [`LocalizerConfig::initial_yaw`] and, while the position is well known,
//! is corrected towards each frame's mean bearing residual (odometry heading drifts by about
//! 1 degree per 45 degrees turned).
//!
//! # Uncertainty
//! The RTLS covariance is `s^2 M^-1`: `M = sum w a a^T` (the geometry; near-parallel rows
//! make it nearly singular) and `s^2` the forgetting-weighted mean squared residual of the
//! RTLS solution (the fit). The Kalman filter reports its own `P`. Both grow with the
//! odometry drift variance accumulated since the last bearing (long gaps), and are capped
//! at [`LocalizerConfig::max_stddev`] ("nothing known").

mod config;
mod odom_buffer;
mod solvers;

pub use config::LocalizerConfig;
pub use odom_buffer::OdomBuffer;
pub use solvers::{KfSolver, PositionSolver, RtlsSolver};

use nalgebra::{Isometry2, Matrix2, Matrix3, UnitComplex, Vector2};

/// Errors of the localizer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    #[error("parameter '{0}': {1}")]
    BadParameter(&'static str, String),
    #[error("no odometry yet")]
    NoOdometry,
    #[error("bearing stamp {stamp:.3} s is outside the odometry history ({from:.3} .. {to:.3} s)")]
    OutsideHistory { stamp: f64, from: f64, to: f64 },
    #[error("non-finite stamp or odometry")]
    NonFinite,
    #[error("odometry at ({x:.3e}, {y:.3e}), beyond 1e6 m: not a pose")]
    OutOfRange { x: f64, y: f64 },
}

/// One bearing to a known landmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bearing {
    /// The landmark's map position (m).
    pub landmark: Vector2<f64>,
    /// Angle of the landmark in the robot's base frame (rad, counter-clockwise).
    pub bearing: f64,
    /// Standard deviation of the bearing (rad); 0 = unknown (the configured default).
    pub stddev: f64,
}

/// Which estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Recursive total least squares.
    Rtls,
    /// Kalman filter.
    Kf,
}

/// A pose estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The map -> odom transform (`map_from_odom`).
    pub map_from_odom: Isometry2<f64>,
    /// The robot's map pose at the newest odometry (`map_from_base`).
    pub map_from_base: Isometry2<f64>,
    /// Covariance of (x, y, yaw) of `map_from_base` (m^2, rad^2).
    pub covariance: Matrix3<f64>,
    /// Measurement rows folded in since the last reset.
    pub rows: usize,
    /// The solver could not determine the position well (too few rows, near-parallel
    /// bearings, or a lowered rank): the covariance says how little is known.
    pub degenerate: bool,
}

/// What became of one frame of bearings.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameReport {
    /// Bearings folded in.
    pub used: usize,
    /// Bearings skipped, with the reason.
    pub skipped: Vec<String>,
}

/// Landmark coordinates beyond this (m, either axis) are no map position (a corrupted
/// message or a unit error): such bearings are skipped. Their rows would be so large that
/// no amount of good data, or forgetting, could outweigh them.
pub const MAX_COORDINATE: f64 = 1e6;

/// The localizer of one robot.
pub struct Localizer {
    cfg: LocalizerConfig,
    odom: OdomBuffer,
    rtls: RtlsSolver,
    kf: KfSolver,
    /// Heading offset psi (rad) and its variance (rad^2).
    yaw: f64,
    yaw_var: f64,
    /// Odometry heading and distance travelled at the previous frame (heading drift).
    last_frame_odom: Option<(f64, f64)>,
    /// Forgetting-weighted sums of `[a; b][a; b]^T` and of the weights.
    moments: Matrix3<f64>,
    weight: f64,
    rows: usize,
    /// Distance travelled at the last folded-in bearing, and the stamp.
    last_fix: Option<(f64, f64)>,
    /// Distance travelled at the previous KF update (process noise).
    kf_travelled: f64,
    /// The KF was given a pose ([`Localizer::set_pose`]): its prior is an estimate.
    seeded: bool,
}

impl Localizer {
    /// A localizer that knows nothing yet.
    pub fn new(cfg: LocalizerConfig) -> Result<Localizer, Error> {
        cfg.validate()?;
        Ok(Localizer {
            rtls: RtlsSolver::new(&cfg)?,
            kf: KfSolver::new(&cfg),
            odom: OdomBuffer::new(30.0),
            yaw: cfg.initial_yaw,
            yaw_var: 0.0,
            last_frame_odom: None,
            moments: Matrix3::zeros(),
            weight: 0.0,
            rows: 0,
            last_fix: None,
            kf_travelled: 0.0,
            seeded: false,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LocalizerConfig {
        &self.cfg
    }

    /// Forgets every measurement (a teleport, a reset, a clock jump).
    pub fn reset(&mut self) {
        *self = Localizer::new(self.cfg.clone()).expect("validated config");
    }

    /// A pose given from outside (RViz's "2D Pose Estimate", `initialpose`): the robot's map
    /// pose `map_from_base` at time `t` (s) with the covariance of (x, y, yaw). Both
    /// estimators restart, keeping the odometry: the heading offset `psi` becomes the given
    /// yaw less the odometry's at `t` (variance the yaw's), the Kalman filter starts at the
    /// `p0` that puts the robot there (covariance the position's plus what the yaw's variance
    /// moves it by, `|d|^2 var(yaw)` across `d`), and is published at once; RTLS, which has no
    /// prior in the paper, solves anew from the next bearings with the corrected heading.
    /// `t` outside the odometry history (or 0, a stamp never set) takes the newest odometry.
    /// Non-finite values or a covariance with a negative or non-finite diagonal are refused
    /// and change nothing.
    pub fn set_pose(
        &mut self,
        t: f64,
        map_from_base: Isometry2<f64>,
        covariance: Matrix3<f64>,
    ) -> Result<(), Error> {
        let v = map_from_base.translation.vector;
        let yaw = map_from_base.rotation.angle();
        let finite = t.is_finite()
            && v.x.is_finite()
            && v.y.is_finite()
            && yaw.is_finite()
            && covariance.iter().all(|c| c.is_finite());
        if !finite || (0..3).any(|i| covariance[(i, i)] < 0.0) {
            return Err(Error::NonFinite);
        }
        if v.x.abs() > MAX_COORDINATE || v.y.abs() > MAX_COORDINATE {
            return Err(Error::OutOfRange { x: v.x, y: v.y });
        }
        let (odom_pose, travelled) = match self.odom.at(t, self.cfg.max_time_offset) {
            Some(at) => at,
            None => match self.odom.latest() {
                Some((_, p)) => (p, self.odom.travelled()),
                None => return Err(Error::NoOdometry),
            },
        };
        let psi = wrap(yaw - odom_pose.rotation.angle());
        let d = UnitComplex::new(psi) * odom_pose.translation.vector;
        let p0 = v - d;
        // d p0 / d psi = -R'(psi) d_odom = (d_y, -d_x).
        let j = Vector2::new(d.y, -d.x);
        let min_var = 1e-6;
        let mut p = covariance.fixed_view::<2, 2>(0, 0).into_owned();
        p = 0.5 * (p + p.transpose()) + j * j.transpose() * covariance[(2, 2)];
        p[(0, 0)] = p[(0, 0)].max(min_var);
        p[(1, 1)] = p[(1, 1)].max(min_var);
        // (A non-PSD off-diagonal: keep the variances only.)
        if p.determinant() < 0.0 {
            p[(0, 1)] = 0.0;
            p[(1, 0)] = 0.0;
        }
        let odom = self.odom.clone();
        self.reset();
        self.odom = odom;
        self.kf
            .set_prior(p0, p)
            .map_err(|e| Error::BadParameter("initial pose covariance", e))?;
        self.yaw = psi;
        self.yaw_var = covariance[(2, 2)];
        self.seeded = true;
        self.kf_travelled = travelled;
        self.last_fix = Some((travelled, t));
        Ok(())
    }

    /// Feeds an odometry pose (`odom_from_base`) at time `t` (s). A stamp older than the
    /// newest one (the clock went back) resets the localizer; returns true then.
    pub fn on_odometry(&mut self, t: f64, odom_from_base: Isometry2<f64>) -> Result<bool, Error> {
        let v = odom_from_base.translation.vector;
        if !(t.is_finite()
            && v.x.is_finite()
            && v.y.is_finite()
            && odom_from_base.rotation.angle().is_finite())
        {
            return Err(Error::NonFinite);
        }
        if v.x.abs() > MAX_COORDINATE || v.y.abs() > MAX_COORDINATE {
            return Err(Error::OutOfRange { x: v.x, y: v.y });
        }
        if self.odom.latest().is_some_and(|(last, _)| t < last) {
            self.reset();
            self.odom.push(t, odom_from_base);
            return Ok(true);
        }
        self.odom.push(t, odom_from_base);
        Ok(false)
    }

    /// Folds in one camera frame of bearings taken at `t`. Non-finite or too-near bearings
    /// are skipped and reported; a frame outside the odometry history is an error.
    pub fn on_bearings(&mut self, t: f64, bearings: &[Bearing]) -> Result<FrameReport, Error> {
        if !t.is_finite() {
            return Err(Error::NonFinite);
        }
        let (from, to) = match (self.odom.first(), self.odom.latest()) {
            (Some(f), Some((l, _))) => (f, l),
            _ => return Err(Error::NoOdometry),
        };
        let Some((odom_pose, travelled)) = self.odom.at(t, self.cfg.max_time_offset) else {
            return Err(Error::OutsideHistory { stamp: t, from, to });
        };
        let mut report = FrameReport::default();
        // The heading offset drifts with the odometry's heading error since the last frame.
        let theta = odom_pose.rotation.angle();
        if let Some((th, dist)) = self.last_frame_odom {
            self.yaw_var += self.cfg.heading_drift_per_45deg.powi(2) * wrap(theta - th).abs()
                / std::f64::consts::FRAC_PI_4
                + self.cfg.heading_drift_per_m.powi(2) * (travelled - dist).abs();
        }
        self.last_frame_odom = Some((theta, travelled));
        let rot = UnitComplex::new(self.yaw);
        let d = rot * odom_pose.translation.vector;
        let base_yaw = self.yaw + theta;
        let here = self.rtls_position().map(|p0| p0 + d);
        let mut residuals = Vec::new();
        for (j, m) in bearings.iter().enumerate() {
            let l = m.landmark;
            if !(l.x.is_finite()
                && l.y.is_finite()
                && m.bearing.is_finite()
                && m.stddev.is_finite())
            {
                report
                    .skipped
                    .push(format!("bearing {j}: non-finite value"));
                continue;
            }
            if l.x.abs() > MAX_COORDINATE || l.y.abs() > MAX_COORDINATE {
                report.skipped.push(format!(
                    "bearing {j}: landmark at ({:.3e}, {:.3e}), beyond {MAX_COORDINATE:e} m: not a map position",
                    l.x, l.y
                ));
                continue;
            }
            if let Some(p) = here {
                if (l - p).norm() < self.cfg.min_landmark_range {
                    report.skipped.push(format!(
                        "bearing {j}: landmark closer than min_landmark_range"
                    ));
                    continue;
                }
            }
            let phi = base_yaw + m.bearing;
            let (s, c) = phi.sin_cos();
            let a = [-s, c];
            let b = s * (d.x - l.x) - c * (d.y - l.y);
            // Equation error: the angle error moves the line by range * dphi at the
            // landmark; odometry drift adds its own variance.
            let sigma = if m.stddev > 0.0 {
                m.stddev
            } else {
                self.cfg.default_bearing_stddev
            };
            let range = here.map(|p| (l - p).norm()).unwrap_or(5.0);
            let r_var = (range * sigma).powi(2) + 1e-9;
            let q_var =
                self.cfg.odom_stddev_per_m.powi(2) * (travelled - self.kf_travelled).max(0.0);
            self.kf_travelled = travelled;
            if let Err(e) = self.rtls.push_row(a, b, r_var, q_var) {
                report.skipped.push(format!("bearing {j}: {e}"));
                continue;
            }
            if let Err(e) = self.kf.push_row(a, b, r_var, q_var) {
                report
                    .skipped
                    .push(format!("bearing {j}: Kalman filter: {e}"));
            }
            let beta = self.cfg.forgetting;
            let z = nalgebra::Vector3::new(a[0], a[1], b);
            self.moments = self.moments * beta + z * z.transpose();
            self.weight = self.weight * beta + 1.0;
            self.rows += 1;
            report.used += 1;
            if let Some(p) = here {
                let predicted = (l.y - p.y).atan2(l.x - p.x);
                residuals.push(HeadingResidual {
                    angle: wrap(predicted - phi),
                    direction: predicted,
                    range,
                    variance: sigma * sigma,
                });
            }
        }
        if report.used > 0 {
            self.last_fix = Some((travelled, t));
        }
        self.correct_heading(&residuals);
        Ok(report)
    }

    /// Stamp and distance travelled at the last folded-in bearing.
    pub fn last_fix(&self) -> Option<(f64, f64)> {
        self.last_fix.map(|(d, t)| (t, d))
    }

    /// The estimate of `method` at the newest odometry; `None` before any odometry and
    /// before the method's first solution: for RTLS enough independent rows, for the KF
    /// one bearing folded in or a pose given ([`Localizer::set_pose`]; its configured prior
    /// alone is a guess, not an estimate: published, it would read as the robot standing at
    /// the prior's mean).
    pub fn estimate(&self, method: Method) -> Option<Estimate> {
        let (_, odom_pose) = self.odom.latest()?;
        let cap = self.cfg.max_stddev.powi(2);
        let (p0, mut cov, mut degenerate) = match method {
            Method::Rtls => match self.rtls_position() {
                Some(p0) => {
                    let (cov, deg) = self.rtls_covariance(&p0);
                    (p0, cov, deg || self.rtls.degenerate())
                }
                // No solution yet (too few independent rows): nothing to publish, rather
                // than the origin with a huge covariance.
                None => return None,
            },
            Method::Kf => {
                if self.rows == 0 && !self.seeded {
                    return None;
                }
                let (x, p) = self.kf.state();
                (x, p, !self.seeded && self.rows < self.cfg.min_rows)
            }
        };
        // Odometry drift since the last bearing (a long gap means a wide covariance).
        let since = self.odom.travelled() - self.last_fix.map(|(d, _)| d).unwrap_or(0.0);
        cov += Matrix2::identity() * self.cfg.odom_stddev_per_m.powi(2) * since.max(0.0);
        if !(cov.iter().all(|v| v.is_finite()) && cov[(0, 0)] < cap && cov[(1, 1)] < cap) {
            cov = Matrix2::identity() * cap;
            degenerate = true;
        }
        let map_from_odom = Isometry2::from_parts(p0.into(), UnitComplex::new(self.yaw));
        let map_from_base = map_from_odom * odom_pose;
        let mut c3 = Matrix3::zeros();
        c3.fixed_view_mut::<2, 2>(0, 0).copy_from(&cov);
        c3[(2, 2)] = self.yaw_var.max(1e-6);
        Some(Estimate {
            map_from_odom,
            map_from_base,
            covariance: c3,
            rows: self.rows,
            degenerate,
        })
    }

    fn rtls_position(&self) -> Option<Vector2<f64>> {
        if self.rows < self.cfg.min_rows {
            return None;
        }
        self.rtls.position()
    }

    /// `s^2 M^-1` and whether the geometry is degenerate.
    fn rtls_covariance(&self, p0: &Vector2<f64>) -> (Matrix2<f64>, bool) {
        let cap = self.cfg.max_stddev.powi(2);
        let m = self.moments.fixed_view::<2, 2>(0, 0).into_owned();
        let x = nalgebra::Vector3::new(p0.x, p0.y, -1.0);
        let dof = (self.weight - 2.0).max(1e-3);
        let s2 = ((x.transpose() * self.moments * x)[(0, 0)] / dof).max(1e-12);
        let eig = m.symmetric_eigenvalues();
        let (lo, hi) = (eig.min(), eig.max());
        if lo <= hi * 1e-8 {
            return (Matrix2::identity() * cap, true);
        }
        match m.try_inverse() {
            Some(inv) => (inv * s2, false),
            None => (Matrix2::identity() * cap, true),
        }
    }

    /// Corrects the heading offset from the frame's bearing residuals. A residual `e_j`
    /// (predicted minus measured global bearing to landmark `j`, at range `r_j` in direction
    /// `a_j`) is `d_psi - [sin a_j, -cos a_j] / r_j . d_p` plus the bearing's noise (`d_psi`,
    /// `d_p`: what the heading offset and position lack): heading
    /// and position errors both make it. They are told apart by a Kalman update of
    /// `(d_psi, d_p)` with the heading offset's variance as prior (grown by the odometry's
    /// heading drift since the last frame, `heading_drift_per_45deg`, `heading_drift_per_m`)
    /// and the position's (the RTLS covariance, at least `heading_position_floor`); the
    /// heading moves by `heading_gain` of its part. So residuals that a position error
    /// explains (a landmark passed at arm's length, where 5 cm are 10 degrees; one or two
    /// landmarks in a corridor) leave the heading alone. Taken as heading error at a fixed
    /// gain they turned it by degrees per frame, the rows folded in with it pulled the
    /// position away, and RTLS and KF ran off by metres to kilometres.
    fn correct_heading(&mut self, residuals: &[HeadingResidual]) {
        if residuals.is_empty() || self.cfg.heading_gain == 0.0 {
            return;
        }
        let Some(e) = self.estimate(Method::Rtls) else {
            return;
        };
        let sd = e.covariance[(0, 0)].max(e.covariance[(1, 1)]).sqrt();
        if e.degenerate || sd > self.cfg.heading_update_max_stddev {
            return;
        }
        let pos_var = sd.max(self.cfg.heading_position_floor).powi(2);
        // Information form: the diagonal prior's inverse + sum h h^T / var, and sum h e / var.
        let mut info = Matrix3::from_diagonal(&nalgebra::Vector3::new(
            1.0 / self.yaw_var.max(1e-12),
            1.0 / pos_var,
            1.0 / pos_var,
        ));
        let mut rhs = nalgebra::Vector3::zeros();
        for r in residuals {
            let (s, c) = r.direction.sin_cos();
            let h = nalgebra::Vector3::new(1.0, -s / r.range, c / r.range);
            info += h * h.transpose() / r.variance;
            rhs += h * (r.angle / r.variance);
        }
        let Some(cov) = info.try_inverse() else {
            return;
        };
        let d_psi = (cov * rhs)[0];
        if !d_psi.is_finite() {
            return;
        }
        let g = self.cfg.heading_gain;
        self.yaw = wrap(self.yaw + g * d_psi);
        // The variance after a step of g of the update: between the prior's and the posterior's.
        self.yaw_var = (1.0 - g) * self.yaw_var + g * cov[(0, 0)];
    }
}

/// One landmark's heading residual (rad), its direction and range from the estimated
/// position, and the bearing's variance (rad^2).
struct HeadingResidual {
    angle: f64,
    direction: f64,
    range: f64,
    variance: f64,
}

/// Wraps an angle to (-pi, pi] (`multibot_core::wrap_angle`).
pub use multibot_core::wrap_angle as wrap;
