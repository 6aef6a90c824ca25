//! GraWoLF attacker and defender learning on the adversarial game arena (ROS-free).
//!
//! Bowling and Veloso, "Simultaneous Adversarial Multi-Robot Learning" (IJCAI 2003), on
//! `multibot_game`: hashed tile coding of a rotation-invariant 7-dimensional state
//! ([`tiles`], [`state`]), a Gibbs policy ([`policy`]), the GraWoLF actor-critic with the
//! WoLF variable rate ([`grawolf`]), agents that decide every 0.1 s through the actuation
//! latency ([`agent`]), in-process training and evaluation ([`session`]), exact-resume
//! checkpoints ([`checkpoint`]) and the matrix-game check of WoLF ([`matrix`]).

pub mod agent;
pub mod checkpoint;
pub mod error;
pub mod grawolf;
pub mod matrix;
pub mod policy;
pub mod session;
pub mod state;
pub mod tiles;
mod trace;

pub use agent::{Agent, AgentConfig, AgentStats, Brain, MotionModel};
pub use checkpoint::load_policy;
pub use error::{LearningError, Result};
pub use grawolf::{GraWoLF, GraWoLFConfig, RateMode};
pub use session::{challenge, evaluate, Evaluation, Progress, RunStats, Session, SessionConfig};
pub use tiles::{TileCoder, TileConfig};
