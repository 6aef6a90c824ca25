//! `visualization_msgs`: Marker, MarkerArray (and Marker's parts).

use crate::builtin_interfaces::Duration;
use crate::geometry_msgs::{Point, Pose, Vector3};
use crate::sensor_msgs::CompressedImage;
use crate::std_msgs::{ColorRGBA, Header};

ros_message! {
    /// `visualization_msgs/UVCoordinate`.
    "visualization_msgs" / "UVCoordinate" => pub struct UVCoordinate {
        pub u: f32,
        pub v: f32,
    }
}

ros_message! {
    /// `visualization_msgs/MeshFile`.
    "visualization_msgs" / "MeshFile" => pub struct MeshFile {
        pub filename: String,
        pub data: Vec<u8>,
    }
}

ros_message! {
    /// `visualization_msgs/Marker` (Jazzy layout).
    "visualization_msgs" / "Marker" => pub struct Marker {
        pub header: Header,
        pub ns: String,
        pub id: i32,
        pub r#type: i32,
        pub action: i32,
        pub pose: Pose,
        pub scale: Vector3,
        pub color: ColorRGBA,
        pub lifetime: Duration,
        pub frame_locked: bool,
        pub points: Vec<Point>,
        pub colors: Vec<ColorRGBA>,
        pub texture_resource: String,
        pub texture: CompressedImage,
        pub uv_coordinates: Vec<UVCoordinate>,
        pub text: String,
        pub mesh_resource: String,
        pub mesh_file: MeshFile,
        pub mesh_use_embedded_materials: bool,
    }
}

impl Marker {
    pub const ARROW: i32 = 0;
    pub const CUBE: i32 = 1;
    pub const SPHERE: i32 = 2;
    pub const CYLINDER: i32 = 3;
    pub const LINE_STRIP: i32 = 4;
    pub const LINE_LIST: i32 = 5;
    pub const CUBE_LIST: i32 = 6;
    pub const SPHERE_LIST: i32 = 7;
    pub const POINTS: i32 = 8;
    pub const TEXT_VIEW_FACING: i32 = 9;
    pub const MESH_RESOURCE: i32 = 10;
    pub const TRIANGLE_LIST: i32 = 11;
    pub const ARROW_STRIP: i32 = 12;
    pub const ADD: i32 = 0;
    pub const MODIFY: i32 = 0;
    pub const DELETE: i32 = 2;
    pub const DELETEALL: i32 = 3;
}

impl Marker {
    /// An ADD marker at the identity pose with a uniform `scale` (m) and a colour; set
    /// `points`, `pose` or `text` on the result as the type needs.
    pub fn uniform(
        header: Header,
        ns: &str,
        id: i32,
        kind: i32,
        scale: f64,
        color: ColorRGBA,
    ) -> Marker {
        Marker {
            header,
            ns: ns.into(),
            id,
            r#type: kind,
            action: Marker::ADD,
            pose: Pose::planar(0.0, 0.0, 0.0),
            scale: Vector3 {
                x: scale,
                y: scale,
                z: scale,
            },
            color,
            ..Marker::default()
        }
    }
}

ros_message! {
    /// `visualization_msgs/MarkerArray`.
    "visualization_msgs" / "MarkerArray" => pub struct MarkerArray {
        pub markers: Vec<Marker>,
    }
}
