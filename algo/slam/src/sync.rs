//! Scans wait for the odometry of their time.
//!
//! [`Slam::add_scan`](crate::Slam::add_scan) places a scan at the odometry interpolated at its
//! stamp, and a scan newer than the newest odometry gets that newest reading instead, which
//! is stale by the difference. Over DDS the two travel on separate topics and a scan often
//! arrives a reading or two (20-40 ms at 50 Hz, more on a loaded machine) before the
//! odometry of its instant: at 0.35 m/s and 1 rad/s that is a centimetre and a degree of
//! error in the scan's prior pose and in the odometry edge of every graph node made from
//! such a scan. [`OdometryGate`] holds such scans until odometry at or past their stamp has
//! come, the same thing `message_filters` and tf's waiting do in ROS.
//!
//! A scan is released when odometry reaches its stamp, or, so that a missing odometry
//! stream never stalls mapping, when more than `max_pending` newer scans wait behind it
//! (it is then used with the newest odometry, as without the gate, and counted as
//! [`Released::stale`]). A step back in time of more than one second (a simulator reset or a
//! bag loop) drops the waiting scans of the old run.

use std::collections::VecDeque;

/// Scans given back by the gate, oldest first.
#[derive(Debug, Clone, PartialEq)]
pub struct Released<T> {
    /// `(stamp, scan)` ready to be added, in stamp order.
    pub ready: Vec<(f64, T)>,
    /// How many of `ready` were released without odometry up to their stamp.
    pub stale: usize,
    /// Waiting scans dropped because time went back (a reset).
    pub dropped: usize,
}

impl<T> Default for Released<T> {
    fn default() -> Self {
        Released {
            ready: Vec::new(),
            stale: 0,
            dropped: 0,
        }
    }
}

/// Holds scans until odometry has reached their stamps (module docs).
#[derive(Debug, Clone)]
pub struct OdometryGate<T> {
    pending: VecDeque<(f64, T)>,
    max_pending: usize,
    /// Newest odometry stamp seen (-inf before the first).
    odometry: f64,
    counts: GateCounts,
}

/// What a gate has done so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GateCounts {
    /// Scans given to the gate.
    pub scans: u64,
    /// Scans that had to wait for odometry.
    pub waited: u64,
    /// Scans released without odometry up to their stamp.
    pub stale: u64,
    /// Scans dropped at a reset.
    pub dropped: u64,
}

/// A step back in time larger than this (s) is a reset, not a late message.
const RESET_STEP_BACK: f64 = 1.0;

impl<T> OdometryGate<T> {
    /// A gate that lets at most `max_pending` scans wait (0: none wait, as without a gate).
    pub fn new(max_pending: usize) -> OdometryGate<T> {
        OdometryGate {
            pending: VecDeque::new(),
            max_pending,
            odometry: f64::NEG_INFINITY,
            counts: GateCounts::default(),
        }
    }

    /// What the gate has done so far.
    pub fn counts(&self) -> GateCounts {
        self.counts
    }

    /// Scans waiting.
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// Newest odometry stamp seen (`-inf` before the first).
    pub fn odometry_time(&self) -> f64 {
        self.odometry
    }

    /// Odometry at time `t` has been added to the SLAM: returns the scans now covered.
    pub fn on_odometry(&mut self, t: f64) -> Released<T> {
        let mut out = Released::default();
        if !t.is_finite() {
            return out;
        }
        if t < self.odometry - RESET_STEP_BACK {
            out.dropped = self.pending.len();
            self.counts.dropped += out.dropped as u64;
            self.pending.clear();
            self.odometry = t;
            return out;
        }
        self.odometry = self.odometry.max(t);
        while self
            .pending
            .front()
            .is_some_and(|(s, _)| *s <= self.odometry)
        {
            out.ready.extend(self.pending.pop_front());
        }
        out
    }

    /// A scan stamped `t`: returns it at once when odometry already covers it (or it is
    /// older than the waiting ones: a reset or a late message, for the SLAM to judge), else
    /// holds it, releasing the oldest waiting scans beyond `max_pending`.
    pub fn on_scan(&mut self, t: f64, scan: T) -> Released<T> {
        let out = self.on_scan_inner(t, scan);
        self.counts.scans += 1;
        self.counts.stale += out.stale as u64;
        self.counts.dropped += out.dropped as u64;
        out
    }

