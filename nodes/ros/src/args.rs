//! The standard ROS 2 command line (`--ros-args ... [--]`), as rcl parses it:
//! `-r/--remap [node:]from:=to` (including `__ns:=` and `__node:=`), `-p/--param name:=value`,
//! `--params-file FILE`, `--log-level [name:=]LEVEL`, `--enable/--disable-rosout-logs`,
//! `--enable/--disable-stdout-logs`. ros2-client does not parse these; every node does here.

use std::path::PathBuf;

use crate::error::GlueError;
use crate::params::ParamValue;

/// Log verbosity, as ROS names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogLevel {
    Debug,
    Info,
    Warn,
    Error,
    Fatal,
}

impl LogLevel {
    fn parse(s: &str) -> Result<LogLevel, GlueError> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "debug" => LogLevel::Debug,
            "info" => LogLevel::Info,
            "warn" | "warning" => LogLevel::Warn,
            "error" => LogLevel::Error,
            "fatal" => LogLevel::Fatal,
            _ => {
                return Err(GlueError::Args(format!(
                    "unknown log level '{s}' (debug, info, warn, error, fatal)"
                )))
            }
        })
    }
    /// The `log` crate filter for this level.
    pub fn to_filter(self) -> log::LevelFilter {
        match self {
            LogLevel::Debug => log::LevelFilter::Debug,
            LogLevel::Info => log::LevelFilter::Info,
            LogLevel::Warn => log::LevelFilter::Warn,
            LogLevel::Error | LogLevel::Fatal => log::LevelFilter::Error,
        }
    }
}

/// One topic/service remapping rule, optionally for one node only.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// Node name this rule is restricted to (`node:from:=to`), if any.
    pub node: Option<String>,
    /// Name to match (relative names are resolved against the node's namespace first).
    pub from: String,
    /// Replacement name.
    pub to: String,
}

/// Everything a node was given on the ROS command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// Arguments that are not ROS arguments (before `--ros-args` or after its `--`),
    /// without the program name.
    pub app_args: Vec<String>,
    /// `-r __ns:=...` (last one wins).
    pub namespace: Option<String>,
    /// `-r __node:=...` (last one wins).
    pub node_name: Option<String>,
    /// Topic and service remappings in command-line order.
    pub remaps: Vec<Remap>,
    /// `-p name:=value` in command-line order (node-restricted ones as `node:name`).
    pub params: Vec<(Option<String>, String, ParamValue)>,
    /// `--params-file` paths in command-line order.
    pub params_files: Vec<PathBuf>,
    /// `--log-level`.
    pub log_level: Option<LogLevel>,
    /// `--disable-rosout-logs` sets this to false.
    pub rosout_logs: bool,
    /// `--disable-stdout-logs` sets this to false.
    pub stdout_logs: bool,
}

fn split_assign(s: &str, what: &str) -> Result<(Option<String>, String, String), GlueError> {
    let (lhs, rhs) = s
        .split_once(":=")
        .ok_or_else(|| GlueError::Args(format!("{what} '{s}' is not of the form name:=value")))?;
    // `node:name:=value` restricts the rule to one node (but `/a:b` would be odd; keep it simple).
    let (node, name) = match lhs.split_once(':') {
        Some((n, rest)) if !n.is_empty() && !rest.is_empty() => {
            (Some(n.to_string()), rest.to_string())
        }
        _ => (None, lhs.to_string()),
    };
    if name.is_empty() {
        return Err(GlueError::Args(format!("{what} '{s}' has an empty name")));
    }
    Ok((node, name, rhs.to_string()))
}

