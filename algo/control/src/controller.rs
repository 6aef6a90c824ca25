//! The common trait of the axis controllers (SFSMNN, plain SMC, PID) and a serialisable
//! choice among them.
//!
//! Sign convention (the paper's): the error is `e = measured - reference` and the plant
//! input increases the measured quantity, so every controller returns an input that is
//! decreasing in `e` and `e_dot` (the rule table maps `d_s` PB to `u` NB).

use serde::{Deserialize, Serialize};

use crate::error::{prefixed, ControlError};
use crate::pid::{Pid, PidConfig};
use crate::sfsmnn::{Sfsmnn, SfsmnnConfig};
use crate::smc::{Smc, SmcConfig};

/// One loop's controller: from an error and its rate to a plant input.
pub trait AxisController: Send + std::fmt::Debug {
    /// The input for error `e` (= measured - reference), its rate `e_dot` and the time
    /// since the previous call `dt` (s). Errors on non-finite inputs or a bad `dt`.
    fn update(&mut self, e: f64, e_dot: f64, dt: f64) -> Result<f64, ControlError>;
    /// Forgets the internal state (integrators, filters, tuned gains).
    fn reset(&mut self);
    /// Short name for tables and logs.
    fn name(&self) -> &'static str;
    /// The sliding variable of the last update, where the controller has one.
    fn sliding_variable(&self) -> Option<f64> {
        None
    }
    /// The output singletons `[m_NB, m_NS, m_ZE, m_PS, m_PB]`, where the controller tunes
    /// them (SFSMNN).
    fn singletons(&self) -> Option<[f64; 5]> {
        None
    }
}

/// Which controller family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Signed-distance fuzzy sliding mode with NN tuning of the output layer.
    Sfsmnn,
    /// Plain sliding mode, `u = -K sign(s)`.
    Smc,
    /// PID with conditional-integration anti-windup and a filtered derivative.
    Pid,
}

impl ControllerKind {
    /// All kinds, in table order.
    pub const ALL: [ControllerKind; 3] = [
        ControllerKind::Sfsmnn,
        ControllerKind::Smc,
        ControllerKind::Pid,
    ];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Sfsmnn => "SFSMNN",
            ControllerKind::Smc => "SMC",
            ControllerKind::Pid => "PID",
        }
    }
}

/// The configuration of one axis controller (serialised with a `kind` tag).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerConfig {
    /// SFSMNN.
    Sfsmnn(SfsmnnConfig),
    /// Plain SMC.
    Smc(SmcConfig),
    /// PID.
    Pid(PidConfig),
}

impl Default for ControllerConfig {
    /// SFSMNN with the azimuth-loop defaults (the paper's controller).
    fn default() -> Self {
        ControllerConfig::Sfsmnn(SfsmnnConfig::default())
    }
}

impl ControllerConfig {
    /// The family of this configuration.
    pub fn kind(&self) -> ControllerKind {
        match self {
            ControllerConfig::Sfsmnn(_) => ControllerKind::Sfsmnn,
            ControllerConfig::Smc(_) => ControllerKind::Smc,
            ControllerConfig::Pid(_) => ControllerKind::Pid,
        }
    }

    /// Rejects impossible values, naming the parameter (prefixed by the kind).
    pub fn validate(&self) -> Result<(), ControlError> {
        match self {
            ControllerConfig::Sfsmnn(c) => c.validate().map_err(|e| prefixed("sfsmnn", e)),
            ControllerConfig::Smc(c) => c.validate().map_err(|e| prefixed("smc", e)),
            ControllerConfig::Pid(c) => c.validate().map_err(|e| prefixed("pid", e)),
        }
    }

    /// The switching-line slope `c` this controller uses, or for PID the one its gains
    /// imply (`kp / kd`), used to compare chattering on a common sliding variable.
    pub fn slope(&self) -> f64 {
        match self {
            ControllerConfig::Sfsmnn(c) => c.slope,
            ControllerConfig::Smc(c) => c.slope,
            ControllerConfig::Pid(c) => {
                if c.kd > 0.0 {
                    c.kp / c.kd
                } else {
                    0.0
                }
            }
        }
    }

    /// Builds the controller (validating first).
    pub fn build(&self) -> Result<Box<dyn AxisController>, ControlError> {
        self.validate()?;
        Ok(match self {
            ControllerConfig::Sfsmnn(c) => Box::new(Sfsmnn::new(c.clone())?),
            ControllerConfig::Smc(c) => Box::new(Smc::new(c.clone())?),
            ControllerConfig::Pid(c) => Box::new(Pid::new(c.clone())?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_builds_and_pushes_against_the_error() {
        for cfg in [
            ControllerConfig::Sfsmnn(SfsmnnConfig::default()),
            ControllerConfig::Smc(SmcConfig::default()),
            ControllerConfig::Pid(PidConfig::default()),
        ] {
            let mut c = cfg.build().unwrap();
            let u = c.update(0.2, 0.1, 0.02).unwrap();
            assert!(u < 0.0, "{}: {u}", c.name());
            c.reset();
            let u = c.update(-0.2, -0.1, 0.02).unwrap();
            assert!(u > 0.0, "{}: {u}", c.name());
            assert!(c.update(f64::NAN, 0.0, 0.02).is_err());
            assert!(c.update(0.0, 0.0, 0.0).is_err());
            assert!(cfg.slope() > 0.0);
        }
    }

    #[test]
    fn configs_round_trip_through_json_with_a_kind_tag() {
        let cfg = ControllerConfig::Pid(PidConfig::default());
        let text = serde_json::to_string(&cfg).unwrap();
        assert!(text.contains("\"kind\":\"pid\""), "{text}");
        let back: ControllerConfig = serde_json::from_str(&text).unwrap();
        assert_eq!(back, cfg);
        // Defaults fill missing fields; unknown fields are refused.
        let partial: ControllerConfig =
            serde_json::from_str(r#"{"kind":"smc","gain":0.2}"#).unwrap();
        match partial {
            ControllerConfig::Smc(s) => {
                assert_eq!(s.gain, 0.2);
                assert_eq!(s.slope, SmcConfig::default().slope);
            }
            other => panic!("{other:?}"),
        }
        assert!(serde_json::from_str::<ControllerConfig>(r#"{"kind":"smc","gian":0.2}"#).is_err());
        let bad = ControllerConfig::Smc(SmcConfig {
            gain: -1.0,
            ..SmcConfig::default()
        });
        match bad.validate() {
            Err(ControlError::InvalidParameter { name, .. }) => assert_eq!(name, "smc.gain"),
            other => panic!("{other:?}"),
        }
    }
}
