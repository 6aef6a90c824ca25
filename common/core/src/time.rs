//! Time-ordered buffers. Both take every time as an argument (message stamps in seconds, and
//! for [`Sequencer`] the receive instant), so they are deterministic and testable.

use std::collections::{BTreeMap, VecDeque};
use std::time::{Duration, Instant};

/// Stamped values, oldest first, covering at most `horizon` seconds. A stamp older than the
/// newest restarts the history (the clock went back: a simulator reset or a replayed bag).
#[derive(Debug, Clone)]
pub struct History<T> {
    items: VecDeque<(f64, T)>,
    horizon: f64,
}

/// Where a time falls in a [`History`]: the two neighbouring entries and the fraction of
/// the way from the first to the second (0 at the first's stamp, 1 at the second's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket<'a, T> {
    /// The entry at or before the time.
    pub before: &'a (f64, T),
    /// The entry at or after the time.
    pub after: &'a (f64, T),
    /// The interpolation fraction, in [0, 1].
    pub fraction: f64,
}

impl<T> History<T> {
    /// An empty history keeping `horizon` seconds.
    pub fn new(horizon: f64) -> History<T> {
        History {
            items: VecDeque::new(),
            horizon,
        }
    }

    /// Appends `value` stamped `t`; returns true when `t` was older than the newest stamp
    /// and the history restarted with this entry alone. Entries more than `horizon` older
    /// than `t` are dropped.
    pub fn push(&mut self, t: f64, value: T) -> bool {
        let restarted = self.items.back().is_some_and(|&(last, _)| t < last);
        if restarted {
            self.items.clear();
        }
        self.items.push_back((t, value));
        while self
            .items
            .front()
            .is_some_and(|&(t0, _)| t - t0 > self.horizon)
        {
            self.items.pop_front();
        }
        restarted
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.items.clear();
    }
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.items.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
    /// The oldest entry.
    pub fn first(&self) -> Option<&(f64, T)> {
        self.items.front()
    }
    /// The newest entry.
    pub fn latest(&self) -> Option<&(f64, T)> {
        self.items.back()
    }
    /// Entry `k`, oldest first.
    pub fn get(&self, k: usize) -> Option<&(f64, T)> {
        self.items.get(k)
    }
    /// The entries, oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &(f64, T)> {
        self.items.iter()
    }

    /// The entries around `t`: `None` when empty or when `t` lies more than `slack` seconds
    /// outside the history; before the first stamp both sides are the first entry (fraction
    /// 0), after the last both are the last (fraction 1).
    pub fn bracket(&self, t: f64, slack: f64) -> Option<Bracket<'_, T>> {
        let first = self.items.front()?;
        let last = self.items.back()?;
        if t < first.0 - slack || t > last.0 + slack {
            return None;
        }
        if t <= first.0 {
            return Some(Bracket {
                before: first,
                after: first,
                fraction: 0.0,
            });
        }
        if t >= last.0 {
            return Some(Bracket {
                before: last,
                after: last,
                fraction: 1.0,
            });
        }
        // First index with stamp >= t (k >= 1 here).
        let k = self.items.partition_point(|&(s, _)| s < t);
        let (before, after) = (&self.items[k - 1], &self.items[k]);
        let fraction = if after.0 > before.0 {
            (t - before.0) / (after.0 - before.0)
        } else {
            1.0
        };
        Some(Bracket {
            before,
            after,
            fraction,
        })
    }
}

/// A time sequencer (as ROS `message_filters::TimeSequencer`): messages of several topics
/// arrive in any order; this releases them in stamp order once they are `delay` seconds
/// older than the newest stamp seen, so an observation is never applied after odometry
/// newer than it. A message older than what was already released is released at once
/// (late: the consumer decides). [`Sequencer::expire`] releases what waited longer than a
/// bound when traffic stops. Stamps are compared in whole nanoseconds, as ROS stamps are.
#[derive(Debug)]
pub struct Sequencer<T> {
    delay: f64,
    newest: f64,
    released: f64,
    queue: BTreeMap<(i64, u64), (Instant, T)>,
    counter: u64,
}

