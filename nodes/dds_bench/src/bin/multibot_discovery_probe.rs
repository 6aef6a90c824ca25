//! `multibot_discovery_probe`: one of many participants started at once, for the discovery
//! reproduction (`launch_scripts/bench/discovery.py`, `tests/test_discovery.py`).
//!
//! Probe `id` of `count` publishes `geometry_msgs/Point` (`x` = id, `y` = sequence number) on
//! `<prefix>/p<id>`, latched (reliable, transient-local, depth 1), every `period` seconds, and
//! subscribes (latched QoS) to `<prefix>/p<j>` of every other probe `j`. After `duration`
//! seconds it prints one JSON line: its id, its DDS participant GUID prefix, and for every
//! probe it heard from the seconds after its start of the first message, then exits.
//! A pair (reader, writer) that never delivered is a discovery (or matching) failure:
//! the writer republishes all along, so a match made late still delivers.

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use multibot_msgs::geometry_msgs::Point;
use multibot_ros::PublishOrWarn;
use multibot_ros::{qos, require, Invalid, NodeConfig, RosNode};
use serde::{Deserialize, Serialize};

/// Probe parameters.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct Config {
    /// This probe's index, in `0..count`.
    id: i64,
    /// Number of probes (topics `<prefix>/p0` .. `<prefix>/p<count-1>`).
    count: i64,
    /// Topic prefix.
    prefix: String,
    /// Seconds between publications (the latched sample is also replaced each time).
    period: f64,
    /// Seconds to run before reporting and exiting.
    duration: f64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            id: 0,
            count: 2,
            prefix: "/disc".into(),
            period: 0.5,
            duration: 20.0,
        }
    }
}

include!(concat!(env!("OUT_DIR"), "/param_docs_discovery_probe.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
    fn validate(&self) -> Result<(), Invalid> {
        require(self.count >= 1, "count", "must be >= 1")?;
        require(
            (0..self.count).contains(&self.id),
            "id",
            "must be in [0, count)",
        )?;
        require(self.period > 0.0, "period", "must be > 0 s")?;
        require(self.duration > 0.0, "duration", "must be > 0 s")
    }
}

async fn probe(mut node: RosNode<Config>, cfg: Config) -> anyhow::Result<()> {
    let start = Instant::now();
    let publisher =
        node.publisher::<Point>(&format!("{}/p{}", cfg.prefix, cfg.id), qos::latched())?;
    let prefix = format!("{:?}", publisher.guid().prefix);
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<i64>();
    for j in (0..cfg.count).filter(|&j| j != cfg.id) {
        let mut sub =
            node.subscription::<Point>(&format!("{}/p{j}", cfg.prefix), qos::latched())?;
        let tx = tx.clone();
        node.spawn(async move {
            loop {
                let m = sub.recv().await;
                if tx.send(m.x as i64).is_err() {
                    return;
                }
            }
        });
    }
    let mut first: BTreeMap<i64, f64> = BTreeMap::new();
    let mut tick = tokio::time::interval(Duration::from_secs_f64(cfg.period));
    let end = tokio::time::Instant::now() + Duration::from_secs_f64(cfg.duration);
    let mut seq = 0.0;
    loop {
        tokio::select! {
            _ = tick.tick() => {
                publisher.publish_or_warn("the probe topic", Point { x: cfg.id as f64, y: seq, z: 0.0 });
                seq += 1.0;
            }
            Some(j) = rx.recv() => {
                first.entry(j).or_insert_with(|| start.elapsed().as_secs_f64());
            }
            _ = tokio::time::sleep_until(end) => break,
        }
    }
    let missing: Vec<i64> = (0..cfg.count)
        .filter(|j| *j != cfg.id && !first.contains_key(j))
        .collect();
    println!(
        "{}",
        serde_json::json!({
            "id": cfg.id,
            "guid_prefix": prefix,
            "os_pid": std::process::id(),
            "first_s": first.iter().map(|(k, v)| (k.to_string(), serde_json::json!((v * 1000.0).round() / 1000.0))).collect::<serde_json::Map<_, _>>(),
            "missing": missing,
        })
    );
    Ok(())
}

fn main() -> ExitCode {
    multibot_ros::run("discovery_probe", |node: RosNode<Config>| async move {
        let cfg = node.config();
        probe(node, cfg).await
    })
}
