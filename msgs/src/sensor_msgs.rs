//! `sensor_msgs`: LaserScan, JointState, CompressedImage (inside Marker).

use crate::std_msgs::Header;

ros_message! {
    /// `sensor_msgs/LaserScan`: angles in rad counter-clockwise, ranges in m
    /// (`inf` past `range_max`, NaN for an invalid return, per REP-117).
    "sensor_msgs" / "LaserScan" => pub struct LaserScan {
        pub header: Header,
        pub angle_min: f32,
        pub angle_max: f32,
        pub angle_increment: f32,
        pub time_increment: f32,
        pub scan_time: f32,
        pub range_min: f32,
        pub range_max: f32,
        pub ranges: Vec<f32>,
        pub intensities: Vec<f32>,
    }
}

ros_message! {
    /// `sensor_msgs/JointState`.
    "sensor_msgs" / "JointState" => pub struct JointState {
        pub header: Header,
        pub name: Vec<String>,
        pub position: Vec<f64>,
        pub velocity: Vec<f64>,
        pub effort: Vec<f64>,
    }
}

ros_message! {
    /// `sensor_msgs/CompressedImage`.
    "sensor_msgs" / "CompressedImage" => pub struct CompressedImage {
        pub header: Header,
        pub format: String,
        pub data: Vec<u8>,
    }
}
