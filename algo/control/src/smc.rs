//! Plain sliding-mode control: `u = -K sign(s)`, `s = e_dot + c e` (the baseline whose
//! switching chatters at the sample rate).

use serde::{Deserialize, Serialize};

use crate::controller::AxisController;
use crate::error::{check_dt, finite, positive, ControlError};

/// Plain SMC parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmcConfig {
    /// Switching-line slope c (1/s).
    pub slope: f64,
    /// Switching gain K (output units, N m for the wheel loops).
    pub gain: f64,
}

impl Default for SmcConfig {
    /// Azimuth loop of the default robot: c = 3 /s (heading error settles in ~1 s on the
    /// line) and K = 0.05 N m, about three times the torque that holds a 1 rad/s turn
    /// against viscous friction on the default plant (0.017 N m), so the reaching condition
    /// holds with margin over +-30 % parameter spread.
    fn default() -> Self {
        SmcConfig {
            slope: 3.0,
            gain: 0.05,
        }
    }
}

impl SmcConfig {
    /// Velocity loop (integral surface, see `loops`): c = 3 /s; K = 0.15 N m, well above
    /// the 0.057 N m that holds 0.4 m/s on the default plant.
    pub fn velocity() -> Self {
        SmcConfig {
            slope: 3.0,
            gain: 0.15,
        }
    }

    /// Rejects non-positive or non-finite values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("slope", self.slope)?;
        positive("gain", self.gain)?;
        Ok(())
    }
}

/// The plain SMC.
#[derive(Debug, Clone)]
pub struct Smc {
    cfg: SmcConfig,
    last_s: Option<f64>,
}

impl Smc {
    /// Validates and builds.
    pub fn new(cfg: SmcConfig) -> Result<Self, ControlError> {
        cfg.validate()?;
        Ok(Smc { cfg, last_s: None })
    }
}

impl AxisController for Smc {
    fn update(&mut self, e: f64, e_dot: f64, dt: f64) -> Result<f64, ControlError> {
        finite("e", e)?;
        finite("e_dot", e_dot)?;
        check_dt(dt)?;
        let s = e_dot + self.cfg.slope * e;
        self.last_s = Some(s);
        let sign = if s > 0.0 {
            1.0
        } else if s < 0.0 {
            -1.0
        } else {
            0.0
        };
        Ok(-self.cfg.gain * sign)
    }

    fn reset(&mut self) {
        self.last_s = None;
    }

    fn name(&self) -> &'static str {
        "SMC"
    }

    fn sliding_variable(&self) -> Option<f64> {
        self.last_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_on_the_sign_of_s() {
        let mut c = Smc::new(SmcConfig {
            slope: 2.0,
            gain: 0.3,
        })
        .unwrap();
        assert_eq!(c.update(1.0, -1.0, 0.01).unwrap(), -0.3); // s = 1
        assert_eq!(c.sliding_variable(), Some(1.0));
        assert_eq!(c.update(1.0, -3.0, 0.01).unwrap(), 0.3); // s = -1
        assert_eq!(c.update(1.0, -2.0, 0.01).unwrap(), 0.0); // on the line
        assert!(Smc::new(SmcConfig {
            slope: 0.0,
            gain: 1.0
        })
        .is_err());
    }
}
