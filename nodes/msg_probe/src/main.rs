//! `multibot_msg_probe`: the interface test node.
//!
//! For every mirrored message type `pkg/Name` (topic suffix `pkg_Name`):
//! * subscribes `probe/in/pkg_Name` and republishes each message, decoded into the Rust
//!   mirror and encoded again, on `probe/echo/pkg_Name` (rclpy -> Rust -> rclpy);
//! * publishes a deterministic Rust-built sample on `probe/sample/pkg_Name` every
//!   `sample_period` seconds (Rust -> rclpy); `--dump-samples` prints those samples as JSON.
//!
//! For every service type it serves `probe/srv/pkg_Name`, answering with the request as JSON
//! in the response's `message` field and `success = true`.
//!
//! It also publishes its clock reading (`builtin_interfaces/Time`) on `probe/now` every
//! 0.1 s of node time, so tests can see sim time (`use_sim_time`) at work, with the same
//! stamp a transform `<ns>/probe_odom -> <ns>/probe_base` on `/tf` (x = seconds since start),
//! and once, latched, the static `<ns>/probe_base -> <ns>/probe_laser` on `/tf_static`.
//!
//! `--describe` prints every mirror's fields as JSON (compared with rclpy's view) and exits.

mod sample;

use std::process::ExitCode;
use std::time::Duration;

use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::registry;
use multibot_msgs::{RosMessage, RosService};
use multibot_ros::tf::transform_stamped;
use multibot_ros::PublishOrWarn;
use multibot_ros::{qos, require, Invalid, NodeConfig, RosNode, RunTime};
use nalgebra::{Isometry2, Vector2};
use serde::{Deserialize, Serialize};
use serde_json::json;

use sample::{Generator, Variant};

/// Parameters of the probe.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct Config {
    /// Seconds between Rust-built samples (0 disables them).
    sample_period: f64,
    /// Elements per primitive sequence in the samples (0: empty arrays).
    sample_seq_len: i64,
    /// Queue depth of the echo endpoints (reliable).
    depth: i64,
    /// An example parameter with a range, for parameter tests: must be in [0, 100].
    gain: f64,
    /// An example string parameter.
    label: String,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            sample_period: 0.5,
            sample_seq_len: 4,
            depth: 10,
            gain: 1.0,
            label: "probe".into(),
        }
    }
}

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
    /// Every parameter change is applied (the node reconfigures itself).
    fn run_time() -> RunTime {
        RunTime::All
    }
    fn validate(&self) -> Result<(), Invalid> {
        require(self.sample_period >= 0.0, "sample_period", "must be >= 0 s")?;
        require(self.sample_seq_len >= 0, "sample_seq_len", "must be >= 0")?;
        require(self.depth >= 1, "depth", "must be >= 1")?;
        require(
            (0.0..=100.0).contains(&self.gain),
            "gain",
            "must be in [0, 100]",
        )
    }
}

fn suffix(full_name: &str) -> String {
    full_name.replace('/', "_")
}

fn samples(seq_len: usize) -> serde_json::Map<String, serde_json::Value> {
    let mut g = Generator::new();
    let v = Variant {
        seq_len,
        big_len: seq_len,
    };
    registry::messages()
        .into_iter()
        .map(|m| (m.full_name.clone(), g.value(&m.full_name, "", v)))
        .collect()
}

fn describe() -> serde_json::Value {
    let fields = |f: Vec<multibot_msgs::FieldDesc>| -> serde_json::Value {
        f.into_iter().map(|f| json!([f.name, f.ros_type])).collect()
    };
    json!({
        "messages": registry::messages().into_iter().map(|m| (m.full_name, fields(m.fields))).collect::<serde_json::Map<_, _>>(),
        "services": registry::services().into_iter().map(|s| (s.full_name, json!({"request": fields(s.request), "response": fields(s.response)}))).collect::<serde_json::Map<_, _>>(),
    })
}

