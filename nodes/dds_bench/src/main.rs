//! `multibot_dds_bench`: one end of a DDS delivery benchmark (`launch_scripts/bench.sh dds`).
//!
//! `-p mode:=pub`: waits for a subscriber, then publishes `count` `nav_msgs/OccupancyGrid`s of
//! `size` bytes on `topic` at `rate` Hz; `header.stamp` is the wall-clock send time and
//! `info.width` the sequence number. `-p mode:=sub`: receives them and prints, as one JSON
//! line, the sequence numbers received and each message's latency (receive minus send time;
//! both ends on one machine share the clock).

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::nav_msgs::OccupancyGrid;
use multibot_ros::{qos, require, Invalid, NodeConfig, RosNode};
use serde::{Deserialize, Serialize};

/// Benchmark parameters.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct Config {
    /// `pub` or `sub`.
    mode: String,
    /// Topic name.
    topic: String,
    /// Serialized message bytes (the grid's `data` is this minus 104 B of header and framing).
    size: i64,
    /// Publishing rate (Hz).
    rate: f64,
    /// Messages to send (pub) or expect (sub).
    count: i64,
    /// Reliable QoS history depth, both ends.
    depth: i64,
    /// Subscriber: seconds to wait after the last message before reporting.
    linger: f64,
    /// Seconds to wait for the peer to appear.
    match_timeout: f64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            mode: "sub".into(),
            topic: "/bench".into(),
            size: 100,
            rate: 10.0,
            count: 60,
            depth: 10,
            linger: 3.0,
            match_timeout: 20.0,
        }
    }
}

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
    fn validate(&self) -> Result<(), Invalid> {
        require(
            self.mode == "pub" || self.mode == "sub",
            "mode",
            "must be pub or sub",
        )?;
        require(self.size >= 0, "size", "must be >= 0")?;
        require(self.rate > 0.0, "rate", "must be > 0 Hz")?;
        require(self.count >= 1, "count", "must be >= 1")?;
        require(self.depth >= 1, "depth", "must be >= 1")?;
        require(self.linger >= 0.0, "linger", "must be >= 0 s")?;
        require(self.match_timeout > 0.0, "match_timeout", "must be > 0 s")
    }
}

/// Serialized size of an OccupancyGrid with an empty frame id and no data, including the
/// 4-byte CDR encapsulation header (what rclpy's `serialize_message` reports).
const GRID_OVERHEAD: usize = 104;

fn wall_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as i64)
        .unwrap_or(0)
}

async fn publish(mut node: RosNode<Config>, cfg: Config) -> anyhow::Result<()> {
    let publisher =
        node.publisher::<OccupancyGrid>(&cfg.topic, qos::reliable(cfg.depth as usize))?;
    let start = Instant::now();
    while publisher.get_subscription_count(&node.lock()) == 0 {
        if start.elapsed().as_secs_f64() > cfg.match_timeout {
            anyhow::bail!(
                "no subscriber on {} after {} s",
                cfg.topic,
                cfg.match_timeout
            );
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    tokio::time::sleep(Duration::from_millis(500)).await; // let the reliable session settle
    let mut grid = OccupancyGrid {
        data: vec![0; (cfg.size as usize).saturating_sub(GRID_OVERHEAD)],
        ..Default::default()
    };
    let mut every = tokio::time::interval(Duration::from_secs_f64(1.0 / cfg.rate));
    every.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Burst);
    let mut failed = 0;
    for seq in 0..cfg.count {
        every.tick().await;
        grid.info.width = seq as u32;
        grid.header.stamp = Time::from_nanos(wall_ns());
        if publisher.async_publish(grid.clone()).await.is_err() {
            failed += 1;
        }
    }
    println!(
        "{}",
        serde_json::json!({"sent": cfg.count, "write_errors": failed})
    );
    // Keep the writer alive so that repairs (retransmissions) can still be served.
    tokio::time::sleep(Duration::from_secs_f64(cfg.linger)).await;
    Ok(())
}

async fn subscribe(mut node: RosNode<Config>, cfg: Config) -> anyhow::Result<()> {
    let mut sub =
        node.subscription::<OccupancyGrid>(&cfg.topic, qos::reliable(cfg.depth as usize))?;
    let mut latency_ms: BTreeMap<u32, f64> = BTreeMap::new();
    let mut duplicates = 0;
    let first_deadline =
        Duration::from_secs_f64(cfg.match_timeout + cfg.count as f64 / cfg.rate + cfg.linger);
    let mut deadline = tokio::time::Instant::now() + first_deadline;
    while latency_ms.len() < cfg.count as usize {
        let m = tokio::select! {
            m = sub.recv() => m,
            _ = tokio::time::sleep_until(deadline) => break,
        };
        let lat = (wall_ns() - m.header.stamp.as_nanos()) as f64 * 1e-6;
        if latency_ms.insert(m.info.width, lat).is_some() {
            duplicates += 1;
        }
        deadline = tokio::time::Instant::now() + Duration::from_secs_f64(cfg.linger);
    }
    println!(
        "{}",
        serde_json::json!({
            "received": latency_ms.len(),
            "duplicates": duplicates,
            "seqs": latency_ms.keys().collect::<Vec<_>>(),
            "latency_ms": latency_ms.values().collect::<Vec<_>>(),
        })
    );
    Ok(())
}

fn main() -> ExitCode {
    multibot_ros::run("dds_bench", |node: RosNode<Config>| async move {
        let cfg = node.config();
        if cfg.mode == "pub" {
            publish(node, cfg).await
        } else {
            subscribe(node, cfg).await
        }
    })
}
