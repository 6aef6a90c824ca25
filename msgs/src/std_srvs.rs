//! `std_srvs`: Empty, Trigger, SetBool.

use serde::{Deserialize, Serialize};

/// An empty request or response. On the wire an empty ROS 2 structure is one padding
/// byte (`structure_needs_at_least_one_member`), which this carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EmptyMessage {
    structure_needs_at_least_one_member: u8,
}
impl ros2_client::Message for EmptyMessage {}
impl crate::macros::Fields for EmptyMessage {
    fn fields() -> Vec<crate::FieldDesc> {
        Vec::new()
    }
}

ros_message! {
    /// `std_srvs/Trigger` response.
    "std_srvs" / "Trigger_Response" => pub struct TriggerResponse {
        pub success: bool,
        pub message: String,
    }
}

ros_message! {
    /// `std_srvs/SetBool` request.
    "std_srvs" / "SetBool_Request" => pub struct SetBoolRequest {
        pub data: bool,
    }
}

ros_message! {
    /// `std_srvs/SetBool` response.
    "std_srvs" / "SetBool_Response" => pub struct SetBoolResponse {
        pub success: bool,
        pub message: String,
    }
}

ros_service! {
    /// `std_srvs/Empty`.
    "std_srvs" / "Empty" => pub struct Empty(EmptyMessage, EmptyMessage);
}
ros_service! {
    /// `std_srvs/Trigger`.
    "std_srvs" / "Trigger" => pub struct Trigger(EmptyMessage, TriggerResponse);
}
ros_service! {
    /// `std_srvs/SetBool`.
    "std_srvs" / "SetBool" => pub struct SetBool(SetBoolRequest, SetBoolResponse);
}
