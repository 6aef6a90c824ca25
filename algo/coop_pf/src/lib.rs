//! Cooperative particle filters: PDPSO-PF, PSO-PF and a plain PF (ROS-free).
//!
//! A heterogeneous team (Tian et al., WSEAS Trans. Circuits and Systems 14, 2015; see
//! `shared/spec/coop-pf.md`): high-level robots know their pose and measure the range and
//! bearing of the others; each low-level robot, with odometry only, runs a particle filter
//! fed by those observations. The observation update is a plain SIR particle filter, a
//! PSO-PF (particle-swarm moves before weighting), or the paper's PDPSO-PF (several
//! sub-swarms with Lotka-Volterra population dynamics).
//!
//! - [`ParticleFilter`]: one robot's filter ([`FilterConfig`], [`Algorithm`]).
//! - [`Team`]: the multi-robot API by robot id, with input checks and divergence reports.
//!
//! Deterministic: all randomness comes from a seeded `ChaCha8Rng` passed in; stamps are
//! passed in, never read from a clock.

pub mod error;
pub mod filter;
pub mod motion;
pub mod observation;
pub mod pdpso;
pub mod population;
pub mod pose;
pub mod pso;
pub mod resample;
pub mod team;

pub use error::{CoopPfError, Result};
pub use filter::{
    Algorithm, DivergenceConfig, FilterConfig, Outcome, ParticleFilter, UpdateReport,
};
pub use motion::MotionNoise;
pub use observation::{Geometry, Measurement, Observation};
pub use pdpso::PdpsoConfig;
pub use pose::{wrap_angle, Pose2, PoseEstimate};
pub use pso::{PsoConfig, PsoWeighting};
pub use team::{RelativeObservation, Team, TeamConfig, TeamUpdate};
