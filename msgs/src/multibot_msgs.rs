//! `multibot_msgs`: our own messages and services. The `.msg`/`.srv` files in
//! `msgs/ros/multibot_msgs` are the source of truth; `tests/msg_files.rs` checks these
//! mirrors (fields, types and constants) against them.

use crate::builtin_interfaces::Time;
use crate::geometry_msgs::{Point, Vector3};
use crate::std_msgs::Header;

ros_message! {
    /// `multibot_msgs/LandmarkBearing`: one bearing to a known landmark.
    "multibot_msgs" / "LandmarkBearing" => pub struct LandmarkBearing {
        pub id: String,
        pub map_position: Point,
        pub bearing: f64,
        pub noise_model: u8,
        pub bearing_error: f64,
    }
}
impl LandmarkBearing {
    pub const NOISE_GAUSSIAN: u8 = 0;
    pub const NOISE_UNIFORM: u8 = 1;
}

ros_message! {
    /// `multibot_msgs/LandmarkBearings`: all bearings of one camera frame (topic `landmarks`).
    "multibot_msgs" / "LandmarkBearings" => pub struct LandmarkBearings {
        pub header: Header,
        pub bearings: Vec<LandmarkBearing>,
    }
}

ros_message! {
    /// `multibot_msgs/RelativeObservation`: range and bearing from one robot to another.
    "multibot_msgs" / "RelativeObservation" => pub struct RelativeObservation {
        pub observer: String,
        pub target: String,
        pub range: f64,
        pub bearing: f64,
        pub range_stddev: f64,
        pub bearing_stddev: f64,
    }
}

ros_message! {
    /// `multibot_msgs/RelativeObservations` (topic `relative`).
    "multibot_msgs" / "RelativeObservations" => pub struct RelativeObservations {
        pub header: Header,
        pub observations: Vec<RelativeObservation>,
    }
}

ros_message! {
    /// `multibot_msgs/GameState` (topic `/game/state`).
    "multibot_msgs" / "GameState" => pub struct GameState {
        pub header: Header,
        pub trial: u32,
        pub trial_time: f64,
        pub goal_center: Point,
        pub goal_radius: f64,
        pub attacker_position: Point,
        pub attacker_velocity: Vector3,
        pub defender_position: Point,
        pub defender_velocity: Vector3,
        pub outcome: u8,
        pub attacker_reward: f64,
        pub defender_reward: f64,
    }
}
impl GameState {
    pub const OUTCOME_RUNNING: u8 = 0;
    pub const OUTCOME_ATTACKER_SCORED: u8 = 1;
    pub const OUTCOME_TIMEOUT: u8 = 2;
}

ros_message! {
    /// `multibot_msgs/Collision` (topic `/sim/collisions`): a robot stopped by an obstacle.
    "multibot_msgs" / "Collision" => pub struct Collision {
        pub header: Header,
        pub robot: String,
        pub obstacle: u8,
        pub other_robot: String,
        pub position: Point,
        pub duration: f64,
    }
}
impl Collision {
    pub const OBSTACLE_WALL: u8 = 0;
    pub const OBSTACLE_ROBOT: u8 = 1;
}

ros_message! {
    /// `multibot_msgs/NavigationStatus` (topic `nav/status`): a robot's local navigation.
    "multibot_msgs" / "NavigationStatus" => pub struct NavigationStatus {
        pub header: Header,
        pub robot: String,
        pub state: u8,
        pub other: String,
        pub message: String,
        pub pose: crate::geometry_msgs::Pose,
        pub radius: f64,
        pub speed: f64,
        pub yaw_rate: f64,
        pub priority: f64,
        pub path_ahead: Vec<Point>,
        pub trajectory: Vec<Point>,
        pub recoveries: u32,
        pub yields: u32,
        pub safety_stops: u32,
        pub distance: f64,
        pub stalled: f64,
        pub longest_stall: f64,
    }
}
impl NavigationStatus {
    pub const STATE_IDLE: u8 = 0;
    pub const STATE_FOLLOWING: u8 = 1;
    pub const STATE_YIELDING: u8 = 2;
    pub const STATE_MAKING_WAY: u8 = 3;
    pub const STATE_RECOVERING: u8 = 4;
    pub const STATE_BLOCKED: u8 = 5;
    pub const STATE_ARRIVED: u8 = 6;
}

