//! Publishing that says when it fails. `Publisher::publish` fails when a reliable writer's
//! history stays full past its blocking time (a subscriber that stopped reading) or a message
//! cannot be serialized; dropping that error (`let _ = p.publish(m)`) hides a stalled link.
//! [`PublishOrWarn::publish_or_warn`] logs it as a warning, at most once per topic every
//! [`PERIOD`], counts it, and lets the node go on: one slow subscriber never stops a node.
//! [`RespondOrWarn::respond_or_warn`] does the same for a service's responses.

use std::collections::HashMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use ros2_client::{Message, Publisher, RmwRequestId, Server};
use serde::Serialize;

/// At most one warning per topic label in this period.
pub const PERIOD: Duration = Duration::from_secs(5);

/// (last warning, failures since) per topic label, for the whole process: publishers are
/// spread over tasks, and a failing link is a property of the topic, not of one call site.
static FAILURES: Mutex<Option<HashMap<String, (Instant, u64)>>> = Mutex::new(None);

/// Publishing with the failure logged (see the module docs).
pub trait PublishOrWarn<M> {
    /// Publishes `m` on the topic that `topic` names in the warning; returns whether it went.
    fn publish_or_warn(&self, topic: &str, m: M) -> bool;
}

impl<M: Serialize> PublishOrWarn<M> for Publisher<M> {
    fn publish_or_warn(&self, topic: &str, m: M) -> bool {
        match self.publish(m) {
            Ok(()) => true,
            Err(e) => {
                if let Some(n) = note_failure(topic, Instant::now()) {
                    log::warn!("publishing on {topic} failed ({n} times in {PERIOD:?}): {e}");
                }
                false
            }
        }
    }
}

/// Answering a request with the failure logged (see the module docs).
pub trait RespondOrWarn<R> {
    /// Sends `resp` to request `id` of the service that `service` names in the warning;
    /// returns whether it went.
    fn respond_or_warn(&self, service: &str, id: RmwRequestId, resp: R) -> bool;
}

impl<Q: Message + 'static, R: Message + 'static> RespondOrWarn<R> for Server<Q, R> {
    fn respond_or_warn(&self, service: &str, id: RmwRequestId, resp: R) -> bool {
        match self.send_response(id, resp) {
            Ok(()) => true,
            Err(e) => {
                if let Some(n) = note_failure(service, Instant::now()) {
                    log::warn!("answering {service} failed ({n} times in {PERIOD:?}): {e:?}");
                }
                false
            }
        }
    }
}

/// Records a failure on `topic` at `now`; `Some(failures)` when a warning is due (the first,
/// then one per [`PERIOD`], with the count since the last warning).
fn note_failure(topic: &str, now: Instant) -> Option<u64> {
    let mut guard = FAILURES.lock().unwrap_or_else(|p| p.into_inner());
    let map = guard.get_or_insert_with(HashMap::new);
    let entry = map
        .entry(topic.to_string())
        .or_insert((now - 2 * PERIOD, 0));
    entry.1 += 1;
    if now.duration_since(entry.0) >= PERIOD {
        let n = entry.1;
        *entry = (now, 0);
        Some(n)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_warning_per_topic_and_period_with_the_count() {
        let t0 = Instant::now() + Duration::from_secs(100);
        assert_eq!(note_failure("/test/a", t0), Some(1));
        assert_eq!(note_failure("/test/a", t0 + Duration::from_secs(1)), None);
        assert_eq!(note_failure("/test/a", t0 + Duration::from_secs(2)), None);
        assert_eq!(
            note_failure("/test/b", t0 + Duration::from_secs(2)),
            Some(1)
        );
        assert_eq!(note_failure("/test/a", t0 + PERIOD), Some(3));
        assert_eq!(note_failure("/test/a", t0 + PERIOD), None);
    }
}
