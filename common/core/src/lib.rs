//! The foundation every multibot crate builds on, free of ROS and of the simulator:
//!
//! - [`angle`]: [`wrap_angle`] to (-pi, pi], the one convention of the stack;
//! - [`pose`]: [`Pose2`], a planar pose (x, y, theta) with composition and its inverse;
//! - [`grid`]: [`GridGeometry`], the size, resolution and origin of a row-major grid and
//!   its cell/world conversions;
//! - [`check`]: parameter checks (`name` first, then the value) returning [`Invalid`],
//!   which each crate's error type converts from;
//! - [`stats`]: [`MeanCi`], a mean over independent runs with its 95 % Student-t interval
//!   (and of paired differences), for the benches' run-to-run figures;
//! - [`time`]: [`History`] (a stamped history with a horizon) and [`Sequencer`] (stamp-ordered
//!   release with a delay); both take time as an argument and never read a clock.

pub mod angle;
pub mod check;
pub mod grid;
pub mod pose;
pub mod stats;
pub mod time;

pub use angle::{angle_diff, wrap_angle};
pub use check::Invalid;
pub use grid::GridGeometry;
pub use pose::Pose2;
pub use stats::MeanCi;
pub use time::{History, Sequencer};