impl<T> Sequencer<T> {
    /// Releases messages `delay` seconds (message time) behind the newest stamp.
    pub fn new(delay: f64) -> Self {
        Sequencer {
            delay,
            newest: f64::NEG_INFINITY,
            released: f64::NEG_INFINITY,
            queue: BTreeMap::new(),
            counter: 0,
        }
    }

    /// Messages waiting.
    pub fn pending(&self) -> usize {
        self.queue.len()
    }

    /// Adds a message stamped `t` (s) that arrived at `now`; returns what is due, oldest
    /// first. Time going back by more than a second (a simulator reset) flushes the queue
    /// and starts over.
    pub fn push(&mut self, t: f64, item: T, now: Instant) -> Vec<T> {
        let mut out = Vec::new();
        if t < self.newest - 1.0 {
            out.extend(
                std::mem::take(&mut self.queue)
                    .into_values()
                    .map(|(_, v)| v),
            );
            self.newest = t;
            self.released = f64::NEG_INFINITY;
        }
        if t <= self.released {
            out.push(item);
            return out;
        }
        self.counter += 1;
        self.queue
            .insert(((t * 1e9).round() as i64, self.counter), (now, item));
        self.newest = self.newest.max(t);
        let cut = ((self.newest - self.delay) * 1e9).round() as i64;
        while let Some(entry) = self.queue.first_entry() {
            if entry.key().0 > cut {
                break;
            }
            self.released = self.released.max(entry.key().0 as f64 * 1e-9);
            out.push(entry.remove().1);
        }
        out
    }

    /// Releases, in stamp order, everything up to the newest-stamped message that has
    /// waited longer than `max_wait` at `now`.
    pub fn expire(&mut self, now: Instant, max_wait: Duration) -> Vec<T> {
        let Some(last) = self
            .queue
            .iter()
            .filter(|(_, (at, _))| now.saturating_duration_since(*at) > max_wait)
            .map(|(k, _)| *k)
            .next_back()
        else {
            return Vec::new();
        };
        let mut out = Vec::new();
        while let Some(entry) = self.queue.first_entry() {
            if *entry.key() > last {
                break;
            }
            self.released = self.released.max(entry.key().0 as f64 * 1e-9);
            out.push(entry.remove().1);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_keeps_its_horizon_brackets_and_restarts_when_time_goes_back() {
        let mut h = History::new(2.0);
        for k in 0..50 {
            assert!(!h.push(k as f64 * 0.1, k));
        }
        assert_eq!(h.first().unwrap().1, 29);
        assert_eq!(h.latest().unwrap().1, 49);
        let b = h.bracket(3.05, 0.0).unwrap();
        assert_eq!((b.before.1, b.after.1), (30, 31));
        assert!((b.fraction - 0.5).abs() < 1e-9);
        assert!(h.bracket(2.0, 0.0).is_none() && h.bracket(2.85, 0.1).is_some());
        assert_eq!(h.bracket(5.0, 0.5).unwrap().fraction, 1.0);
        assert!(h.push(1.0, 99));
        assert_eq!(h.len(), 1);
        assert_eq!(h.bracket(1.0, 0.0).unwrap().before.1, 99);
    }

    #[test]
    fn sequencer_releases_in_stamp_order_after_the_delay_and_expires_by_the_given_time() {
        let t0 = Instant::now();
        let mut s = Sequencer::new(0.2);
        assert!(s.push(1.0, "a", t0).is_empty());
        assert!(s.push(0.9, "b", t0).is_empty());
        assert_eq!(s.push(1.15, "c", t0), vec!["b"]);
        assert_eq!(s.push(1.2, "d", t0), vec!["a"]);
        // Late: older than what was released, out at once.
        assert_eq!(s.push(0.95, "late", t0), vec!["late"]);
        assert!(s
            .expire(t0 + Duration::from_millis(50), Duration::from_millis(100))
            .is_empty());
        assert_eq!(
            s.expire(t0 + Duration::from_millis(150), Duration::from_millis(100)),
            vec!["c", "d"]
        );
        assert_eq!(s.pending(), 0);
        // A reset (time back by more than a second) flushes and starts over.
        assert!(s.push(5.0, "e", t0).is_empty());
        assert_eq!(s.push(0.1, "f", t0), vec!["e"]);
        assert_eq!(s.pending(), 1);
    }
}