ros_message! {
    /// `multibot_msgs/PoseGraph` (topic `slam/pose_graph`): nodes with marginals, edges.
    "multibot_msgs" / "PoseGraph" => pub struct PoseGraph {
        pub header: Header,
        pub nodes: Vec<crate::geometry_msgs::PoseWithCovariance>,
        pub node_stamps: Vec<f64>,
        pub edge_from: Vec<u32>,
        pub edge_to: Vec<u32>,
        pub edge_kind: Vec<u8>,
        pub edge_weight: Vec<f64>,
    }
}
impl PoseGraph {
    pub const EDGE_ODOMETRY: u8 = 0;
    pub const EDGE_LOOP_CLOSURE: u8 = 1;
}

ros_message! {
    /// `multibot_msgs/LearningStats` (topic `/game/stats`).
    "multibot_msgs" / "LearningStats" => pub struct LearningStats {
        pub header: Header,
        pub agent: String,
        pub role: String,
        pub learner: String,
        pub trials: u32,
        pub updates: u64,
        pub winning_share: f64,
        pub mean_discounted_reward: f64,
        pub most_probable_action_share: f64,
        pub policy: Vec<f64>,
        pub delta_w: f64,
        pub delta_l: f64,
    }
}

ros_message! {
    /// `multibot_msgs/FrontierCandidate`: one exploration goal and its utility terms.
    "multibot_msgs" / "FrontierCandidate" => pub struct FrontierCandidate {
        pub goal: Point,
        pub frontier_cells: u32,
        pub path_length: f64,
        pub information_gain: f64,
        pub sigma: f64,
        pub alpha: f64,
        pub utility: f64,
        pub reachable: bool,
    }
}

ros_message! {
    /// `multibot_msgs/ExplorationStatus` (topic `exploration/status`).
    "multibot_msgs" / "ExplorationStatus" => pub struct ExplorationStatus {
        pub header: Header,
        pub state: u8,
        pub message: String,
        pub utility: String,
        pub explored_share: f64,
        pub candidates: Vec<FrontierCandidate>,
        pub selected: i32,
    }
}
impl ExplorationStatus {
    pub const STATE_WAITING_FOR_MAP: u8 = 0;
    pub const STATE_EXPLORING: u8 = 1;
    pub const STATE_DONE: u8 = 2;
    pub const STATE_NO_REACHABLE_FRONTIER: u8 = 3;
    pub const STATE_ERROR: u8 = 4;
}

ros_message! {
    /// `multibot_msgs/Teleport` request.
    "multibot_msgs" / "Teleport_Request" => pub struct TeleportRequest {
        pub robot: String,
        pub x: f64,
        pub y: f64,
        pub yaw: f64,
    }
}
ros_message! {
    /// Response of `Teleport`, `Reset`: success and a reason.
    "multibot_msgs" / "Teleport_Response" => pub struct TeleportResponse {
        pub success: bool,
        pub message: String,
    }
}
ros_service! {
    /// `multibot_msgs/Teleport`: move a robot (refused inside walls or robots).
    "multibot_msgs" / "Teleport" => pub struct Teleport(TeleportRequest, TeleportResponse);
}

ros_message! {
    /// `multibot_msgs/Reset` request: empty `robot` resets the world.
    "multibot_msgs" / "Reset_Request" => pub struct ResetRequest {
        pub robot: String,
    }
}
ros_message! {
    /// `multibot_msgs/Reset` response.
    "multibot_msgs" / "Reset_Response" => pub struct ResetResponse {
        pub success: bool,
        pub message: String,
    }
}
ros_service! {
    /// `multibot_msgs/Reset`.
    "multibot_msgs" / "Reset" => pub struct Reset(ResetRequest, ResetResponse);
}

ros_message! {
    /// `multibot_msgs/Step` request.
    "multibot_msgs" / "Step_Request" => pub struct StepRequest {
        pub steps: u32,
    }
}
ros_message! {
    /// `multibot_msgs/Step` response.
    "multibot_msgs" / "Step_Response" => pub struct StepResponse {
        pub success: bool,
        pub message: String,
        pub sim_time: Time,
    }
}
ros_service! {
    /// `multibot_msgs/Step`: advance a paused simulation.
    "multibot_msgs" / "Step" => pub struct Step(StepRequest, StepResponse);
}

