//! What a message's stamp means for a node's time line: one bad stamp is dropped, a reset
//! needs evidence.
//!
//! Nodes with state (SLAM's graph and map, the estimators, the explorer) restart it when
//! time goes back, since that is what a simulator reset looks like. One message is no
//! evidence of that: rclpy's default header is stamped 0, a second publisher may run on
//! another clock, a bad peer may stamp an hour ahead. A [`StampGate`] per input stream
//! judges each stamp against the node's clock (`/clock` under `use_sim_time`, else wall
//! time):
//!
//! - a stamp that is not finite, or negative, is dropped;
//! - a stamp more than `ahead` seconds after the clock is dropped (it would drag the
//!   stream's time forward, and every good message after it would then look old);
//! - a stamp more than `back` seconds before the newest accepted one is a **reset** only if
//!   the clock itself went back (by more than a second) since; otherwise it is dropped (an
//!   old or foreign message);
//! - anything else is accepted (small reorderings within `back` included: the libraries
//!   handle those).
//!
//! Without a clock to judge by (a sim clock before its first `/clock`, or a clock a day
//! away from the stamps: a node on wall time fed simulated stamps) stamps are taken as they
//! come and the libraries' own rules apply; [`StampGate::unrelated_clock`] tells the caller,
//! to say once that `use_sim_time` is probably missing.

/// The gate's decision for one stamp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Use the message.
    Accept,
    /// Use it: the time line restarted (the caller's state restarts with it).
    Reset,
    /// Ignore it, for this reason.
    Drop(&'static str),
}

/// Per-stream stamp checks (see the module docs).
#[derive(Debug, Clone)]
pub struct StampGate {
    ahead: f64,
    back: f64,
    newest: Option<f64>,
    clock_max: Option<f64>,
    /// The clock went back since the last accepted stamp: a reset is evidenced.
    clock_went_back: bool,
    unrelated: bool,
    dropped: u64,
}

impl Default for StampGate {
    /// 2 s ahead of the clock at most; 1 s back before a reset is considered.
    fn default() -> Self {
        StampGate::new(2.0, 1.0)
    }
}

impl StampGate {
    /// A gate with the given tolerances (s).
    pub fn new(ahead: f64, back: f64) -> StampGate {
        StampGate {
            ahead,
            back,
            newest: None,
            clock_max: None,
            clock_went_back: false,
            unrelated: false,
            dropped: 0,
        }
    }

    /// The newest accepted stamp.
    pub fn newest(&self) -> Option<f64> {
        self.newest
    }

    /// Messages dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Whether the last stamp was a day or more away from the node's clock (another time
    /// base: the clock cannot judge it).
    pub fn unrelated_clock(&self) -> bool {
        self.unrelated
    }

    /// [`StampGate::check`] with the usual handling: a dropped message is warned about
    /// (throttled, per `what`, with the reason and the count so far), a clock on another
    /// time base likewise; returns whether to use the message.
    pub fn admit(
        &mut self,
        t: f64,
        now: Option<f64>,
        what: &str,
        warnings: &mut crate::Warnings,
    ) -> bool {
        let v = self.check(t, now);
        if self.unrelated {
            warnings.warn(
                &format!("{what} clock"),
                format!(
                    "{what} stamped {t:.3} s, a day or more from this node's clock ({:.3} s): \
                     is use_sim_time set? Stamps cannot be checked",
                    now.unwrap_or(f64::NAN)
                ),
            );
        }
        match v {
            Verdict::Accept | Verdict::Reset => true,
            Verdict::Drop(why) => {
                warnings.warn(
                    &format!("{what} stamp"),
                    format!(
                        "{what} stamped {t:.3} s ignored: {why} ({} dropped so far)",
                        self.dropped
                    ),
                );
                false
            }
        }
    }

    /// The verdict on stamp `t` (s) when the node's clock reads `now` (`None`: no reading
    /// yet, a sim clock before the first `/clock`).
    pub fn check(&mut self, t: f64, now: Option<f64>) -> Verdict {
        let v = self.decide(t, now);
        match v {
            Verdict::Accept => {
                self.newest = Some(self.newest.map_or(t, |n| n.max(t)));
            }
            Verdict::Reset => {
                self.newest = Some(t);
                self.clock_went_back = false;
            }
            Verdict::Drop(_) => self.dropped += 1,
        }
        v
    }

    fn decide(&mut self, t: f64, now: Option<f64>) -> Verdict {
        if !t.is_finite() || t < 0.0 {
            return Verdict::Drop("its stamp is not a finite, non-negative time");
        }
        let now = now.filter(|n| n.is_finite());
        if let Some(now) = now {
            match self.clock_max {
                Some(m) if now < m - CLOCK_BACK => {
                    self.clock_went_back = true;
                    self.clock_max = Some(now);
                }
                Some(m) => self.clock_max = Some(m.max(now)),
                None => self.clock_max = Some(now),
            }
        }
        self.unrelated = now.is_some_and(|n| (n - t).abs() >= UNRELATED);
        let Some(now) = now.filter(|_| !self.unrelated) else {
            // Nothing to judge by: as it comes (the libraries' own rules apply).
            return if self.newest.is_some_and(|n| t < n - self.back) {
                Verdict::Reset
            } else {
                Verdict::Accept
            };
        };
        if t > now + self.ahead {
            return Verdict::Drop("it is stamped ahead of the node's clock");
        }
        match self.newest {
            Some(newest) if t < newest - self.back => {
                if self.clock_went_back {
                    Verdict::Reset
                } else {
                    Verdict::Drop("its stamp went back while the node's clock did not")
                }
            }
            _ => Verdict::Accept,
        }
    }
}

