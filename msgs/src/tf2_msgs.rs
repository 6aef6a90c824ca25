//! `tf2_msgs/TFMessage` (no Jazzy wheel exists: setup builds it from `msgs/ros/tf2_msgs`).

use crate::geometry_msgs::TransformStamped;

ros_message! {
    /// `tf2_msgs/TFMessage`, on `/tf` and `/tf_static`.
    "tf2_msgs" / "TFMessage" => pub struct TFMessage {
        pub transforms: Vec<TransformStamped>,
    }
}
