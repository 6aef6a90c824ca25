//! tf broadcasters: dynamic transforms on `/tf`, static ones on `/tf_static` (latched; the
//! whole static tree is republished in one message whenever it changes, as tf2_ros does).

use std::collections::BTreeMap;

use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::geometry_msgs::TransformStamped;
use multibot_msgs::std_msgs::Header;
use multibot_msgs::tf2_msgs::TFMessage;
use nalgebra::Isometry2;
use ros2_client::Publisher;

/// A transform from a planar isometry: `parent_from_child` maps child coordinates into the
/// parent frame.
pub fn transform_stamped(
    stamp: Time,
    parent: &str,
    child: &str,
    parent_from_child: &Isometry2<f64>,
) -> TransformStamped {
    TransformStamped {
        header: Header::new(stamp, parent),
        child_frame_id: child.to_string(),
        transform: parent_from_child.into(),
    }
}

/// Publishes on `/tf`.
pub struct TfBroadcaster {
    publisher: Publisher<TFMessage>,
}

impl TfBroadcaster {
    pub(crate) fn new(publisher: Publisher<TFMessage>) -> Self {
        TfBroadcaster { publisher }
    }

    /// The `/tf` publisher (for acknowledgement waits and matched-subscription counts).
    pub fn publisher(&self) -> &Publisher<TFMessage> {
        &self.publisher
    }

    /// Sends transforms; a failed write is logged, not returned (tf is refreshed continuously).
    pub fn send(&self, transforms: Vec<TransformStamped>) {
        if let Err(e) = self.publisher.publish(TFMessage { transforms }) {
            log::warn!("tf: publish failed: {e:?}");
        }
    }
}

/// Publishes on `/tf_static`.
pub struct StaticTfBroadcaster {
    publisher: Publisher<TFMessage>,
    tree: BTreeMap<String, TransformStamped>,
}

impl StaticTfBroadcaster {
    pub(crate) fn new(publisher: Publisher<TFMessage>) -> Self {
        StaticTfBroadcaster {
            publisher,
            tree: BTreeMap::new(),
        }
    }

    /// Adds or replaces transforms (keyed by child frame) and republishes the whole set.
    pub fn send(&mut self, transforms: Vec<TransformStamped>) {
        for t in transforms {
            self.tree.insert(t.child_frame_id.clone(), t);
        }
        let all: Vec<_> = self.tree.values().cloned().collect();
        if let Err(e) = self.publisher.publish(TFMessage { transforms: all }) {
            log::warn!("tf_static: publish failed: {e:?}");
        }
    }
}
