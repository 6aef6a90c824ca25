//! `rosgraph_msgs/Clock`.

use crate::builtin_interfaces::Time;

ros_message! {
    /// `rosgraph_msgs/Clock`, published on `/clock` by the simulator.
    "rosgraph_msgs" / "Clock" => pub struct Clock {
        pub clock: Time,
    }
}
