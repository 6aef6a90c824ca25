//! Frontier exploration with Shannon and Renyi utilities on graph SLAM (ROS-free), after
//! Carrillo, Dames, Kumar and Castellanos (ICRA 2015).
//!
//! - [`Executive`]: when to plan, which action runs, failures, replanning, team
//!   deconfliction (shared by the in-process scenario and the ROS node).
//! - [`Planner`]: the facade (probability grid, pose estimate, SLAM nodes in; ranked
//!   [`Candidate`]s and a [`Status`] out; replanning, blacklist, next-best action).
//! - [`frontier`]: frontier cells and regions; [`costmap`]: inflated grid, A*, Dijkstra.
//! - [`entropy`]: Shannon, Renyi, pose entropy, optimality criteria; [`utility`]: the
//!   utilities; [`mod@predict`]: predicted covariance along a plan; [`sensor`]: ray casting.
//! - `scenario` (feature `scenario`): in-process exploration runs with the simulator and SLAM
//!   (the tests, `bench/`).

pub mod costmap;
pub mod entropy;
pub mod error;
pub mod executive;
pub mod frontier;
pub mod grid;
pub mod planner;
pub mod predict;
#[cfg(feature = "scenario")]
pub mod scenario;
pub mod sensor;
pub mod utility;

pub use costmap::{Costmap, CostmapConfig, DistanceField};
pub use entropy::{alpha_from_sigma, pose_entropy, renyi, renyi_gain, shannon, Optimality};
pub use error::{ExploreError, Result};
pub use executive::{deconflict, region_value, Action, Executive, ExecutiveConfig, Progress};
pub use frontier::{frontier_cells, frontier_regions, FrontierConfig, FrontierRegion};
pub use grid::{CellState, CellThresholds, ProbabilityGrid};
pub use planner::{
    Candidate, NodeEstimate, PlanResult, Planner, PlannerConfig, RobotEstimate, Status,
};
pub use predict::{predict, Prediction, PredictionConfig, SlamNode};
pub use sensor::SensorModel;
pub use utility::{CovarianceMode, Evaluation, SigmaMode, Utility};
