//! Rust mirrors of every ROS 2 message and service type in the multibot interface contract.
//!
//! * Standard types (`builtin_interfaces`, `std_msgs`, `geometry_msgs`, `nav_msgs`,
//!   `sensor_msgs`, `visualization_msgs`, `rosgraph_msgs`, `tf2_msgs`, `std_srvs`) mirror the
//!   ROS 2 Jazzy definitions field for field; `simulation_interfaces` (the part the simulator
//!   serves) mirrors `msgs/ros/simulation_interfaces`, built like `tf2_msgs` (no Jazzy wheel).
//! * Our own types (`multibot_msgs`) mirror the `.msg`/`.srv` files in `msgs/ros/multibot_msgs`,
//!   which are the source of truth; `tests/msg_files.rs` fails when a mirror drifts from its file.
//!
//! Every message is a plain serde struct: CDR encoding is done by ros2-client/RustDDS, which
//! encodes serde structs in declaration order, so field order here *is* the wire format.
//! Each type carries a [`RosMessage`] descriptor (package, name, fields with their ROS IDL
//! types, in the same notation as rclpy's `get_fields_and_field_types()`), which the tests
//! compare against the `.msg` files and against rclpy.
//!
//! Conversions to and from nalgebra live in [`convert`], nowhere else.

#[macro_use]
mod macros;
mod fixed_array;

pub mod builtin_interfaces;
pub mod convert;
pub mod geometry_msgs;
pub mod multibot_msgs;
pub mod nav_msgs;
pub mod registry;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
pub mod simulation_interfaces;
pub mod std_msgs;
pub mod std_srvs;
pub mod tf2_msgs;
pub mod visualization_msgs;

pub use fixed_array::FixedArray;

/// One field of a message: its name and ROS IDL type in rclpy's notation
/// (`double`, `sequence<float>`, `double[36]`, `std_msgs/Header`, ...).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldDesc {
    /// Field name as in the `.msg` file.
    pub name: &'static str,
    /// Type in rclpy's `get_fields_and_field_types()` notation.
    pub ros_type: String,
}

/// A type that has a ROS IDL type name (primitives, sequences, arrays and messages).
pub trait RosType {
    /// The type in rclpy's `get_fields_and_field_types()` notation.
    fn ros_type() -> String;
}

/// A ROS message type mirrored in Rust.
pub trait RosMessage:
    ros2_client::Message
    + RosType
    + Clone
    + Default
    + std::fmt::Debug
    + PartialEq
    + Send
    + Sync
    + 'static
{
    /// ROS package, e.g. `geometry_msgs`.
    const PACKAGE: &'static str;
    /// Type name inside the package, e.g. `PoseStamped`.
    const NAME: &'static str;
    /// Fields in declaration (= wire) order.
    fn fields() -> Vec<FieldDesc>;
    /// `package/Name`, as `ros2 topic list -t` shows it (without the `msg/` infix).
    fn full_name() -> String {
        format!("{}/{}", Self::PACKAGE, Self::NAME)
    }
    /// The ros2-client type name used to create DDS topics.
    fn type_name() -> ros2_client::MessageTypeName {
        ros2_client::MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }
}

/// A ROS service type mirrored in Rust.
pub trait RosService: 'static {
    /// Request message.
    type Request: ros2_client::Message + Clone + std::fmt::Debug + Default + Send + Sync + 'static;
    /// Response message.
    type Response: ros2_client::Message + Clone + std::fmt::Debug + Default + Send + Sync + 'static;
    /// ROS package, e.g. `std_srvs`.
    const PACKAGE: &'static str;
    /// Service name inside the package, e.g. `Trigger`.
    const NAME: &'static str;
    /// Request fields (the CDR padding byte of an empty request is not listed).
    fn request_fields() -> Vec<FieldDesc>;
    /// Response fields.
    fn response_fields() -> Vec<FieldDesc>;
    /// The ros2-client service type name.
    fn type_name() -> ros2_client::ServiceTypeName {
        ros2_client::ServiceTypeName::new(Self::PACKAGE, Self::NAME)
    }
}

macro_rules! primitive_ros_type {
    ($($t:ty => $name:literal),* $(,)?) => {
        $(impl RosType for $t { fn ros_type() -> String { $name.to_string() } })*
    };
}
primitive_ros_type!(
    bool => "boolean", i8 => "int8", u8 => "uint8", i16 => "int16", u16 => "uint16",
    i32 => "int32", u32 => "uint32", i64 => "int64", u64 => "uint64",
    f32 => "float", f64 => "double", String => "string",
);

impl<T: RosType> RosType for Vec<T> {
    fn ros_type() -> String {
        format!("sequence<{}>", T::ros_type())
    }
}

impl<T: RosType, const N: usize> RosType for FixedArray<T, N> {
    fn ros_type() -> String {
        format!("{}[{}]", T::ros_type(), N)
    }
}
