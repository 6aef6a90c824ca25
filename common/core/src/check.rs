//! Parameter checks, one argument order for all: the parameter's name, then its value. Each
//! returns [`Invalid`]; every crate's error type converts from it (its "invalid parameter"
//! case), so `check::positive("resolution", r)?` works in any crate.

use std::fmt;

/// A parameter that fails its rule: which one, and why (the rule and the value seen).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Invalid {
    /// The parameter's name (dotted for nested configs, e.g. `dwa.max_speed`).
    pub name: String,
    /// The rule it breaks and the value, e.g. "must be finite and > 0, got -1".
    pub reason: String,
}

impl Invalid {
    /// An error for `name` with this reason.
    pub fn new(name: impl Into<String>, reason: impl Into<String>) -> Invalid {
        Invalid {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// The same error with the name under `prefix` (`prefix.name`), for nested configs.
    pub fn prefixed(self, prefix: &str) -> Invalid {
        Invalid {
            name: format!("{prefix}.{}", self.name),
            reason: self.reason,
        }
    }
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter '{}': {}", self.name, self.reason)
    }
}

impl std::error::Error for Invalid {}

/// `Ok` when `ok`, else `name` with the reason `reason()` gives (built only on failure).
pub fn require(ok: bool, name: &str, reason: impl FnOnce() -> String) -> Result<(), Invalid> {
    if ok {
        Ok(())
    } else {
        Err(Invalid::new(name, reason()))
    }
}

/// `Ok` when `v` is finite.
pub fn finite(name: &str, v: f64) -> Result<(), Invalid> {
    require(v.is_finite(), name, || format!("must be finite, got {v}"))
}

/// `Ok` when `v` is finite and > 0.
pub fn positive(name: &str, v: f64) -> Result<(), Invalid> {
    require(v.is_finite() && v > 0.0, name, || {
        format!("must be finite and > 0, got {v}")
    })
}

/// `Ok` when `v` is finite and >= 0.
pub fn non_negative(name: &str, v: f64) -> Result<(), Invalid> {
    require(v.is_finite() && v >= 0.0, name, || {
        format!("must be finite and >= 0, got {v}")
    })
}

/// `Ok` when `v` is finite and lies in `[lo, hi]`.
pub fn in_range(name: &str, v: f64, lo: f64, hi: f64) -> Result<(), Invalid> {
    require(v.is_finite() && (lo..=hi).contains(&v), name, || {
        format!("must lie in [{lo}, {hi}], got {v}")
    })
}

/// `Ok` when `v` is a probability, in `[0, 1]`.
pub fn probability(name: &str, v: f64) -> Result<(), Invalid> {
    in_range(name, v, 0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_check_names_the_parameter_and_the_value() {
        assert!(positive("r", 0.05).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = positive("r", bad).unwrap_err();
            assert_eq!(e.name, "r");
            assert!(e.reason.contains(&format!("{bad}")), "{e}");
        }
        assert!(non_negative("n", 0.0).is_ok() && non_negative("n", -1e-9).is_err());
        assert!(in_range("p", 1.0, 0.0, 1.0).is_ok() && in_range("p", 1.5, 0.0, 1.0).is_err());
        assert!(probability("p", f64::NAN).is_err() && probability("p", 0.0).is_ok());
        assert!(finite("x", -3.0).is_ok() && finite("x", f64::NEG_INFINITY).is_err());
        let e = in_range("max_speed", 9.0, 0.0, 2.0)
            .unwrap_err()
            .prefixed("dwa");
        assert_eq!(
            e.to_string(),
            "parameter 'dwa.max_speed': must lie in [0, 2], got 9"
        );
    }

    #[test]
    fn the_reason_is_built_only_on_failure() {
        let mut built = false;
        assert!(require(true, "x", || {
            built = true;
            String::new()
        })
        .is_ok());
        assert!(!built);
    }
}
