//! 2D graph SLAM: scan matching, pose graph with marginals, loop closure, occupancy grids
//! (ROS-free).
//!
//! - [`Slam`]: the facade (odometry and scans in; poses with covariance, graph, map out).
//! - [`PoseGraph`]: SE(2) pose graph, sparse Levenberg-Marquardt with robust kernels
//!   ([`PoseGraph::optimize`]), rotation-first (LAGO) initialisation
//!   ([`PoseGraph::initialize_rotation_first`]), marginal covariances ([`PoseGraph::marginal`]); also the
//!   planner's covariance predictor.
//! - [`match_scan`]: point-to-line ICP with covariance; [`verify_closure`]: loop-closure test.
//! - [`OccupancyGrid`]: log-odds map, map_server save/load; [`merge_maps`]: team map fusion
//!   with known start poses.
//! - [`g2o`] files and [`manhattan()`] test graphs; `scenario` (feature `scenario`):
//!   simulator runs for the tests and `bench/`.

pub mod error;
pub mod graph;
pub mod incremental;
mod init;
pub mod optimize;
pub mod se2;
mod sparse;

pub use error::{Result, SlamError};
pub use graph::{Edge, EdgeKind, NodeId, OdometryNoiseModel, PointEdge, PointId, PoseGraph, Prior};
pub use incremental::{
    BatchReason, Incremental, IncrementalConfig, IncrementalStart, UpdateReport,
};
pub use init::{InitReport, SolveReport, Start};
pub use optimize::{OptimizeReport, OptimizerConfig, RobustKernel, StopReason};
pub use se2::Se2;
pub mod g2o;
pub mod manhattan;
pub use g2o::{
    parse_g2o, parse_graph, read_g2o, read_graph, to_g2o, to_isam, to_toro, write_g2o, write_graph,
    Format, G2oGraph,
};
pub use manhattan::{manhattan, rms_error, ManhattanConfig, ManhattanGraph};
pub mod icp;
pub mod scan;
pub use icp::{match_scan, IcpConfig, MatchResult, Reference};
pub use scan::{scan_points, thin, KeyScan, ScanGeometry};
pub mod merge;
pub use merge::{
    merge_maps, merge_maps_within, union_extent, MapLayer, MergedMap, MAX_MERGED_CELLS,
};
pub mod occupancy;
pub use occupancy::{MapConfig, OccupancyGrid, Trinary};
pub mod loop_closure;
mod persist;
pub mod slam;
pub use loop_closure::{verify_closure, LoopClosureConfig, Rejection, Verdict};
pub use slam::{ClosureReport, OdometryReport, PoseEstimate, ScanReport, Slam, SlamConfig};
#[cfg(feature = "scenario")]
pub mod scenario;
pub mod sync;
pub use sync::{GateCounts, OdometryGate, Released};
pub mod walk;
pub use walk::CellWalk;
