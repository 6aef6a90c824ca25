//! The node clock: wall time, or the simulator's `/clock` when `use_sim_time` is true.
//! Algorithms never read it: nodes pass the time in.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use multibot_msgs::builtin_interfaces::Time;
use tokio::sync::watch;

/// Shared handle to the node's notion of "now".
#[derive(Clone)]
pub struct Clock {
    use_sim: Arc<AtomicBool>,
    sim: watch::Receiver<Option<Time>>,
}

/// Feeds `/clock` messages and `use_sim_time` changes into a [`Clock`].
pub struct SimClockFeed {
    tx: watch::Sender<Option<Time>>,
    use_sim: Arc<AtomicBool>,
}

impl SimClockFeed {
    /// Sets the simulated time. Time going backwards (a simulator reset) is accepted.
    pub fn set(&self, t: Time) {
        self.tx.send_replace(Some(t));
    }
    /// Switches between sim time and wall time (`use_sim_time` set at run time).
    pub fn set_use_sim_time(&self, on: bool) {
        if self.use_sim.swap(on, Ordering::SeqCst) != on {
            log::info!(
                "clock: now using {} time",
                if on { "simulation" } else { "wall" }
            );
        }
        // Wake sleepers so they re-evaluate against the other time base.
        self.tx.send_modify(|_| {});
    }
}

fn wall_now() -> Time {
    let d = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    Time::from_nanos(d.as_nanos().min(i64::MAX as u128) as i64)
}

impl Clock {
    /// A clock and the feed that drives it; `use_sim_time` selects the time base.
    pub fn new(use_sim_time: bool) -> (Clock, SimClockFeed) {
        let (tx, rx) = watch::channel(None);
        let use_sim = Arc::new(AtomicBool::new(use_sim_time));
        (
            Clock {
                use_sim: Arc::clone(&use_sim),
                sim: rx,
            },
            SimClockFeed { tx, use_sim },
        )
    }

    /// A wall clock.
    pub fn wall() -> Clock {
        Self::new(false).0
    }

    /// A sim-time clock and the feed that advances it.
    pub fn simulated() -> (Clock, SimClockFeed) {
        Self::new(true)
    }

    /// Whether this clock follows `/clock`.
    pub fn is_simulated(&self) -> bool {
        self.use_sim.load(Ordering::SeqCst)
    }

    /// Now. A sim clock that has not received `/clock` yet reads zero, as in rclcpp.
    pub fn now(&self) -> Time {
        if self.is_simulated() {
            self.sim.borrow().clone().unwrap_or_default()
        } else {
            wall_now()
        }
    }

    /// Now in seconds, or `None` for a sim clock that has not received `/clock` yet.
    pub fn reading(&self) -> Option<f64> {
        if self.is_simulated() {
            self.sim.borrow().as_ref().map(|t| t.as_secs_f64())
        } else {
            Some(wall_now().as_secs_f64())
        }
    }

    /// Sleeps until the clock reads at least `t` (re-evaluated if the time base switches).
    pub async fn sleep_until(&self, t: Time) {
        loop {
            if !self.is_simulated() {
                let now = wall_now().as_nanos();
                let wait = t.as_nanos().saturating_sub(now).max(0) as u64;
                tokio::time::sleep(Duration::from_nanos(wait)).await;
                if !self.is_simulated() {
                    return;
                }
            }
            let mut rx = self.sim.clone();
            let use_sim = Arc::clone(&self.use_sim);
            let _ = rx
                .wait_for(|now| {
                    !use_sim.load(Ordering::SeqCst)
                        || now.as_ref().is_some_and(|n| n.as_nanos() >= t.as_nanos())
                })
                .await;
            if self.is_simulated() {
                return;
            }
        }
    }

    /// Sleeps for `d` of this clock's time.
    pub async fn sleep(&self, d: Duration) {
        let t = Time::from_nanos(self.now().as_nanos() + d.as_nanos() as i64);
        self.sleep_until(t).await;
    }

    /// A fixed-rate ticker on this clock (sim time or wall time); it does not try to catch
    /// up missed ticks after a stall or a time jump.
    pub fn interval(&self, period: Duration) -> Interval {
        Interval {
            clock: self.clone(),
            period: period.as_nanos() as i64,
            next: None,
        }
    }
}

/// See [`Clock::interval`].
pub struct Interval {
    clock: Clock,
    period: i64,
    next: Option<i64>,
}

impl Interval {
    /// Waits for the next tick and returns the clock time.
    pub async fn tick(&mut self) -> Time {
        let now = self.clock.now().as_nanos();
        let target = match self.next {
            // After a jump back (reset) or a long stall, restart from now.
            Some(n) if n >= now - self.period && n <= now + self.period => n,
            Some(_) | None => now,
        };
        self.clock.sleep_until(Time::from_nanos(target)).await;
        self.next = Some(target + self.period);
        self.clock.now()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn sim_clock_follows_the_feed() {
        let (clock, feed) = Clock::simulated();
        assert_eq!(clock.now(), Time::default());
        feed.set(Time { sec: 5, nanosec: 0 });
        assert_eq!(clock.now().sec, 5);
        let c2 = clock.clone();
        let waiter = tokio::spawn(async move { c2.sleep_until(Time { sec: 7, nanosec: 0 }).await });
        tokio::task::yield_now().await;
        feed.set(Time { sec: 6, nanosec: 0 });
        tokio::task::yield_now().await;
        assert!(!waiter.is_finished());
        feed.set(Time { sec: 7, nanosec: 1 });
        tokio::time::timeout(Duration::from_secs(1), waiter)
            .await
            .unwrap()
            .unwrap();
    }

    #[tokio::test]
    async fn wall_interval_ticks() {
        // Fixed-rate ticks at start + k * period: a tick never comes before its time (one
        // that woke late does not push the next ones back, so two returned readings may be
        // closer than a period on a loaded machine; only the schedule is checked).
        let clock = Clock::wall();
        let start = clock.now().as_nanos();
        let mut iv = clock.interval(Duration::from_millis(5));
        let ticks = [
            iv.tick().await.as_nanos(),
            iv.tick().await.as_nanos(),
            iv.tick().await.as_nanos(),
        ];
        for (k, t) in ticks.iter().enumerate() {
            assert!(
                t - start >= k as i64 * 5_000_000,
                "tick {k} at {} ns",
                t - start
            );
        }
    }
}
