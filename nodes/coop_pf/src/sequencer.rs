//! A time sequencer (as ROS `message_filters::TimeSequencer`): messages of several topics
//! arrive in any order over DDS; this releases them in stamp order once they are `delay`
//! seconds older than the newest stamp seen, so an observation is never applied after
//! odometry that is newer than it. A message older than what was already released is
//! released at once (late; the filter rejects it if it must). Messages that waited longer
//! than a wall-clock bound are released by [`Sequencer::expire`] (when traffic stops, the
//! last messages must not wait for a newer one forever).

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Stamp-ordered release with a fixed delay (message time).
pub struct Sequencer<T> {
    delay: f64,
    newest: f64,
    released: f64,
    queue: BTreeMap<(i64, u64), (Instant, T)>,
    counter: u64,
}

impl<T> Sequencer<T> {
    pub fn new(delay: f64) -> Self {
        Sequencer {
            delay,
            newest: f64::NEG_INFINITY,
            released: f64::NEG_INFINITY,
            queue: BTreeMap::new(),
            counter: 0,
        }
    }

    /// Adds a message stamped `t` (s); returns what is due, oldest first. Time going back
    /// by more than a second (a simulator reset) flushes the queue and starts over.
    pub fn push(&mut self, t: f64, item: T) -> Vec<T> {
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
        self.queue.insert(
            ((t * 1e9).round() as i64, self.counter),
            (Instant::now(), item),
        );
        self.newest = self.newest.max(t);
        // In whole nanoseconds, as the stamps are.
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
    /// waited longer than `max_wait` (wall clock).
    pub fn expire(&mut self, max_wait: Duration) -> Vec<T> {
        let Some(last) = self
            .queue
            .iter()
            .filter(|(_, (at, _))| at.elapsed() > max_wait)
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
    fn releases_in_stamp_order_after_the_delay() {
        let mut s = Sequencer::new(0.2);
        assert!(s.push(1.0, "odom 1.0").is_empty());
        assert!(s.push(1.1, "odom 1.1").is_empty());
        assert!(s.push(0.95, "obs 0.95").is_empty()); // out of order, not due yet
        assert_eq!(s.push(1.2, "odom 1.2"), vec!["obs 0.95", "odom 1.0"]);
        assert_eq!(s.push(1.4, "odom 1.4"), vec!["odom 1.1", "odom 1.2"]);
        // Older than what was released: at once.
        assert_eq!(s.push(1.0, "late"), vec!["late"]);
        // A reset: everything queued comes out, then it starts over.
        assert_eq!(s.push(0.0, "after reset"), vec!["odom 1.4"]);
        assert_eq!(s.push(0.3, "x"), vec!["after reset"]);
        // Traffic stops: what waited too long comes out.
        assert!(s.expire(Duration::from_secs(60)).is_empty());
        std::thread::sleep(Duration::from_millis(5));
        assert_eq!(s.expire(Duration::from_millis(1)), vec!["x"]);
    }
}
