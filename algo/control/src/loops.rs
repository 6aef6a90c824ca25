//! The velocity and azimuth loops of the paper and the wheel-torque mixing:
//! `u_r = u_v + u_phi`, `u_l = u_v - u_phi`.
//!
//! * Azimuth: error `e_phi = wrap(phi - phi_ref)`, rate `e_phi_dot = w - w_ref` (measured
//!   yaw rate minus the reference's yaw rate), so `s_phi = e_phi_dot + c e_phi`.
//! * Velocity: the speed responds to torque with relative degree one, so the paper's
//!   `s = e_v_dot + c e_v` contains `u` algebraically and a static map of it leaves a
//!   steady error wherever friction needs a holding torque. The default
//!   [`VelocitySurface::Integral`] therefore gives the controller the distance error
//!   `e = integral of e_v` and its rate `e_dot = e_v`, i.e. the integral switching line
//!   `s_v = e_v + c integral(e_v)`; [`VelocitySurface::Rate`] keeps the paper's literal
//!   inputs (`e_v`, filtered `d e_v / dt`).
//! * Saturation: the azimuth input is clamped to the effort limit first and the velocity
//!   input to what is left, so both wheels stay within the limit and steering has
//!   priority. The velocity integral holds while the velocity input is clipped and would
//!   grow (anti-windup) and is clamped to `integral_limit`.
//!
//! The loops are model-free: they see only the references, the measured speed, yaw rate
//! and azimuth, and the caller's time step.

use serde::{Deserialize, Serialize};

use crate::controller::{AxisController, ControllerConfig, ControllerKind};
use crate::error::{check_dt, invalid, non_negative, positive, prefixed, ControlError};
use crate::pid::PidConfig;
use crate::sfsmnn::SfsmnnConfig;
use crate::smc::SmcConfig;
use crate::types::{wrap_angle, Feedback, MotionReference, WheelEffort};

/// How the velocity error is presented to the velocity controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocitySurface {
    /// Error = integral of the velocity error, rate = velocity error (no steady error).
    #[default]
    Integral,
    /// The paper's literal inputs: error = velocity error, rate = its filtered derivative.
    Rate,
}

/// Configuration of the two loops and the mixing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WheelLoopConfig {
    /// Velocity-loop controller.
    pub velocity: ControllerConfig,
    /// Azimuth-loop controller.
    pub azimuth: ControllerConfig,
    /// Inputs of the velocity controller.
    pub velocity_surface: VelocitySurface,
    /// Wheel effort limit |u_r|, |u_l| (N m).
    pub effort_limit: f64,
    /// Bound of the velocity-error integral (m).
    pub integral_limit: f64,
    /// Rate limit on the reference speed (m/s^2); 0 disables it.
    pub max_reference_accel: f64,
    /// Low-pass time constant of `d e_v / dt` in [`VelocitySurface::Rate`] (s).
    pub rate_filter: f64,
}

impl Default for WheelLoopConfig {
    /// SFSMNN on both loops ([`WheelLoopConfig::for_kind`]).
    fn default() -> Self {
        WheelLoopConfig::for_kind(ControllerKind::Sfsmnn)
    }
}

