//! The list of every mirrored message and service, for generic tools (the message probe,
//! the descriptor dump, the `.msg` file check).

use crate::{FieldDesc, RosMessage, RosService};

/// Calls `$callback!` with the paths of every mirrored message type, comma-separated.
#[macro_export]
macro_rules! for_each_message {
    ($callback:ident) => {
        $callback!(
            $crate::builtin_interfaces::Time,
            $crate::builtin_interfaces::Duration,
            $crate::std_msgs::Header,
            $crate::std_msgs::MultiArrayDimension,
            $crate::std_msgs::MultiArrayLayout,
            $crate::std_msgs::Float64MultiArray,
            $crate::std_msgs::ColorRGBA,
            $crate::geometry_msgs::Point,
            $crate::geometry_msgs::Vector3,
            $crate::geometry_msgs::Quaternion,
            $crate::geometry_msgs::Pose,
            $crate::geometry_msgs::PoseStamped,
            $crate::geometry_msgs::PoseWithCovariance,
            $crate::geometry_msgs::PoseWithCovarianceStamped,
            $crate::geometry_msgs::PoseArray,
            $crate::geometry_msgs::Twist,
            $crate::geometry_msgs::TwistStamped,
            $crate::geometry_msgs::TwistWithCovariance,
            $crate::geometry_msgs::Accel,
            $crate::geometry_msgs::Transform,
            $crate::geometry_msgs::TransformStamped,
            $crate::nav_msgs::Odometry,
            $crate::nav_msgs::MapMetaData,
            $crate::nav_msgs::OccupancyGrid,
            $crate::nav_msgs::Path,
            $crate::sensor_msgs::LaserScan,
            $crate::sensor_msgs::JointState,
            $crate::sensor_msgs::CompressedImage,
            $crate::visualization_msgs::UVCoordinate,
            $crate::visualization_msgs::MeshFile,
            $crate::visualization_msgs::Marker,
            $crate::visualization_msgs::MarkerArray,
            $crate::rosgraph_msgs::Clock,
            $crate::tf2_msgs::TFMessage,
            $crate::simulation_interfaces::SimResult,
            $crate::simulation_interfaces::SimulationState,
            $crate::simulation_interfaces::EntityState,
            $crate::multibot_msgs::LandmarkBearing,
            $crate::multibot_msgs::LandmarkBearings,
            $crate::multibot_msgs::RelativeObservation,
            $crate::multibot_msgs::RelativeObservations,
            $crate::multibot_msgs::GameState,
            $crate::multibot_msgs::Collision,
            $crate::multibot_msgs::NavigationStatus,
            $crate::multibot_msgs::PoseGraph,
            $crate::multibot_msgs::LearningStats,
            $crate::multibot_msgs::FrontierCandidate,
            $crate::multibot_msgs::ExplorationStatus
        )
    };
}

/// Calls `$callback!` with the paths of every mirrored service type.
#[macro_export]
macro_rules! for_each_service {
    ($callback:ident) => {
        $callback!(
            $crate::std_srvs::Empty,
            $crate::std_srvs::Trigger,
            $crate::std_srvs::SetBool,
            $crate::multibot_msgs::Teleport,
            $crate::multibot_msgs::Reset,
            $crate::multibot_msgs::Step,
            $crate::multibot_msgs::SaveMap,
            $crate::simulation_interfaces::ResetSimulation,
            $crate::simulation_interfaces::StepSimulation,
            $crate::simulation_interfaces::GetSimulationState,
            $crate::simulation_interfaces::SetSimulationState,
            $crate::simulation_interfaces::SetEntityState
        )
    };
}

/// Name and fields of one message type.
#[derive(Debug, Clone)]
pub struct MessageDesc {
    /// `package/Name`.
    pub full_name: String,
    /// Fields in wire order.
    pub fields: Vec<FieldDesc>,
}

/// Name and request/response fields of one service type.
#[derive(Debug, Clone)]
pub struct ServiceDesc {
    /// `package/Name`.
    pub full_name: String,
    /// Request fields.
    pub request: Vec<FieldDesc>,
    /// Response fields.
    pub response: Vec<FieldDesc>,
}

fn message_desc<M: RosMessage>() -> MessageDesc {
    MessageDesc {
        full_name: M::full_name(),
        fields: M::fields(),
    }
}

fn service_desc<S: RosService>() -> ServiceDesc {
    ServiceDesc {
        full_name: format!("{}/{}", S::PACKAGE, S::NAME),
        request: S::request_fields(),
        response: S::response_fields(),
    }
}

/// Descriptors of every mirrored message.
pub fn messages() -> Vec<MessageDesc> {
    macro_rules! collect {
        ($($t:path),*) => { vec![$(message_desc::<$t>()),*] };
    }
    for_each_message!(collect)
}

/// Descriptors of every mirrored service.
pub fn services() -> Vec<ServiceDesc> {
    macro_rules! collect {
        ($($t:path),*) => { vec![$(service_desc::<$t>()),*] };
    }
    for_each_service!(collect)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_fields_named() {
        let msgs = messages();
        let mut names: Vec<_> = msgs.iter().map(|m| m.full_name.clone()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), msgs.len());
        let marker = msgs
            .iter()
            .find(|m| m.full_name == "visualization_msgs/Marker")
            .unwrap();
        assert_eq!(marker.fields[3].name, "type");
        let pwc = msgs
            .iter()
            .find(|m| m.full_name == "geometry_msgs/PoseWithCovariance")
            .unwrap();
        assert_eq!(pwc.fields[1].ros_type, "double[36]");
        let grid = msgs
            .iter()
            .find(|m| m.full_name == "nav_msgs/OccupancyGrid")
            .unwrap();
        assert_eq!(grid.fields[2].ros_type, "sequence<int8>");
        assert!(services()
            .iter()
            .any(|s| s.full_name == "std_srvs/Trigger" && s.request.is_empty()));
    }
}
