//! Teleoperation through the torque loop: a `(v, w)` command as a [`MotionReference`].

use crate::error::{check_dt, finite, positive, ControlError};
use crate::types::{wrap_angle, MotionReference};

/// Teleoperation through the torque loop: a (v, w) command becomes a reference whose
/// azimuth integrates `w` (`phi_ref += w dt`), kept within `max_azimuth_lead` of the
/// measured azimuth so a blocked robot does not wind the reference up.
#[derive(Debug, Clone, PartialEq)]
pub struct TeleopReference {
    max_azimuth_lead: f64,
    azimuth: Option<f64>,
}

impl TeleopReference {
    /// A teleop reference with the given lead bound (rad, > 0; e.g. 0.5).
    pub fn new(max_azimuth_lead: f64) -> Result<Self, ControlError> {
        positive("max_azimuth_lead", max_azimuth_lead)?;
        Ok(TeleopReference {
            max_azimuth_lead,
            azimuth: None,
        })
    }

    /// The reference for command `(v, w)` (m/s, rad/s) at the measured azimuth, `dt` s
    /// after the previous call. Non-finite values and a bad `dt` are refused.
    pub fn update(
        &mut self,
        v: f64,
        w: f64,
        measured_azimuth: f64,
        dt: f64,
    ) -> Result<MotionReference, ControlError> {
        check_dt(dt)?;
        finite("v", v)?;
        finite("w", w)?;
        finite("measured_azimuth", measured_azimuth)?;
        let prev = self.azimuth.unwrap_or(measured_azimuth);
        let lead = wrap_angle(prev + w * dt - measured_azimuth)
            .clamp(-self.max_azimuth_lead, self.max_azimuth_lead);
        let azimuth = wrap_angle(measured_azimuth + lead);
        self.azimuth = Some(azimuth);
        Ok(MotionReference {
            v,
            azimuth,
            yaw_rate: w,
        })
    }

    /// Forgets the integrated azimuth (the next update starts at the measured one).
    pub fn reset(&mut self) {
        self.azimuth = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn teleop_integrates_the_turn_rate_with_bounded_lead() {
        let mut t = TeleopReference::new(0.5).unwrap();
        let r = t.update(0.2, 1.0, 0.0, 0.1).unwrap();
        assert!((r.azimuth - 0.1).abs() < 1e-12 && r.v == 0.2 && r.yaw_rate == 1.0);
        // The robot does not turn: the lead saturates at 0.5 rad.
        for _ in 0..100 {
            t.update(0.2, 1.0, 0.0, 0.1).unwrap();
        }
        let r = t.update(0.2, 1.0, 0.0, 0.1).unwrap();
        assert!((r.azimuth - 0.5).abs() < 1e-12);
        assert!(t.update(f64::NAN, 0.0, 0.0, 0.1).is_err());
        assert!(TeleopReference::new(0.0).is_err());
    }
}
