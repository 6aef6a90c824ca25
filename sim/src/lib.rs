//! The multibot simulator as a library (ROS-free): worlds, differential-drive robots, sensors
//! with noise, the adversarial game arena. The simulator node (`nodes/sim`) wraps it; tests,
//! benchmarks and training use it in-process. Deterministic given a seed; time is passed in.

pub use multibot_grid as grid;

pub mod drive;
pub mod dynamics;
/// The game arena's rules live in `multibot-game` (shared with the learners); re-exported here.
pub use multibot_game as game;
pub mod odometry;
pub mod sensors;

mod workers;
pub mod world;

pub use world::{Landmark, World, WorldError};
pub mod sim;