fn echo<M: RosMessage + Send>(
    node: &mut RosNode<Config>,
    cfg: &Config,
    sample: &serde_json::Value,
) -> anyhow::Result<()> {
    let s = suffix(&M::full_name());
    let q = qos::reliable(cfg.depth as usize);
    let mut sub = node.subscription::<M>(&format!("probe/in/{s}"), q.clone())?;
    let publisher = node.publisher::<M>(&format!("probe/echo/{s}"), q.clone())?;
    node.spawn(async move {
        loop {
            let m = sub.recv().await;
            if let Err(e) = publisher.publish(m) {
                log::warn!("echo {}: {e:?}", sub.topic());
            }
        }
    });
    if cfg.sample_period > 0.0 {
        let msg: M = serde_json::from_value(sample.clone())
            .map_err(|e| anyhow::anyhow!("sample for {}: {e}", M::full_name()))?;
        let publisher = node.publisher::<M>(&format!("probe/sample/{s}"), q)?;
        let mut tick = node
            .clock()
            .interval(Duration::from_secs_f64(cfg.sample_period));
        node.spawn(async move {
            loop {
                tick.tick().await;
                publisher.publish_or_warn("a probe sample topic", msg.clone());
            }
        });
    }
    Ok(())
}

fn serve<S: RosService>(node: &mut RosNode<Config>) -> anyhow::Result<()>
where
    S::Request: Serialize + Send,
    S::Response: Send,
{
    let server = node.service::<S>(&format!("probe/srv/{}_{}", S::PACKAGE, S::NAME))?;
    node.spawn(async move {
        loop {
            match server.async_receive_request().await {
                Ok((id, req)) => {
                    let mut resp = serde_json::to_value(S::Response::default()).unwrap_or_default();
                    if let Some(obj) = resp.as_object_mut() {
                        obj.insert("success".into(), json!(true));
                        obj.insert(
                            "message".into(),
                            json!(serde_json::to_string(&req).unwrap_or_default()),
                        );
                    }
                    let resp: S::Response = serde_json::from_value(resp).unwrap_or_default();
                    if let Err(e) = server.async_send_response(id, resp).await {
                        log::warn!("service response failed: {e:?}");
                    }
                }
                Err(e) => log::warn!("bad service request: {e:?}"),
            }
        }
    });
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--describe") {
        println!("{}", serde_json::to_string_pretty(&describe()).unwrap());
        return ExitCode::SUCCESS;
    }
    if let Some(i) = args.iter().position(|a| a == "--dump-samples") {
        let n = args
            .get(i + 1)
            .and_then(|s| s.parse().ok())
            .unwrap_or(Config::default().sample_seq_len as usize);
        println!("{}", serde_json::to_string(&samples(n)).unwrap());
        return ExitCode::SUCCESS;
    }
    multibot_ros::run("msg_probe", |mut node: RosNode<Config>| async move {
        let cfg = node.config();
        let all = samples(cfg.sample_seq_len as usize);
        macro_rules! echo_all {
            ($($t:path),*) => { $( echo::<$t>(&mut node, &cfg, &all[&<$t as RosMessage>::full_name()])?; )* };
        }
        multibot_msgs::for_each_message!(echo_all);
        macro_rules! serve_all {
            ($($t:path),*) => { $( serve::<$t>(&mut node)?; )* };
        }
        multibot_msgs::for_each_service!(serve_all);
        log::info!(
            "probing {} message and {} service types",
            registry::messages().len(),
            registry::services().len()
        );
        let now_pub = node.publisher::<Time>("probe/now", qos::reliable(10))?;
        let prefix = node.namespace().trim_start_matches('/').to_string();
        let frame = |f: &str| {
            if prefix.is_empty() {
                f.to_string()
            } else {
                format!("{prefix}/{f}")
            }
        };
        let (odom, base, laser) = (
            frame("probe_odom"),
            frame("probe_base"),
            frame("probe_laser"),
        );
        let tf = node.tf_broadcaster()?;
        let mut tf_static = node.static_tf_broadcaster()?;
        let clock = node.clock();
        let mount = Isometry2::new(Vector2::new(0.1, 0.0), 0.0);
        tf_static.send(vec![transform_stamped(clock.now(), &base, &laser, &mount)]);
        let start = clock.now().as_secs_f64();
        let mut tick = clock.interval(Duration::from_millis(100));
        let mut updates = node.config_updates();
        loop {
            tokio::select! {
                t = tick.tick() => {
                    now_pub.publish_or_warn("probe/now", t.clone());
                    let pose = Isometry2::new(Vector2::new(t.as_secs_f64() - start, 0.0), 0.5);
                    tf.send(vec![transform_stamped(t, &odom, &base, &pose)]);
                }
                changed = updates.changed() => {
                    if changed.is_err() { break; }
                    log::info!("config now {:?}", *updates.borrow());
                }
            }
        }
        Ok::<(), anyhow::Error>(())
    })
}
