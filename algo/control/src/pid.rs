//! PID baseline: `u = -(kp e + ki I + kd D)` with `D` the first-order low-pass of the
//! supplied error rate (derivative filtering) and conditional-integration anti-windup
//! (the integrator holds while the output saturates and integrating would push it further;
//! `|ki I|` is also clamped to the output limit).

use serde::{Deserialize, Serialize};

use crate::controller::AxisController;
use crate::error::{check_dt, finite, invalid, non_negative, positive, ControlError};

/// PID gains and limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PidConfig {
    /// Proportional gain (output per unit error).
    pub kp: f64,
    /// Integral gain (output per unit error-second).
    pub ki: f64,
    /// Derivative gain (output per unit error rate).
    pub kd: f64,
    /// Time constant of the derivative low-pass (s); 0 disables the filter.
    pub derivative_filter: f64,
    /// Output saturation |u| (output units).
    pub output_limit: f64,
}

impl Default for PidConfig {
    /// Azimuth loop of the default robot, matched to the SFSMNN's linear zone: kd = 0.1 N m
    /// per rad/s and kp = 0.3 N m/rad (the same switching line e_dot + 3 e), ki = 0.1 N m
    /// per rad s to remove the lag in steady turns, derivative filter 0.02 s (one sample at
    /// 50 Hz), output limit 0.1 N m (about the SFSMNN's largest singleton).
    fn default() -> Self {
        PidConfig {
            kp: 0.3,
            ki: 0.1,
            kd: 0.1,
            derivative_filter: 0.02,
            output_limit: 0.1,
        }
    }
}

impl PidConfig {
    /// Velocity loop in the integral form of `loops` (error = distance error, rate =
    /// velocity error): kp = 3 N m/m on the distance error and kd = 1 N m per m/s on the
    /// velocity error make a velocity PI with the SFSMNN's linear-zone gains; ki = 0 (the
    /// loop's integral already removes steady error); filter 0.02 s; limit 0.3 N m.
    pub fn velocity() -> Self {
        PidConfig {
            kp: 3.0,
            ki: 0.0,
            kd: 1.0,
            derivative_filter: 0.02,
            output_limit: 0.3,
        }
    }

    /// Rejects negative, non-finite or all-zero gains and a non-positive limit.
    pub fn validate(&self) -> Result<(), ControlError> {
        non_negative("kp", self.kp)?;
        non_negative("ki", self.ki)?;
        non_negative("kd", self.kd)?;
        non_negative("derivative_filter", self.derivative_filter)?;
        positive("output_limit", self.output_limit)?;
        if self.kp + self.ki + self.kd == 0.0 {
            return Err(invalid("kp", "kp, ki and kd are all zero"));
        }
        Ok(())
    }
}

/// The PID controller.
#[derive(Debug, Clone)]
pub struct Pid {
    cfg: PidConfig,
    integral: f64,
    rate: Option<f64>,
}

impl Pid {
    /// Validates and builds.
    pub fn new(cfg: PidConfig) -> Result<Self, ControlError> {
        cfg.validate()?;
        Ok(Pid {
            cfg,
            integral: 0.0,
            rate: None,
        })
    }

    /// The integrator state (error-seconds).
    pub fn integral(&self) -> f64 {
        self.integral
    }
}

impl AxisController for Pid {
    fn update(&mut self, e: f64, e_dot: f64, dt: f64) -> Result<f64, ControlError> {
        finite("e", e)?;
        finite("e_dot", e_dot)?;
        check_dt(dt)?;
        let c = &self.cfg;
        let rate = match self.rate {
            Some(prev) if c.derivative_filter > 0.0 => {
                prev + dt / (c.derivative_filter + dt) * (e_dot - prev)
            }
            _ => e_dot,
        };
        self.rate = Some(rate);
        let u_pd = -(c.kp * e + c.kd * rate);
        if c.ki > 0.0 {
            let u_try = u_pd - c.ki * self.integral;
            let saturated = u_try.abs() > c.output_limit;
            let pushes_further = (-c.ki * e) * u_try > 0.0;
            if !(saturated && pushes_further) {
                self.integral += e * dt;
            }
            let i_max = c.output_limit / c.ki;
            self.integral = self.integral.clamp(-i_max, i_max);
        }
        let u = u_pd - c.ki * self.integral;
        Ok(u.clamp(-c.output_limit, c.output_limit))
    }

    fn reset(&mut self) {
        self.integral = 0.0;
        self.rate = None;
    }

    fn name(&self) -> &'static str {
        "PID"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proportional_integral_and_filtered_derivative() {
        let cfg = PidConfig {
            kp: 2.0,
            ki: 1.0,
            kd: 0.5,
            derivative_filter: 0.1,
            output_limit: 100.0,
        };
        let mut p = Pid::new(cfg).unwrap();
        // First call: D = e_dot (filter seeded), I = e dt.
        let u = p.update(1.0, 2.0, 0.1).unwrap();
        assert!((u - -(2.0 + 0.1 + 1.0)).abs() < 1e-12, "{u}");
        // Second call: D = 2 + 0.1/0.2 (0 - 2) = 1, I = 0.2.
        let u = p.update(1.0, 0.0, 0.1).unwrap();
        assert!((u - -(2.0 + 0.2 + 0.5)).abs() < 1e-12, "{u}");
    }

    #[test]
    fn anti_windup_holds_the_integrator_while_saturated() {
        let cfg = PidConfig {
            kp: 1.0,
            ki: 1.0,
            kd: 0.0,
            derivative_filter: 0.0,
            output_limit: 0.5,
        };
        let mut p = Pid::new(cfg).unwrap();
        for _ in 0..1000 {
            assert_eq!(p.update(2.0, 0.0, 0.01).unwrap(), -0.5);
        }
        // The proportional term alone saturates, so the integrator never ran.
        assert_eq!(p.integral(), 0.0);
        // Once the error reverses the output leaves saturation at once (no wind-up).
        let u = p.update(-0.2, 0.0, 0.01).unwrap();
        assert!(u > 0.0, "{u}");
        assert!(PidConfig {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            ..PidConfig::default()
        }
        .validate()
        .is_err());
    }
}
