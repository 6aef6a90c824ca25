//! Logging: the `log` crate to stderr (`[LEVEL] [time] [node]: message`, as rclcpp prints)
//! and to `/rosout` (ROS tools and rclpy see our logs). DDS-internal crates (RustDDS,
//! ros2-client) only print errors unless `--log-level debug`: their warnings are per-packet
//! chatter (e.g. "No locators for RtpsReaderProxy" on every loopback-only discovery round).

use std::io::Write;
use std::sync::{Mutex, OnceLock};

use ros2_client::{NodeLoggingHandle, RosoutRaw};

use crate::args::LogLevel;

struct Logger {
    level: log::LevelFilter,
    stdout: bool,
    state: Mutex<State>,
}

struct State {
    node: String,
    rosout: Option<NodeLoggingHandle>,
}

static LOGGER: OnceLock<Logger> = OnceLock::new();

fn is_internal(target: &str) -> bool {
    target.starts_with("rustdds") || target.starts_with("ros2_client") || target.starts_with("mio")
}

impl log::Log for Logger {
    fn enabled(&self, meta: &log::Metadata) -> bool {
        let limit = if is_internal(meta.target()) && self.level < log::LevelFilter::Debug {
            log::LevelFilter::Error.min(self.level)
        } else {
            self.level
        };
        meta.level() <= limit
    }

    fn log(&self, record: &log::Record) {
        if !self.enabled(record.metadata()) {
            return;
        }
        // RustDDS reports at error level that it cannot leave the multicast groups it never
        // joined on a loopback-only participant (on every shutdown): not an error for us.
        if is_internal(record.target())
            && self.level < log::LevelFilter::Debug
            && record
                .args()
                .as_str()
                .map_or_else(|| record.args().to_string(), str::to_string)
                .starts_with("leave_multicast_group")
        {
            return;
        }
        let state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        if self.stdout {
            let level = match record.level() {
                log::Level::Error => "ERROR",
                log::Level::Warn => "WARN",
                log::Level::Info => "INFO",
                log::Level::Debug | log::Level::Trace => "DEBUG",
            };
            let _ = writeln!(
                std::io::stderr().lock(),
                "[{level}] [{}.{:09}] [{}]: {}",
                now.as_secs(),
                now.subsec_nanos(),
                state.node,
                record.args()
            );
        }
        if is_internal(record.target()) {
            return; // never echo DDS internals into DDS
        }
        if let Some(h) = &state.rosout {
            let level = match record.level() {
                log::Level::Error => ros2_client::log::LogLevel::Error,
                log::Level::Warn => ros2_client::log::LogLevel::Warn,
                log::Level::Info => ros2_client::log::LogLevel::Info,
                _ => ros2_client::log::LogLevel::Debug,
            };
            let stamp = ros2_client::builtin_interfaces::Time::from_nanos(now.as_nanos() as i64);
            h.rosout_raw(
                stamp,
                level,
                &state.node,
                &record.args().to_string(),
                record.file().unwrap_or(""),
                record.module_path().unwrap_or(""),
                record.line().unwrap_or(0),
            );
        }
    }

    fn flush(&self) {}
}

/// Installs the process logger (once; later calls only rename it).
pub fn init(node: &str, level: Option<LogLevel>, stdout: bool) {
    let level = level
        .map(LogLevel::to_filter)
        .unwrap_or(log::LevelFilter::Info);
    let logger = LOGGER.get_or_init(|| Logger {
        level,
        stdout,
        state: Mutex::new(State {
            node: node.to_string(),
            rosout: None,
        }),
    });
    if log::set_logger(logger).is_ok() {
        log::set_max_level(level);
    }
    logger.state.lock().unwrap_or_else(|p| p.into_inner()).node = node.to_string();
}

/// Starts forwarding our (non-DDS) log records to `/rosout`.
pub fn attach_rosout(handle: NodeLoggingHandle) {
    if let Some(l) = LOGGER.get() {
        l.state.lock().unwrap_or_else(|p| p.into_inner()).rosout = Some(handle);
    }
}

/// Stops forwarding to `/rosout` (before the node is dropped).
pub fn detach_rosout() {
    if let Some(l) = LOGGER.get() {
        l.state.lock().unwrap_or_else(|p| p.into_inner()).rosout = None;
    }
}
