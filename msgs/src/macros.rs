/// Declares a message struct mirroring a ROS `.msg`, with serde derives, the
/// [`RosMessage`](crate::RosMessage) descriptor and ros2-client's `Message` marker.
///
/// Constants of the `.msg` go in an ordinary `impl` block beside it. `@nodefault` leaves
/// `Default` to a hand-written impl (for `.msg` default values such as Quaternion's `w = 1`).
macro_rules! ros_message {
    (
        $(#[$meta:meta])*
        $pkg:literal / $ros:literal => pub struct $name:ident {
            $( $(#[$fmeta:meta])* pub $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        ros_message! {
            @nodefault
            $(#[$meta])*
            #[derive(Default)]
            $pkg / $ros => pub struct $name { $( $(#[$fmeta])* pub $field : $ty ),* }
        }
    };
    (
        @nodefault
        $(#[$meta:meta])*
        $pkg:literal / $ros:literal => pub struct $name:ident {
            $( $(#[$fmeta:meta])* pub $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty ),*
        }
        impl $crate::RosType for $name {
            fn ros_type() -> String {
                concat!($pkg, "/", $ros).to_string()
            }
        }
        impl $crate::RosMessage for $name {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $ros;
            fn fields() -> Vec<$crate::FieldDesc> {
                vec![$($crate::FieldDesc {
                    name: $crate::macros::strip_raw(stringify!($field)),
                    ros_type: <$ty as $crate::RosType>::ros_type(),
                }),*]
            }
        }
        impl ros2_client::Message for $name {}
    };
}

/// Declares a service from its request and response messages.
macro_rules! ros_service {
    ($(#[$meta:meta])* $pkg:literal / $ros:literal => pub struct $name:ident($req:ty, $resp:ty);) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        pub struct $name;
        impl $crate::RosService for $name {
            type Request = $req;
            type Response = $resp;
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $ros;
            fn request_fields() -> Vec<$crate::FieldDesc> {
                <$req as $crate::macros::Fields>::fields()
            }
            fn response_fields() -> Vec<$crate::FieldDesc> {
                <$resp as $crate::macros::Fields>::fields()
            }
        }
    };
}

/// Field list of a service half (a message, or the empty placeholder).
pub trait Fields {
    fn fields() -> Vec<crate::FieldDesc>;
}
impl<T: crate::RosMessage> Fields for T {
    fn fields() -> Vec<crate::FieldDesc> {
        T::fields()
    }
}

/// `r#type` -> `type`.
pub const fn strip_raw(name: &'static str) -> &'static str {
    match name.as_bytes() {
        [b'r', b'#', rest @ ..] => match std::str::from_utf8(rest) {
            Ok(s) => s,
            Err(_) => name,
        },
        _ => name,
    }
}
