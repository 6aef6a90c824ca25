//! The part of the standard `simulation_interfaces` that the simulator serves (no Jazzy wheel
//! exists: setup builds it from `msgs/ros/simulation_interfaces`, wire-compatible with the
//! released package).

use crate::geometry_msgs::{Accel, Pose, Twist};
use crate::std_msgs::Header;
use crate::std_srvs::EmptyMessage;

ros_message! {
    /// `simulation_interfaces/Result`: a call's outcome code and message.
    "simulation_interfaces" / "Result" => pub struct SimResult {
        pub result: u8,
        pub error_message: String,
    }
}
impl SimResult {
    pub const FEATURE_UNSUPPORTED: u8 = 0;
    pub const OK: u8 = 1;
    pub const NOT_FOUND: u8 = 2;
    pub const INCORRECT_STATE: u8 = 3;
    pub const OPERATION_FAILED: u8 = 4;

    /// `OK` with a message.
    pub fn ok(message: impl Into<String>) -> Self {
        Self {
            result: Self::OK,
            error_message: message.into(),
        }
    }

    /// `code` with the reason.
    pub fn failed(code: u8, message: impl Into<String>) -> Self {
        Self {
            result: code,
            error_message: message.into(),
        }
    }
}

ros_message! {
    /// `simulation_interfaces/SimulationState`.
    "simulation_interfaces" / "SimulationState" => pub struct SimulationState {
        pub state: u8,
    }
}
impl SimulationState {
    pub const STATE_STOPPED: u8 = 0;
    pub const STATE_PLAYING: u8 = 1;
    pub const STATE_PAUSED: u8 = 2;
    pub const STATE_QUITTING: u8 = 3;
    pub const STATE_NO_WORLD: u8 = 4;
    pub const STATE_LOADING_WORLD: u8 = 5;
}

ros_message! {
    /// `simulation_interfaces/EntityState`: ground-truth pose, twist and acceleration.
    "simulation_interfaces" / "EntityState" => pub struct EntityState {
        pub header: Header,
        pub pose: Pose,
        pub twist: Twist,
        pub acceleration: Accel,
    }
}

ros_message! {
    /// `simulation_interfaces/ResetSimulation` request.
    "simulation_interfaces" / "ResetSimulation_Request" => pub struct ResetSimulationRequest {
        pub scope: u8,
    }
}
impl ResetSimulationRequest {
    pub const SCOPE_DEFAULT: u8 = 0;
    pub const SCOPE_TIME: u8 = 1;
    pub const SCOPE_STATE: u8 = 2;
    pub const SCOPE_SPAWNED: u8 = 4;
    pub const SCOPE_ALL: u8 = 255;
}

/// The response of a service that answers with a `Result` only, with a constructor.
macro_rules! result_response {
    ($ros:literal, $name:ident, $doc:literal) => {
        ros_message! {
            #[doc = $doc]
            "simulation_interfaces" / $ros => pub struct $name {
                pub result: SimResult,
            }
        }
        impl From<SimResult> for $name {
            fn from(result: SimResult) -> Self {
                Self { result }
            }
        }
    };
}

result_response!(
    "ResetSimulation_Response",
    ResetSimulationResponse,
    "`simulation_interfaces/ResetSimulation` response."
);
result_response!(
    "StepSimulation_Response",
    StepSimulationResponse,
    "`simulation_interfaces/StepSimulation` response."
);
result_response!(
    "SetSimulationState_Response",
    SetSimulationStateResponse,
    "`simulation_interfaces/SetSimulationState` response (codes: [`set_simulation_state`])."
);
result_response!(
    "SetEntityState_Response",
    SetEntityStateResponse,
    "`simulation_interfaces/SetEntityState` response."
);

ros_service! {
    /// `simulation_interfaces/ResetSimulation`.
    "simulation_interfaces" / "ResetSimulation" => pub struct ResetSimulation(ResetSimulationRequest, ResetSimulationResponse);
}

ros_message! {
    /// `simulation_interfaces/StepSimulation` request (the file's default is 1 step).
    "simulation_interfaces" / "StepSimulation_Request" => pub struct StepSimulationRequest {
        pub steps: u64,
    }
}

ros_service! {
    /// `simulation_interfaces/StepSimulation`.
    "simulation_interfaces" / "StepSimulation" => pub struct StepSimulation(StepSimulationRequest, StepSimulationResponse);
}

ros_message! {
    /// `simulation_interfaces/GetSimulationState` response.
    "simulation_interfaces" / "GetSimulationState_Response" => pub struct GetSimulationStateResponse {
        pub state: SimulationState,
        pub result: SimResult,
    }
}

ros_service! {
    /// `simulation_interfaces/GetSimulationState`.
    "simulation_interfaces" / "GetSimulationState" => pub struct GetSimulationState(EmptyMessage, GetSimulationStateResponse);
}

ros_message! {
    /// `simulation_interfaces/SetSimulationState` request.
    "simulation_interfaces" / "SetSimulationState_Request" => pub struct SetSimulationStateRequest {
        pub state: SimulationState,
    }
}

/// `SetSimulationState`'s own result codes.
pub mod set_simulation_state {
    pub const ALREADY_IN_TARGET_STATE: u8 = 101;
    pub const STATE_TRANSITION_ERROR: u8 = 102;
    pub const INCORRECT_TRANSITION: u8 = 103;
}

ros_service! {
    /// `simulation_interfaces/SetSimulationState`.
    "simulation_interfaces" / "SetSimulationState" => pub struct SetSimulationState(SetSimulationStateRequest, SetSimulationStateResponse);
}

ros_message! {
    /// `simulation_interfaces/SetEntityState` request.
    "simulation_interfaces" / "SetEntityState_Request" => pub struct SetEntityStateRequest {
        pub name: String,
        pub state: EntityState,
    }
}

ros_service! {
    /// `simulation_interfaces/SetEntityState`.
    "simulation_interfaces" / "SetEntityState" => pub struct SetEntityState(SetEntityStateRequest, SetEntityStateResponse);
}