impl WheelLoopConfig {
    /// The presets of one family for both loops, with: integral velocity surface; effort
    /// limit 0.5 N m (the simulator's default `max_effort`); integral limit 0.5 m (about
    /// one second of full-speed error); reference acceleration 1 m/s^2 (reaches 0.4 m/s in
    /// 0.4 s, below what 0.25 N m gives the default robot, so ramps do not saturate);
    /// rate filter 0.02 s (one sample at 50 Hz).
    pub fn for_kind(kind: ControllerKind) -> Self {
        let (velocity, azimuth) = match kind {
            ControllerKind::Sfsmnn => (
                ControllerConfig::Sfsmnn(SfsmnnConfig::velocity()),
                ControllerConfig::Sfsmnn(SfsmnnConfig::default()),
            ),
            ControllerKind::Smc => (
                ControllerConfig::Smc(SmcConfig::velocity()),
                ControllerConfig::Smc(SmcConfig::default()),
            ),
            ControllerKind::Pid => (
                ControllerConfig::Pid(PidConfig::velocity()),
                ControllerConfig::Pid(PidConfig::default()),
            ),
        };
        WheelLoopConfig {
            velocity,
            azimuth,
            velocity_surface: VelocitySurface::Integral,
            effort_limit: 0.5,
            integral_limit: 0.5,
            max_reference_accel: 1.0,
            rate_filter: 0.02,
        }
    }

    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<(), ControlError> {
        self.velocity
            .validate()
            .map_err(|e| prefixed("velocity", e))?;
        self.azimuth
            .validate()
            .map_err(|e| prefixed("azimuth", e))?;
        positive("effort_limit", self.effort_limit)?;
        positive("integral_limit", self.integral_limit)?;
        non_negative("max_reference_accel", self.max_reference_accel)?;
        non_negative("rate_filter", self.rate_filter)?;
        if self.velocity_surface == VelocitySurface::Integral
            && matches!(&self.velocity, ControllerConfig::Pid(p) if p.kd == 0.0)
        {
            return Err(invalid(
                "velocity.pid.kd",
                "with the integral surface kd is the proportional velocity gain; it must be > 0",
            ));
        }
        Ok(())
    }
}

/// The loop signals of the last update (for logging, metrics and plots).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopSignals {
    /// Rate-limited reference speed actually tracked (m/s).
    pub v_reference: f64,
    /// Velocity error `v - v_ref` (m/s).
    pub velocity_error: f64,
    /// Error given to the velocity controller (m in integral form, m/s in rate form).
    pub velocity_e: f64,
    /// Rate given to the velocity controller.
    pub velocity_e_dot: f64,
    /// Velocity sliding variable `e_dot + c e` (c from the controller's slope).
    pub velocity_s: f64,
    /// Azimuth error `wrap(phi - phi_ref)` (rad).
    pub azimuth_error: f64,
    /// Azimuth error rate `w - w_ref` (rad/s).
    pub azimuth_error_rate: f64,
    /// Azimuth sliding variable.
    pub azimuth_s: f64,
    /// Velocity input before mixing (N m).
    pub u_v: f64,
    /// Azimuth input before mixing (N m).
    pub u_phi: f64,
    /// Whether the mixing clipped either input.
    pub saturated: bool,
}

/// The velocity and azimuth loops with their controllers.
#[derive(Debug)]
pub struct WheelTorqueLoop {
    cfg: WheelLoopConfig,
    velocity: Box<dyn AxisController>,
    azimuth: Box<dyn AxisController>,
    slope_v: f64,
    slope_phi: f64,
    v_ref: Option<f64>,
    integral: f64,
    prev_error: Option<f64>,
    error_rate: f64,
    velocity_clipped: bool,
    signals: LoopSignals,
}

