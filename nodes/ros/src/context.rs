//! The DDS participant: loopback-only unless the user opts in, on `ROS_DOMAIN_ID`.

use std::net::{IpAddr, Ipv4Addr};

use ros2_client::Context;
use rustdds::{DomainParticipantBuilder, FlowControl};

use crate::error::GlueError;

/// Where DDS discovery and traffic may go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscoveryRange {
    /// 127.0.0.1 only (the default, and what `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` asks).
    Localhost,
    /// Every interface: real multi-host use, opted into with
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET` (or `SYSTEM_DEFAULT`).
    AllNetworks,
}

/// DDS settings of a node process.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DdsSettings {
    /// ROS domain (`ROS_DOMAIN_ID`, default 0).
    pub domain_id: u16,
    /// Discovery range.
    pub range: DiscoveryRange,
    /// UDP receive buffer to request (bytes); large messages (maps) need a big one.
    pub receive_buffer: usize,
    /// UDP send buffer to request (bytes).
    pub send_buffer: usize,
    /// Flow control of bulk data (the vendored RustDDS's token bucket: rate and burst);
    /// `MULTIBOT_DDS_BULK_RATE` (bytes/s, 0 = unlimited) and `MULTIBOT_DDS_BULK_BURST` (bytes).
    pub bulk_flow: FlowControl,
}

/// Default socket buffers: 4 MiB, enough for several 1 MB maps in flight (the kernel caps
/// the request at `net.core.rmem_max`; see docs/dds.md).
pub const DEFAULT_SOCKET_BUFFER: usize = 4 * 1024 * 1024;

fn parse_size(var: &str, v: &str) -> Result<usize, GlueError> {
    v.trim()
        .parse()
        .map_err(|_| GlueError::Env(format!("{var}='{v}' is not a byte count")))
}

impl DdsSettings {
    /// From the environment: `ROS_DOMAIN_ID`, `ROS_AUTOMATIC_DISCOVERY_RANGE`,
    /// `MULTIBOT_DDS_RECV_BUFFER`, `MULTIBOT_DDS_SEND_BUFFER`, `MULTIBOT_DDS_BULK_RATE`,
    /// `MULTIBOT_DDS_BULK_BURST`.
    pub fn from_env() -> Result<DdsSettings, GlueError> {
        Self::from_vars(|k| std::env::var(k).ok())
    }

    /// From a variable lookup (testable).
    pub fn from_vars(get: impl Fn(&str) -> Option<String>) -> Result<DdsSettings, GlueError> {
        let domain_id = match get("ROS_DOMAIN_ID").filter(|v| !v.trim().is_empty()) {
            None => 0,
            Some(v) => {
                let id: u16 = v.trim().parse().map_err(|_| {
                    GlueError::Env(format!("ROS_DOMAIN_ID='{v}' is not a number in 0..=232"))
                })?;
                if id > 232 {
                    return Err(GlueError::Env(format!(
                        "ROS_DOMAIN_ID={id} is out of range 0..=232"
                    )));
                }
                id
            }
        };
        let range = match get("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref().map(str::trim) {
            None | Some("") | Some("LOCALHOST") => DiscoveryRange::Localhost,
            Some("SUBNET") | Some("SYSTEM_DEFAULT") => DiscoveryRange::AllNetworks,
            Some("OFF") => {
                log::warn!("ROS_AUTOMATIC_DISCOVERY_RANGE=OFF is not supported; using LOCALHOST");
                DiscoveryRange::Localhost
            }
            Some(other) => {
                return Err(GlueError::Env(format!(
                    "ROS_AUTOMATIC_DISCOVERY_RANGE='{other}' (expected LOCALHOST, SUBNET, SYSTEM_DEFAULT or OFF)"
                )))
            }
        };
        let receive_buffer = match get("MULTIBOT_DDS_RECV_BUFFER") {
            Some(v) => parse_size("MULTIBOT_DDS_RECV_BUFFER", &v)?,
            None => DEFAULT_SOCKET_BUFFER,
        };
        let send_buffer = match get("MULTIBOT_DDS_SEND_BUFFER") {
            Some(v) => parse_size("MULTIBOT_DDS_SEND_BUFFER", &v)?,
            None => DEFAULT_SOCKET_BUFFER,
        };
        let mut bulk_flow = FlowControl::default();
        if let Some(v) = get("MULTIBOT_DDS_BULK_RATE") {
            bulk_flow.bytes_per_second = parse_size("MULTIBOT_DDS_BULK_RATE", &v)? as u64;
        }
        if let Some(v) = get("MULTIBOT_DDS_BULK_BURST") {
            bulk_flow.burst_bytes = parse_size("MULTIBOT_DDS_BULK_BURST", &v)?;
        }
        Ok(DdsSettings {
            domain_id,
            range,
            receive_buffer,
            send_buffer,
            bulk_flow,
        })
    }

    /// One line when the kernel caps the socket buffers below what these settings ask for
    /// (`net.core.rmem_max` / `wmem_max`, read from /proc), with the command that raises
    /// them and what happens without; None when they suffice or cannot be read.
    pub fn buffer_limits_note(&self) -> Option<String> {
        let read = |name: &str| -> Option<usize> {
            std::fs::read_to_string(format!("/proc/sys/net/core/{name}"))
                .ok()?
                .trim()
                .parse()
                .ok()
        };
        buffer_note(
            (self.receive_buffer, read("rmem_max")?),
            (self.send_buffer, read("wmem_max")?),
        )
    }

    /// Creates the ros2-client context on a participant built with these settings.
    pub fn create_context(&self) -> Result<Context, GlueError> {
        let mut b = DomainParticipantBuilder::new(self.domain_id)
            .socket_receive_buffer_size(self.receive_buffer)
            .socket_send_buffer_size(self.send_buffer)
            .bulk_flow_control(self.bulk_flow);
        if self.range == DiscoveryRange::Localhost {
            b = b.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
        }
        let participant = b
            .build()
            .map_err(|e| GlueError::Dds(format!("cannot create DDS participant: {e:?}")))?;
        Context::from_domain_participant(participant).map_err(Into::into)
    }
}

/// [`DdsSettings::buffer_limits_note`] for (wanted, kernel limit) of receive and send.
fn buffer_note(recv: (usize, usize), send: (usize, usize)) -> Option<String> {
    if recv.1 >= recv.0 && send.1 >= send.0 {
        return None;
    }
    let want = recv.0.max(send.0);
    Some(format!(
        "socket buffers capped by the kernel (net.core.rmem_max {}, wmem_max {}; {} wanted): \
         the nodes pace what they send, but large messages from rclpy (Fast DDS sends them in \
         one burst) may need repairs and arrive later (1 MB: about 20 ms instead of 5); raise \
         the limits with: sudo sysctl -w net.core.rmem_max={want} net.core.wmem_max={want}",
        recv.1, send.1, want
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn settings(vars: &[(&str, &str)]) -> Result<DdsSettings, GlueError> {
        let m: HashMap<String, String> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        DdsSettings::from_vars(|k| m.get(k).cloned())
    }

    #[test]
    fn kernel_buffer_limits_below_the_wanted_size_are_said_once_with_the_fix() {
        assert_eq!(buffer_note((4194304, 4194304), (4194304, 8388608)), None);
        let note = buffer_note((4194304, 212992), (4194304, 212992)).unwrap();
        assert!(note.contains("rmem_max 212992"), "{note}");
        assert!(note.contains("sudo sysctl -w net.core.rmem_max=4194304 net.core.wmem_max=4194304"));
        assert!(buffer_note((4194304, 4194304), (4194304, 212992)).is_some());
    }

    #[test]
    fn defaults_are_loopback_domain_zero() {
        let s = settings(&[]).unwrap();
        assert_eq!(s.domain_id, 0);
        assert_eq!(s.range, DiscoveryRange::Localhost);
    }

    #[test]
    fn environment_is_honoured_and_checked() {
        let s = settings(&[
            ("ROS_DOMAIN_ID", "42"),
            ("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET"),
        ])
        .unwrap();
        assert_eq!((s.domain_id, s.range), (42, DiscoveryRange::AllNetworks));
        assert!(settings(&[("ROS_DOMAIN_ID", "300")]).is_err());
        assert!(settings(&[("ROS_DOMAIN_ID", "abc")]).is_err());
        assert!(settings(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "WAN")]).is_err());
        assert_eq!(settings(&[("ROS_DOMAIN_ID", " ")]).unwrap().domain_id, 0);
    }

    #[test]
    fn bulk_flow_control_defaults_and_overrides() {
        assert_eq!(settings(&[]).unwrap().bulk_flow, FlowControl::default());
        assert!(FlowControl::default().bytes_per_second > 0);
        let s = settings(&[
            ("MULTIBOT_DDS_BULK_RATE", "0"),
            ("MULTIBOT_DDS_BULK_BURST", "65536"),
        ])
        .unwrap();
        assert_eq!(s.bulk_flow.bytes_per_second, 0);
        assert_eq!(s.bulk_flow.burst_bytes, 65536);
        assert!(settings(&[("MULTIBOT_DDS_BULK_RATE", "fast")]).is_err());
    }
}
