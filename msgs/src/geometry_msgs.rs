//! `geometry_msgs`: points, poses (with covariance), twists and transforms.

use crate::std_msgs::Header;
use crate::FixedArray;

ros_message! {
    /// `geometry_msgs/Point` (m).
    "geometry_msgs" / "Point" => pub struct Point {
        pub x: f64,
        pub y: f64,
        pub z: f64,
    }
}

ros_message! {
    /// `geometry_msgs/Vector3`.
    "geometry_msgs" / "Vector3" => pub struct Vector3 {
        pub x: f64,
        pub y: f64,
        pub z: f64,
    }
}

ros_message! {
    @nodefault
    /// `geometry_msgs/Quaternion`. `Default` is the identity (`w = 1`), as the `.msg`
    /// default values say and rclpy does.
    "geometry_msgs" / "Quaternion" => pub struct Quaternion {
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub w: f64,
    }
}

ros_message! {
    /// `geometry_msgs/Pose`.
    "geometry_msgs" / "Pose" => pub struct Pose {
        pub position: Point,
        pub orientation: Quaternion,
    }
}

ros_message! {
    /// `geometry_msgs/PoseStamped`.
    "geometry_msgs" / "PoseStamped" => pub struct PoseStamped {
        pub header: Header,
        pub pose: Pose,
    }
}

ros_message! {
    /// `geometry_msgs/PoseWithCovariance`: row-major 6x6 covariance over
    /// (x, y, z, rot x, rot y, rot z).
    "geometry_msgs" / "PoseWithCovariance" => pub struct PoseWithCovariance {
        pub pose: Pose,
        pub covariance: FixedArray<f64, 36>,
    }
}

ros_message! {
    /// `geometry_msgs/PoseWithCovarianceStamped`.
    "geometry_msgs" / "PoseWithCovarianceStamped" => pub struct PoseWithCovarianceStamped {
        pub header: Header,
        pub pose: PoseWithCovariance,
    }
}

ros_message! {
    /// `geometry_msgs/PoseArray`.
    "geometry_msgs" / "PoseArray" => pub struct PoseArray {
        pub header: Header,
        pub poses: Vec<Pose>,
    }
}

ros_message! {
    /// `geometry_msgs/Twist` (m/s, rad/s).
    "geometry_msgs" / "Twist" => pub struct Twist {
        pub linear: Vector3,
        pub angular: Vector3,
    }
}

ros_message! {
    /// `geometry_msgs/Accel` (m/s^2, rad/s^2).
    "geometry_msgs" / "Accel" => pub struct Accel {
        pub linear: Vector3,
        pub angular: Vector3,
    }
}

ros_message! {
    /// `geometry_msgs/TwistStamped`.
    "geometry_msgs" / "TwistStamped" => pub struct TwistStamped {
        pub header: Header,
        pub twist: Twist,
    }
}

ros_message! {
    /// `geometry_msgs/TwistWithCovariance`.
    "geometry_msgs" / "TwistWithCovariance" => pub struct TwistWithCovariance {
        pub twist: Twist,
        pub covariance: FixedArray<f64, 36>,
    }
}

ros_message! {
    /// `geometry_msgs/Transform`.
    "geometry_msgs" / "Transform" => pub struct Transform {
        pub translation: Vector3,
        pub rotation: Quaternion,
    }
}

ros_message! {
    /// `geometry_msgs/TransformStamped`: `header.frame_id` is the parent,
    /// `child_frame_id` the child (the transform maps child coordinates into the parent).
    "geometry_msgs" / "TransformStamped" => pub struct TransformStamped {
        pub header: Header,
        pub child_frame_id: String,
        pub transform: Transform,
    }
}

impl Default for Quaternion {
    fn default() -> Quaternion {
        Quaternion::identity()
    }
}

impl Quaternion {
    /// The identity rotation.
    pub const fn identity() -> Quaternion {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
    /// A rotation about z by `yaw` (rad).
    pub fn from_yaw(yaw: f64) -> Quaternion {
        let (s, c) = (0.5 * yaw).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }
    /// The yaw (rotation about z, rad, in (-pi, pi]) of this rotation.
    pub fn yaw(&self) -> f64 {
        let siny = 2.0 * (self.w * self.z + self.x * self.y);
        let cosy = 1.0 - 2.0 * (self.y * self.y + self.z * self.z);
        siny.atan2(cosy)
    }
}

impl Pose {
    /// A planar pose (x, y in m; yaw in rad).
    pub fn planar(x: f64, y: f64, yaw: f64) -> Pose {
        Pose {
            position: Point { x, y, z: 0.0 },
            orientation: Quaternion::from_yaw(yaw),
        }
    }
}
