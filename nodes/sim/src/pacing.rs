//! Pacing (`max_lag`): the real-time factor is a ceiling, not a promise. Each robot's
//! navigation layer stamps its `nav/status` with the odometry time it acted on; when that
//! stamp falls more than `max_lag` s of simulated time behind the simulator, the simulator
//! holds its next step until the robot catches up, so a machine too slow for the requested
//! factor slows the simulation down instead of letting the robots drive on commands
//! computed from where they were a second ago.
//!
//! A robot whose status stops advancing (its controller died, stopped or lost its pose) is
//! waited for at most `max_hold` of wall-clock time, then ignored until its status moves
//! again: pacing can slow the simulation, never stop it.

use std::time::{Duration, Instant};

/// What the simulator does with its next step.
#[derive(Debug, Clone, PartialEq)]
pub enum Pace {
    /// Step now.
    Go,
    /// Step now, after a hold: restart the real-time schedule from here (no catch-up burst).
    Resumed,
    /// Hold: some robot is more than `max_lag` behind.
    Wait,
    /// Held `max_hold` for these robots (index, seconds behind): they are ignored until
    /// their status advances; step now and restart the schedule.
    GaveUp(Vec<(usize, f64)>),
}

/// The pacing state of one simulator (see the module docs).
#[derive(Debug, Clone)]
pub struct Pacer {
    max_lag: f64,
    max_hold: Duration,
    /// Latest status stamp of each robot (s of sim time); None before its first.
    latest: Vec<Option<f64>>,
    /// The stamp at which a robot was given up on (ignored while it stays there).
    ignored: Vec<Option<f64>>,
    hold_start: Option<Instant>,
    /// Wall-clock time spent holding, in all.
    pub held: Duration,
    /// Number of holds.
    pub holds: u64,
    /// The most any robot was behind when a hold began (s of sim time).
    pub worst_lag: f64,
}

impl Pacer {
    pub fn new(robots: usize, max_lag: f64, max_hold: Duration) -> Pacer {
        Pacer {
            max_lag,
            max_hold,
            latest: vec![None; robots],
            ignored: vec![None; robots],
            hold_start: None,
            held: Duration::ZERO,
            holds: 0,
            worst_lag: 0.0,
        }
    }

    /// A status of robot `i` stamped `stamp` (s). Non-finite stamps are dropped; an older
    /// stamp than the latest is kept only after a reset (`reset`) cleared it.
    pub fn report(&mut self, i: usize, stamp: f64) {
        let Some(slot) = self.latest.get_mut(i) else {
            return;
        };
        if !stamp.is_finite() {
            return;
        }
        if slot.is_none_or(|s| stamp > s) {
            *slot = Some(stamp);
        }
    }

    /// Forgets every status (the simulator reset its time).
    pub fn reset(&mut self) {
        self.latest.iter_mut().for_each(|s| *s = None);
        self.ignored.iter_mut().for_each(|s| *s = None);
        self.hold_start = None;
    }

    /// The decision for the step at simulated time `now`, wall-clock time `wall`.
    pub fn decide(&mut self, now: f64, wall: Instant) -> Pace {
        let behind: Vec<(usize, f64)> = self
            .latest
            .iter()
            .zip(&self.ignored)
            .enumerate()
            .filter_map(|(i, (s, ign))| {
                let s = (*s)?;
                (now - s > self.max_lag && *ign != Some(s)).then_some((i, now - s))
            })
            .collect();
        if behind.is_empty() {
            return match self.hold_start.take() {
                Some(start) => {
                    self.held += wall.saturating_duration_since(start);
                    Pace::Resumed
                }
                None => Pace::Go,
            };
        }
        let start = match self.hold_start {
            Some(s) => s,
            None => {
                self.holds += 1;
                let worst = behind.iter().map(|b| b.1).fold(0.0, f64::max);
                self.worst_lag = self.worst_lag.max(worst);
                self.hold_start = Some(wall);
                wall
            }
        };
        if wall.saturating_duration_since(start) < self.max_hold {
            return Pace::Wait;
        }
        self.held += wall.saturating_duration_since(start);
        self.hold_start = None;
        for &(i, _) in &behind {
            self.ignored[i] = self.latest[i];
        }
        Pace::GaveUp(behind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn steps_freely_until_a_robot_reports_and_while_it_keeps_up() {
        let t0 = Instant::now();
        let mut p = Pacer::new(2, 0.25, ms(500));
        assert_eq!(
            p.decide(10.0, t0),
            Pace::Go,
            "no status yet: nothing to wait for"
        );
        p.report(0, 9.8);
        assert_eq!(p.decide(10.0, t0), Pace::Go, "0.2 s behind is within 0.25");
        assert_eq!(p.holds, 0);
    }

    #[test]
    fn holds_a_lagging_robot_then_resumes_when_it_catches_up() {
        let t0 = Instant::now();
        let mut p = Pacer::new(2, 0.25, ms(500));
        p.report(0, 10.0);
        p.report(1, 9.5);
        assert_eq!(p.decide(10.0, t0), Pace::Wait, "robot 1 is 0.5 s behind");
        assert_eq!(p.decide(10.0, t0 + ms(100)), Pace::Wait);
        p.report(1, 9.9);
        assert_eq!(p.decide(10.0, t0 + ms(150)), Pace::Resumed);
        assert_eq!(p.holds, 1);
        assert_eq!(p.held, ms(150));
        assert!((p.worst_lag - 0.5).abs() < 1e-12);
        assert_eq!(p.decide(10.01, t0 + ms(160)), Pace::Go);
    }

    #[test]
    fn gives_up_on_a_silent_robot_after_max_hold_until_it_reports_again() {
        let t0 = Instant::now();
        let mut p = Pacer::new(2, 0.25, ms(500));
        p.report(0, 10.0);
        p.report(1, 9.0);
        assert_eq!(p.decide(10.0, t0), Pace::Wait);
        match p.decide(10.0, t0 + ms(500)) {
            Pace::GaveUp(v) => assert_eq!(v, vec![(1, 1.0)]),
            other => panic!("{other:?}"),
        }
        // Ignored while it stays silent, however far behind.
        p.report(0, 20.0);
        assert_eq!(p.decide(20.0, t0 + ms(600)), Pace::Go);
        // It reports again (still behind): waited for again.
        p.report(1, 19.0);
        assert_eq!(p.decide(20.0, t0 + ms(700)), Pace::Wait);
        assert_eq!(p.holds, 2);
    }

    #[test]
    fn older_stamps_and_nan_are_ignored_until_a_reset() {
        let t0 = Instant::now();
        let mut p = Pacer::new(1, 0.25, ms(500));
        p.report(0, 10.0);
        p.report(0, 5.0);
        p.report(0, f64::NAN);
        assert_eq!(p.decide(10.1, t0), Pace::Go, "the latest stays 10.0");
        p.report(7, 0.0); // no such robot: ignored
        p.reset();
        assert_eq!(
            p.decide(0.0, t0),
            Pace::Go,
            "after a reset nothing is known"
        );
        p.report(0, 0.0);
        assert_eq!(p.decide(0.5, t0), Pace::Wait);
    }
}