impl WheelTorqueLoop {
    /// Validates the configuration and builds both controllers.
    pub fn new(cfg: WheelLoopConfig) -> Result<Self, ControlError> {
        cfg.validate()?;
        let velocity = cfg.velocity.build().map_err(|e| prefixed("velocity", e))?;
        let azimuth = cfg.azimuth.build().map_err(|e| prefixed("azimuth", e))?;
        Ok(WheelTorqueLoop {
            slope_v: cfg.velocity.slope(),
            slope_phi: cfg.azimuth.slope(),
            cfg,
            velocity,
            azimuth,
            v_ref: None,
            integral: 0.0,
            prev_error: None,
            error_rate: 0.0,
            velocity_clipped: false,
            signals: LoopSignals::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &WheelLoopConfig {
        &self.cfg
    }

    /// Signals of the last update.
    pub fn signals(&self) -> &LoopSignals {
        &self.signals
    }

    /// The velocity controller (e.g. to log tuned SFSMNN singletons).
    pub fn velocity_controller(&self) -> &dyn AxisController {
        self.velocity.as_ref()
    }

    /// The azimuth controller.
    pub fn azimuth_controller(&self) -> &dyn AxisController {
        self.azimuth.as_ref()
    }

    /// Forgets all state (controllers, integral, reference ramp).
    pub fn reset(&mut self) {
        self.velocity.reset();
        self.azimuth.reset();
        self.v_ref = None;
        self.integral = 0.0;
        self.prev_error = None;
        self.error_rate = 0.0;
        self.velocity_clipped = false;
        self.signals = LoopSignals::default();
    }

    /// Wheel torques for `reference` given the measured `feedback`, `dt` seconds after the
    /// previous call. Non-finite inputs or a bad `dt` are refused (state unchanged).
    pub fn update(
        &mut self,
        reference: &MotionReference,
        feedback: &Feedback,
        dt: f64,
    ) -> Result<WheelEffort, ControlError> {
        check_dt(dt)?;
        reference.check()?;
        feedback.check()?;
        let cfg = &self.cfg;
        // Reference speed ramp, starting from the measured speed.
        let mut v_ref = self.v_ref.unwrap_or(feedback.v);
        if cfg.max_reference_accel > 0.0 {
            let step = cfg.max_reference_accel * dt;
            v_ref += (reference.v - v_ref).clamp(-step, step);
        } else {
            v_ref = reference.v;
        }
        let e_v = feedback.v - v_ref;
        let (err_v, rate_v, integral, prev_error, error_rate) = match cfg.velocity_surface {
            VelocitySurface::Integral => {
                let mut integral = self.integral;
                if !(self.velocity_clipped && e_v * integral > 0.0) {
                    integral += e_v * dt;
                }
                integral = integral.clamp(-cfg.integral_limit, cfg.integral_limit);
                (integral, e_v, integral, None, 0.0)
            }
            VelocitySurface::Rate => {
                let raw = self.prev_error.map_or(0.0, |p| (e_v - p) / dt);
                let a = if cfg.rate_filter > 0.0 {
                    dt / (cfg.rate_filter + dt)
                } else {
                    1.0
                };
                let rate = self.error_rate + a * (raw - self.error_rate);
                (e_v, rate, 0.0, Some(e_v), rate)
            }
        };
        let e_phi = wrap_angle(feedback.azimuth - reference.azimuth);
        let e_phi_dot = feedback.yaw_rate - reference.yaw_rate;
        let u_v = self.velocity.update(err_v, rate_v, dt)?;
        let u_phi = self.azimuth.update(e_phi, e_phi_dot, dt)?;
        // Mixing with steering priority.
        let limit = cfg.effort_limit;
        let u_phi_c = u_phi.clamp(-limit, limit);
        let room = limit - u_phi_c.abs();
        let u_v_c = u_v.clamp(-room, room);
        self.v_ref = Some(v_ref);
        self.integral = integral;
        self.prev_error = prev_error;
        self.error_rate = error_rate;
        self.velocity_clipped = u_v_c != u_v;
        self.signals = LoopSignals {
            v_reference: v_ref,
            velocity_error: e_v,
            velocity_e: err_v,
            velocity_e_dot: rate_v,
            velocity_s: rate_v + self.slope_v * err_v,
            azimuth_error: e_phi,
            azimuth_error_rate: e_phi_dot,
            azimuth_s: e_phi_dot + self.slope_phi * e_phi,
            u_v,
            u_phi,
            saturated: u_v_c != u_v || u_phi_c != u_phi,
        };
        Ok(WheelEffort {
            right: u_v_c + u_phi_c,
            left: u_v_c - u_phi_c,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fb(v: f64, yaw_rate: f64, azimuth: f64) -> Feedback {
        Feedback {
            v,
            yaw_rate,
            azimuth,
        }
    }

    #[test]
    fn mixing_respects_the_limit_with_steering_priority() {
        let mut cfg = WheelLoopConfig::for_kind(ControllerKind::Smc);
        cfg.velocity = ControllerConfig::Smc(SmcConfig {
            slope: 3.0,
            gain: 0.4,
        });
        cfg.azimuth = ControllerConfig::Smc(SmcConfig {
            slope: 3.0,
            gain: 0.3,
        });
        let mut l = WheelTorqueLoop::new(cfg).unwrap();
        let r = MotionReference {
            v: 0.4,
            azimuth: 0.5,
            yaw_rate: 0.0,
        };
        // Too slow and turned right of the reference: u_v = +0.4, u_phi = +0.3.
        let u = l.update(&r, &fb(0.0, 0.0, 0.0), 0.02).unwrap();
        assert!(
            (u.right - 0.5).abs() < 1e-12 && (u.left + 0.1).abs() < 1e-12,
            "{u:?}"
        );
        let s = l.signals();
        assert!(s.saturated && s.u_v == 0.4 && s.u_phi == 0.3);
        // The reference speed ramps at 1 m/s^2 from the measured speed.
        assert!((s.v_reference - 0.02).abs() < 1e-12);
    }

    #[test]
    fn azimuth_error_takes_the_short_way_round() {
        let mut l = WheelTorqueLoop::new(WheelLoopConfig::default()).unwrap();
        let r = MotionReference {
            v: 0.0,
            azimuth: 3.0,
            yaw_rate: 0.0,
        };
        // At -3.0 rad the reference is 0.28 rad clockwise: e_phi > 0, turn clockwise.
        let u = l.update(&r, &fb(0.0, 0.0, -3.0), 0.02).unwrap();
        let e = l.signals().azimuth_error;
        assert!(
            (e - (2.0 * std::f64::consts::PI - 6.0)).abs() < 1e-12,
            "{e}"
        );
        assert!(u.right < u.left, "{u:?}");
        assert!((u.right + u.left).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_refused_and_leaves_the_state() {
        let mut l = WheelTorqueLoop::new(WheelLoopConfig::default()).unwrap();
        let r = MotionReference {
            v: 0.3,
            azimuth: 0.0,
            yaw_rate: 0.0,
        };
        l.update(&r, &fb(0.1, 0.0, 0.0), 0.02).unwrap();
        let before = *l.signals();
        assert!(l.update(&r, &fb(f64::NAN, 0.0, 0.0), 0.02).is_err());
        assert!(l
            .update(
                &MotionReference {
                    azimuth: f64::INFINITY,
                    ..r
                },
                &fb(0.1, 0.0, 0.0),
                0.02
            )
            .is_err());
        assert!(l.update(&r, &fb(0.1, 0.0, 0.0), -0.02).is_err());
        assert_eq!(*l.signals(), before);
    }

    #[test]
    fn validation_names_the_parameter() {
        let name = |cfg: WheelLoopConfig| match WheelTorqueLoop::new(cfg) {
            Err(ControlError::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        let cfg = WheelLoopConfig {
            effort_limit: 0.0,
            ..WheelLoopConfig::default()
        };
        assert_eq!(name(cfg), "effort_limit");
        let cfg = WheelLoopConfig {
            velocity: ControllerConfig::Sfsmnn(SfsmnnConfig {
                slope: f64::NAN,
                ..SfsmnnConfig::velocity()
            }),
            ..WheelLoopConfig::default()
        };
        assert_eq!(name(cfg), "velocity.sfsmnn.slope");
        let mut cfg = WheelLoopConfig::for_kind(ControllerKind::Pid);
        cfg.velocity = ControllerConfig::Pid(PidConfig {
            kd: 0.0,
            ..PidConfig::velocity()
        });
        assert_eq!(name(cfg), "velocity.pid.kd");
    }
}