    fn on_scan_inner(&mut self, t: f64, scan: T) -> Released<T> {
        let mut out = Released::default();
        let behind = self.pending.back().is_some_and(|(s, _)| t < *s);
        if t <= self.odometry || !t.is_finite() || behind {
            if behind && t < self.odometry - RESET_STEP_BACK {
                // Time went back on the scans first: the old run's waiting scans go.
                out.dropped = self.pending.len();
                self.pending.clear();
            } else {
                out.stale = self.pending.len();
                out.ready.extend(self.pending.drain(..));
            }
            out.ready.push((t, scan));
            return out;
        }
        self.pending.push_back((t, scan));
        self.counts.waited += 1;
        while self.pending.len() > self.max_pending {
            out.ready.extend(self.pending.pop_front());
            out.stale += 1;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stamps(r: &Released<u32>) -> Vec<u32> {
        r.ready.iter().map(|(_, s)| *s).collect()
    }

    #[test]
    fn scans_wait_for_their_odometry() {
        let mut g = OdometryGate::new(3);
        assert!(g.on_odometry(0.98).ready.is_empty());
        // Scan at 1.0 arrives before the odometry of 1.0: held.
        assert!(g.on_scan(1.0, 10).ready.is_empty());
        assert_eq!(g.pending(), 1);
        // Odometry 1.0 covers it (<=).
        let r = g.on_odometry(1.0);
        assert_eq!((stamps(&r), r.stale), (vec![10], 0));
        // Odometry ahead: a scan is passed through at once.
        g.on_odometry(1.06);
        assert_eq!(stamps(&g.on_scan(1.04, 11)), vec![11]);
        // Two scans wait; odometry 1.15 releases only the first.
        assert!(g.on_scan(1.1, 12).ready.is_empty());
        assert!(g.on_scan(1.2, 13).ready.is_empty());
        assert_eq!(stamps(&g.on_odometry(1.15)), vec![12]);
        assert_eq!(stamps(&g.on_odometry(1.3)), vec![13]);
        assert_eq!(g.odometry_time(), 1.3);
        let c = g.counts();
        assert_eq!((c.scans, c.waited, c.stale, c.dropped), (4, 3, 0, 0));
    }

    #[test]
    fn missing_odometry_never_stalls_the_scans() {
        let mut g = OdometryGate::new(2);
        let mut out = Vec::new();
        let mut stale = 0;
        for i in 0..10 {
            let r = g.on_scan(i as f64 * 0.1, i);
            stale += r.stale;
            out.extend(stamps(&r));
        }
        // All but the last two have been released, in order, as stale.
        assert_eq!(out, (0..8).collect::<Vec<_>>());
        assert_eq!((stale, g.pending()), (8, 2));
        // A gate of 0 lets nothing wait.
        let mut g0 = OdometryGate::new(0);
        let r = g0.on_scan(5.0, 1);
        assert_eq!((stamps(&r), r.stale), (vec![1], 1));
    }

    #[test]
    fn a_reset_drops_the_old_runs_scans() {
        let mut g = OdometryGate::new(5);
        g.on_odometry(50.0);
        g.on_scan(50.1, 1);
        g.on_scan(50.2, 2);
        // The simulator restarts at 0: odometry first.
        let r = g.on_odometry(0.02);
        assert_eq!((r.ready.len(), r.dropped, g.pending()), (0, 2, 0));
        assert!(g.on_scan(0.1, 3).ready.is_empty());
        assert_eq!(stamps(&g.on_odometry(0.1)), vec![3]);
        // Scans first: a scan far behind the waiting ones drops them and goes through.
        g.on_odometry(30.0);
        g.on_scan(30.1, 4);
        let r = g.on_scan(0.5, 5);
        assert_eq!((stamps(&r), r.dropped), (vec![5], 1));
        // A slightly late scan behind a waiting one releases both, in arrival order.
        g.on_odometry(0.6);
        g.on_scan(0.8, 6);
        let r = g.on_scan(0.7, 7);
        assert_eq!((stamps(&r), r.stale, r.dropped), (vec![6, 7], 1, 0));
        // Non-finite stamps pass through for the SLAM to refuse.
        assert_eq!(stamps(&g.on_scan(f64::NAN, 8)), vec![8]);
        assert!(g.on_odometry(f64::INFINITY).ready.is_empty());
    }
}
