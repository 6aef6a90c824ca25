//! `nav_msgs`: Odometry, OccupancyGrid, MapMetaData, Path.

use crate::builtin_interfaces::Time;
use crate::geometry_msgs::{Pose, PoseStamped, PoseWithCovariance, TwistWithCovariance};
use crate::std_msgs::Header;

ros_message! {
    /// `nav_msgs/Odometry`: pose in `header.frame_id`, twist in `child_frame_id`.
    "nav_msgs" / "Odometry" => pub struct Odometry {
        pub header: Header,
        pub child_frame_id: String,
        pub pose: PoseWithCovariance,
        pub twist: TwistWithCovariance,
    }
}

ros_message! {
    /// `nav_msgs/MapMetaData`: resolution in m/cell; `origin` is the pose of cell (0, 0)'s corner.
    "nav_msgs" / "MapMetaData" => pub struct MapMetaData {
        pub map_load_time: Time,
        pub resolution: f32,
        pub width: u32,
        pub height: u32,
        pub origin: Pose,
    }
}

ros_message! {
    /// `nav_msgs/OccupancyGrid`: row-major, row 0 at the origin; -1 unknown, 0..100 occupancy.
    "nav_msgs" / "OccupancyGrid" => pub struct OccupancyGrid {
        pub header: Header,
        pub info: MapMetaData,
        pub data: Vec<i8>,
    }
}

ros_message! {
    /// `nav_msgs/Path`.
    "nav_msgs" / "Path" => pub struct Path {
        pub header: Header,
        pub poses: Vec<PoseStamped>,
    }
}