ros_message! {
    /// `multibot_msgs/SaveMap` request.
    "multibot_msgs" / "SaveMap_Request" => pub struct SaveMapRequest {
        pub path: String,
    }
}
ros_message! {
    /// `multibot_msgs/SaveMap` response.
    "multibot_msgs" / "SaveMap_Response" => pub struct SaveMapResponse {
        pub success: bool,
        pub message: String,
        pub yaml_path: String,
    }
}
ros_service! {
    /// `multibot_msgs/SaveMap`: write the map as PGM + YAML.
    "multibot_msgs" / "SaveMap" => pub struct SaveMap(SaveMapRequest, SaveMapResponse);
}

/// Constants declared in the `.msg` files, as (message, name, value) for the file check.
pub fn constants() -> Vec<(&'static str, &'static str, i64)> {
    vec![
        (
            "LandmarkBearing",
            "NOISE_GAUSSIAN",
            LandmarkBearing::NOISE_GAUSSIAN as i64,
        ),
        (
            "LandmarkBearing",
            "NOISE_UNIFORM",
            LandmarkBearing::NOISE_UNIFORM as i64,
        ),
        (
            "GameState",
            "OUTCOME_RUNNING",
            GameState::OUTCOME_RUNNING as i64,
        ),
        (
            "GameState",
            "OUTCOME_ATTACKER_SCORED",
            GameState::OUTCOME_ATTACKER_SCORED as i64,
        ),
        (
            "GameState",
            "OUTCOME_TIMEOUT",
            GameState::OUTCOME_TIMEOUT as i64,
        ),
        (
            "Collision",
            "OBSTACLE_WALL",
            Collision::OBSTACLE_WALL as i64,
        ),
        (
            "Collision",
            "OBSTACLE_ROBOT",
            Collision::OBSTACLE_ROBOT as i64,
        ),
        (
            "NavigationStatus",
            "STATE_IDLE",
            NavigationStatus::STATE_IDLE as i64,
        ),
        (
            "NavigationStatus",
            "STATE_FOLLOWING",
            NavigationStatus::STATE_FOLLOWING as i64,
        ),
        (
            "NavigationStatus",
            "STATE_YIELDING",
            NavigationStatus::STATE_YIELDING as i64,
        ),
        (
            "NavigationStatus",
            "STATE_MAKING_WAY",
            NavigationStatus::STATE_MAKING_WAY as i64,
        ),
        (
            "NavigationStatus",
            "STATE_RECOVERING",
            NavigationStatus::STATE_RECOVERING as i64,
        ),
        (
            "NavigationStatus",
            "STATE_BLOCKED",
            NavigationStatus::STATE_BLOCKED as i64,
        ),
        (
            "NavigationStatus",
            "STATE_ARRIVED",
            NavigationStatus::STATE_ARRIVED as i64,
        ),
        (
            "PoseGraph",
            "EDGE_ODOMETRY",
            PoseGraph::EDGE_ODOMETRY as i64,
        ),
        (
            "PoseGraph",
            "EDGE_LOOP_CLOSURE",
            PoseGraph::EDGE_LOOP_CLOSURE as i64,
        ),
        (
            "ExplorationStatus",
            "STATE_WAITING_FOR_MAP",
            ExplorationStatus::STATE_WAITING_FOR_MAP as i64,
        ),
        (
            "ExplorationStatus",
            "STATE_EXPLORING",
            ExplorationStatus::STATE_EXPLORING as i64,
        ),
        (
            "ExplorationStatus",
            "STATE_DONE",
            ExplorationStatus::STATE_DONE as i64,
        ),
        (
            "ExplorationStatus",
            "STATE_NO_REACHABLE_FRONTIER",
            ExplorationStatus::STATE_NO_REACHABLE_FRONTIER as i64,
        ),
        (
            "ExplorationStatus",
            "STATE_ERROR",
            ExplorationStatus::STATE_ERROR as i64,
        ),
    ]
}
