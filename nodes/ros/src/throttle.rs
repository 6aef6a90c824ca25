//! Rate-limited warnings: a node facing a stream of bad messages says so once in a while,
//! per kind of problem, instead of flooding its log (as rclcpp's `RCLCPP_WARN_THROTTLE`).

use std::collections::HashMap;
use std::time::{Duration, Instant};

/// Warnings by key, at most one per key every `period` (2 s by default).
#[derive(Debug, Clone)]
pub struct Warnings {
    last: HashMap<String, Instant>,
    period: Duration,
}

impl Default for Warnings {
    fn default() -> Self {
        Warnings::new(Duration::from_secs(2))
    }
}

impl Warnings {
    /// At most one warning per key every `period`.
    pub fn new(period: Duration) -> Self {
        Warnings {
            last: HashMap::new(),
            period,
        }
    }

    /// Logs `msg` at warning level unless `key` was warned about within the period.
    pub fn warn(&mut self, key: &str, msg: impl std::fmt::Display) {
        if self.due(key) {
            log::warn!("{msg}");
        }
    }

    /// Whether a warning for `key` is due now (and, if so, marks it given).
    pub fn due(&mut self, key: &str) -> bool {
        let now = Instant::now();
        if self
            .last
            .get(key)
            .is_some_and(|t| now.duration_since(*t) <= self.period)
        {
            return false;
        }
        self.last.insert(key.to_string(), now);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_warning_per_key_per_period() {
        let mut w = Warnings::new(Duration::from_millis(50));
        assert!(w.due("a"));
        assert!(!w.due("a"));
        assert!(w.due("b"));
        std::thread::sleep(Duration::from_millis(60));
        assert!(w.due("a"));
    }
}
