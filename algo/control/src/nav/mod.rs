//! Team navigation: the layer between a robot's global plan and its wheels, with teammates
//! around (`../shared/spec/navigation.md`; Nav2's local costmap, DWB, collision monitor and
//! recoveries, with a right-of-way rule between teammates).
//!
//! * [`costmap`]: the rolling local costmap (laser marking and clearing, the global map
//!   where the laser has not looked, teammates as discs) and its distance field;
//! * [`dwa`]: the dynamic-window local planner over that costmap;
//! * [`global`]: the global planner behind a user's goal (A* on the static map);
//! * [`safety`]: the safety layer on the raw laser points (stop, slowdown, approach);
//! * [`team`]: conflicts and right of way between teammates (ageing priority, waiting
//!   cycles broken, making way);
//! * [`navigator`]: all of it per control step, with the progress checker and the
//!   recoveries;
//! * [`harness`]: the navigators of a team on the simulator in process (tests, bench).

pub mod costmap;
pub mod dwa;
pub mod global;
#[cfg(feature = "scenario")]
pub mod harness;
pub mod navigator;
pub mod safety;
pub mod team;

pub use costmap::{LocalCostmap, LocalCostmapConfig, ScanPose, StaticMap};
pub use dwa::{LocalPlanner, LocalPlannerConfig, PlanOutcome, PlanRequest, Trajectory};
pub use global::{GlobalPlanError, GlobalPlannerConfig};
pub use navigator::{
    NavInput, NavOutput, NavStats, Navigator, NavigatorConfig, Recovery, RecoveryConfig,
};
pub use safety::{SafetyAction, SafetyConfig, SafetyLayer};
pub use team::{NavState, RightOfWay, TeamConfig, Teammate};
