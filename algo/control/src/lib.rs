//! SFSMNN fuzzy sliding-mode wheel-torque control beside SMC and PID (ROS-free).
//!
//! * [`fuzzy`]: the signed-distance single-input fuzzy sliding-mode map as a five-layer
//!   network; [`sfsmnn`]: its on-line tuning by the chattering index ([`chatter`]);
//!   [`smc`], [`pid`]: baselines; all behind [`AxisController`].
//! * [`loops`]: velocity and azimuth loops and the wheel mixing `u_r = u_v + u_phi`,
//!   `u_l = u_v - u_phi`.
//! * [`follower`]: pure pursuit on a path or goal; [`teleop`]: `(v, w)` commands as
//!   references; [`nav`]: team navigation (local costmap, dynamic-window planner, safety
//!   layer, recoveries, right of way between teammates).
//! * [`tracking`]: the paper's tracking tasks on the simulator's dynamic model.

#![warn(missing_docs)]

pub mod chatter;
pub mod controller;
pub mod error;
pub mod follower;
pub mod fuzzy;
pub mod loops;
pub mod nav;
pub mod pid;
pub mod sfsmnn;
pub mod smc;
pub mod teleop;
#[cfg(feature = "scenario")]
pub mod tracking;
pub mod types;

pub use controller::{AxisController, ControllerConfig, ControllerKind};
pub use error::ControlError;
pub use follower::{FollowStatus, FollowerConfig, FollowerOutput, PathFollower};
pub use loops::{LoopSignals, VelocitySurface, WheelLoopConfig, WheelTorqueLoop};
pub use pid::{Pid, PidConfig};
pub use sfsmnn::{Sfsmnn, SfsmnnConfig};
pub use smc::{Smc, SmcConfig};
pub use teleop::TeleopReference;
pub use types::{check_pose, wrap_angle, Feedback, MotionReference, Pose2, WheelEffort};