/// Whether a message on `what` in `frame` may be used where `expected` is the frame: an
/// empty frame is taken (as tf does for unset headers), another is refused with a
/// (throttled) warning instead of adopted.
pub fn frame_ok(frame: &str, expected: &str, what: &str, warnings: &mut crate::Warnings) -> bool {
    if frame.is_empty() || frame == expected {
        return true;
    }
    warnings.warn(
        &format!("{what} frame"),
        format!("{what} in frame '{frame:.80}' ignored: expected '{expected}'"),
    );
    false
}

/// The clock going back by more than this (s) is evidence of a reset (whatever the
/// stream's own tolerance: a clock read a step late must not count).
const CLOCK_BACK: f64 = 1.0;

/// A clock reading this far from a stamp (s) is another time base.
const UNRELATED: f64 = 86_400.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_bad_stamp_is_dropped_and_the_stream_goes_on() {
        let mut g = StampGate::default();
        for k in 0..100 {
            let t = 30.0 + 0.02 * k as f64;
            assert_eq!(g.check(t, Some(t)), Verdict::Accept);
        }
        // rclpy's default header, an hour ahead, NaN, negative: dropped.
        assert!(matches!(g.check(0.0, Some(32.0)), Verdict::Drop(_)));
        assert!(matches!(g.check(3632.0, Some(32.0)), Verdict::Drop(_)));
        assert!(matches!(g.check(f64::NAN, Some(32.0)), Verdict::Drop(_)));
        assert!(matches!(g.check(-1.0, Some(32.0)), Verdict::Drop(_)));
        assert_eq!(g.dropped(), 4);
        // The good stream continues untouched.
        assert_eq!(g.check(32.02, Some(32.02)), Verdict::Accept);
        assert_eq!(g.newest(), Some(32.02));
        // A small reordering is accepted (the libraries handle it).
        assert_eq!(g.check(31.9, Some(32.04)), Verdict::Accept);
        assert_eq!(g.newest(), Some(32.02));
        // Many stamps of 0 from a second publisher never make a reset while the clock runs.
        for k in 0..50 {
            let now = 32.1 + 0.02 * k as f64;
            assert!(matches!(g.check(0.0, Some(now)), Verdict::Drop(_)));
            assert_eq!(g.check(now, Some(now)), Verdict::Accept);
        }
    }

    #[test]
    fn a_reset_needs_the_clock_to_go_back_too() {
        let mut g = StampGate::default();
        assert_eq!(g.check(100.0, Some(100.0)), Verdict::Accept);
        // A message of the new run before its /clock reached us: dropped.
        assert!(matches!(g.check(0.1, Some(100.0)), Verdict::Drop(_)));
        // The clock went back: the next stamp of the new time line is the reset, once.
        assert_eq!(g.check(0.2, Some(0.2)), Verdict::Reset);
        assert_eq!(g.check(0.22, Some(0.22)), Verdict::Accept);
        assert_eq!(g.newest(), Some(0.22));
    }

    #[test]
    fn without_a_clock_to_judge_by_stamps_are_taken_as_they_come() {
        // No reading yet: accepted; a step back is the library's reset, as before.
        let mut g = StampGate::default();
        assert_eq!(g.check(50.0, None), Verdict::Accept);
        assert_eq!(g.check(0.0, None), Verdict::Reset);
        assert_eq!(g.check(0.02, None), Verdict::Accept);
        assert!(!g.unrelated_clock());
        // A node on wall time (1.8e9 s) fed simulated stamps: the same, and it is told.
        let wall = Some(1.8e9);
        let mut g = StampGate::default();
        assert_eq!(g.check(30.0, wall), Verdict::Accept);
        assert!(g.unrelated_clock());
        assert_eq!(g.check(3630.0, wall), Verdict::Accept);
        // Non-finite and negative stamps are dropped whatever the clock.
        assert!(matches!(g.check(f64::NAN, wall), Verdict::Drop(_)));
        assert!(matches!(g.check(-5.0, None), Verdict::Drop(_)));
        // An hour ahead of a wall clock that matches the stamps: dropped at once.
        let mut real = StampGate::default();
        assert_eq!(real.check(1.8e9, wall), Verdict::Accept);
        assert!(!real.unrelated_clock());
        assert!(matches!(real.check(1.8e9 + 3600.0, wall), Verdict::Drop(_)));
        assert_eq!(real.check(1.8e9 + 0.02, wall), Verdict::Accept);
    }

    #[test]
    fn a_clock_read_a_step_late_is_no_reset() {
        // A stream that refuses any older stamp (back 0): the clock's own jitter (a
        // reading 0.1 s older than the last) is no evidence of a reset.
        let mut g = StampGate::new(2.0, 0.0);
        assert_eq!(g.check(10.0, Some(10.0)), Verdict::Accept);
        assert!(matches!(g.check(9.95, Some(9.9)), Verdict::Drop(_)));
        assert_eq!(g.check(10.02, Some(10.02)), Verdict::Accept);
    }
}
