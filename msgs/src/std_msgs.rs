//! `std_msgs`: Header, Float64MultiArray and the parts it needs, ColorRGBA.

use crate::builtin_interfaces::Time;

ros_message! {
    /// `std_msgs/Header`.
    "std_msgs" / "Header" => pub struct Header {
        pub stamp: Time,
        pub frame_id: String,
    }
}

ros_message! {
    /// `std_msgs/MultiArrayDimension`.
    "std_msgs" / "MultiArrayDimension" => pub struct MultiArrayDimension {
        pub label: String,
        pub size: u32,
        pub stride: u32,
    }
}

ros_message! {
    /// `std_msgs/MultiArrayLayout`.
    "std_msgs" / "MultiArrayLayout" => pub struct MultiArrayLayout {
        pub dim: Vec<MultiArrayDimension>,
        pub data_offset: u32,
    }
}

ros_message! {
    /// `std_msgs/Float64MultiArray` (`wheel_effort` carries `[right, left]` in N m).
    "std_msgs" / "Float64MultiArray" => pub struct Float64MultiArray {
        pub layout: MultiArrayLayout,
        pub data: Vec<f64>,
    }
}

ros_message! {
    /// `std_msgs/ColorRGBA`, components in [0, 1].
    "std_msgs" / "ColorRGBA" => pub struct ColorRGBA {
        pub r: f32,
        pub g: f32,
        pub b: f32,
        pub a: f32,
    }
}

impl Header {
    /// A header with the given stamp and frame.
    pub fn new(stamp: Time, frame_id: impl Into<String>) -> Header {
        Header {
            stamp,
            frame_id: frame_id.into(),
        }
    }
}
