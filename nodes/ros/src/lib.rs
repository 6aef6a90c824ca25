//! ROS 2 glue shared by every multibot node (the only layer that knows ros2-client and tokio,
//! together with the node binaries).
//!
//! * [`context`]: the DDS participant, loopback-only by default, on `ROS_DOMAIN_ID`.
//! * [`args`]: the standard `--ros-args` command line.
//! * [`params`]: typed configs declared as real ROS parameters (params files, `-p`,
//!   validation on start-up and on every set through the parameter services).
//! * [`names`]: namespaces, `~`, remapping.
//! * [`qos`]: the contract's QoS presets.
//! * [`publish`]: publishing whose failures are logged (rate-limited), never dropped.
//! * [`tf`]: `/tf` and `/tf_static` broadcasters.
//! * [`clock`]: wall or sim time (`use_sim_time` follows `/clock`).
//! * [`logging`]: stderr and `/rosout`.
//! * [`stamps`]: one bad stamp is dropped, a time-line reset needs evidence.
//! * [`node`]: [`RosNode`] and [`run`], the `main` of every node (clean shutdown on
//!   SIGINT/SIGTERM).

pub mod args;
pub mod clock;
pub mod context;
pub mod error;
pub mod logging;
pub mod names;
pub mod node;
pub mod params;
pub mod publish;
pub mod qos;
pub mod stamps;
pub mod tf;
pub mod throttle;

pub use clock::Clock;
pub use error::GlueError;
pub use node::{run, RosNode, Subscriber};
pub use params::{
    require, require_namespace_names, ArrayKind, Invalid, NoConfig, NodeConfig, RunTime,
};
pub use publish::{PublishOrWarn, RespondOrWarn};
pub use stamps::{frame_ok, StampGate, Verdict};
pub use throttle::Warnings;
