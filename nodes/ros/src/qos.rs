//! QoS presets of the interface contract (`docs/contract.md`). ros2-client's defaults
//! (depth 1, best-effort subscriptions) differ from rclcpp's, so every endpoint names one.

use std::time::Duration;

use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::QosProfile;

/// How long a reliable writer waits for room in a full history before failing a write.
const WRITE_BLOCK: Duration = Duration::from_millis(200);

/// Reliable, volatile, keep-last `depth`: commands, odometry, poses (depth 10 in the contract).
pub fn reliable(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Wait(WRITE_BLOCK),
        })
        .history(History::KeepLast { depth })
}

/// Best-effort keep-last `depth`: sensor consumers, particle clouds, `/clock`.
pub fn best_effort(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::BestEffort)
        .history(History::KeepLast { depth })
}

/// Reliable, transient-local, depth 1 ("latched"): `map`, `plan`, `/sim/world`, `/tf_static`.
pub fn latched() -> QosProfile {
    reliable(1).durability(Durability::TransientLocal)
}

/// The laser publisher: reliable (so reliable and best-effort consumers both match), depth 5.
pub fn scan_publisher() -> QosProfile {
    reliable(5)
}

/// `/clock`: best-effort, depth 1.
pub fn clock() -> QosProfile {
    best_effort(1)
}

/// `/tf`: reliable, depth 100.
pub fn tf() -> QosProfile {
    reliable(100)
}

/// `/tf_static`: reliable, transient-local, depth 1 (the whole static tree in one message).
pub fn tf_static() -> QosProfile {
    latched()
}

/// Services (rclcpp's `rmw_qos_profile_services_default`): reliable, volatile, depth 10.
pub fn services() -> QosProfile {
    reliable(10)
}