impl RosArgs {
    /// Parses a full argument list (including the program name in position 0).
    pub fn parse<I, S>(args: I) -> Result<RosArgs, GlueError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let mut out = RosArgs {
            rosout_logs: true,
            stdout_logs: true,
            ..Default::default()
        };
        let mut it = args.into_iter().map(Into::into).skip(1).peekable();
        let mut in_ros = false;
        while let Some(a) = it.next() {
            if !in_ros {
                if a == "--ros-args" {
                    in_ros = true;
                } else {
                    out.app_args.push(a);
                }
                continue;
            }
            let mut value = |flag: &str| {
                it.next()
                    .ok_or_else(|| GlueError::Args(format!("{flag} needs a value")))
            };
            match a.as_str() {
                "--" => in_ros = false,
                "--ros-args" => {}
                "-r" | "--remap" => {
                    let v = value(&a)?;
                    let (node, from, to) = split_assign(&v, "remapping")?;
                    match from.as_str() {
                        "__ns" => out.namespace = Some(to),
                        "__node" | "__name" => out.node_name = Some(to),
                        _ => out.remaps.push(Remap { node, from, to }),
                    }
                }
                "-p" | "--param" => {
                    let v = value(&a)?;
                    let (node, name, raw) = split_assign(&v, "parameter")?;
                    let val = crate::params::parse_cli_value(&raw)
                        .map_err(|e| GlueError::Args(format!("parameter '{name}': {e}")))?;
                    out.params.push((node, name, val));
                }
                "--params-file" => out.params_files.push(PathBuf::from(value(&a)?)),
                "--log-level" => {
                    let v = value(&a)?;
                    // `--log-level name:=level` sets one logger; we have one logger per node.
                    let level = v.rsplit(":=").next().unwrap_or(&v);
                    out.log_level = Some(LogLevel::parse(level)?);
                }
                "--enable-rosout-logs" => out.rosout_logs = true,
                "--disable-rosout-logs" => out.rosout_logs = false,
                "--enable-stdout-logs" => out.stdout_logs = true,
                "--disable-stdout-logs" => out.stdout_logs = false,
                "--enable-external-lib-logs" | "--disable-external-lib-logs" => {}
                "-e" | "--enclave" => {
                    return Err(GlueError::Args(
                        "--enclave: SROS2 security is not supported".into(),
                    ))
                }
                other => return Err(GlueError::Args(format!("unknown ROS argument '{other}'"))),
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_standard_flags() {
        let a = RosArgs::parse([
            "prog",
            "--verbose",
            "--ros-args",
            "-r",
            "__ns:=/robot1",
            "-r",
            "__node:=sim2",
            "-r",
            "odom:=odom_noisy",
            "-r",
            "sim2:scan:=/front/scan",
            "-p",
            "rate:=10.5",
            "-p",
            "name:=abc",
            "--params-file",
            "a.yaml",
            "--log-level",
            "debug",
            "--",
            "extra",
        ])
        .unwrap();
        assert_eq!(a.app_args, vec!["--verbose", "extra"]);
        assert_eq!(a.namespace.as_deref(), Some("/robot1"));
        assert_eq!(a.node_name.as_deref(), Some("sim2"));
        assert_eq!(
            a.remaps[0],
            Remap {
                node: None,
                from: "odom".into(),
                to: "odom_noisy".into()
            }
        );
        assert_eq!(a.remaps[1].node.as_deref(), Some("sim2"));
        assert_eq!(a.params[0], (None, "rate".into(), ParamValue::Double(10.5)));
        assert_eq!(a.params[1].2, ParamValue::String("abc".into()));
        assert_eq!(a.params_files, vec![PathBuf::from("a.yaml")]);
        assert_eq!(a.log_level, Some(LogLevel::Debug));
    }

    #[test]
    fn rejects_malformed_arguments() {
        for bad in [
            vec!["p", "--ros-args", "-r", "odom"],
            vec!["p", "--ros-args", "-p"],
            vec!["p", "--ros-args", "--bogus"],
            vec!["p", "--ros-args", "--log-level", "loud"],
            vec!["p", "--ros-args", "-p", ":=3"],
        ] {
            assert!(RosArgs::parse(bad.clone()).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn no_ros_args_is_all_app_args() {
        let a = RosArgs::parse(["p", "-x", "--", "y"]).unwrap();
        assert_eq!(a.app_args, vec!["-x", "--", "y"]);
        assert!(a.rosout_logs && a.stdout_logs);
    }
}
