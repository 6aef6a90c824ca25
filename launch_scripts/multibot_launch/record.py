"""Recording of the run's topics as a rosbag2 bag (mcap storage, format version 9) that ROS
tools read: raw rclpy subscriptions hand over the CDR bytes, which go into the bag unchanged
with their message definitions (rosbags' Jazzy type store, plus our multibot_msgs from the
.msg files, the source of truth) and the publishers' QoS (latched topics replay latched).
Topics are found in the graph as they appear; `exclude` patterns are skipped and
`subsample` patterns keep one message in N. The bag's time stamps are receive times (wall
clock, ns), as `ros2 bag record` writes them; messages carry simulated time in their headers."""
import time
from pathlib import Path

from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from .scenario import ROOT, matches_any

MSG_DIR = ROOT / "msgs" / "ros" / "multibot_msgs" / "msg"


def typestore():
    """Jazzy's standard types and ours (msgs/ros/multibot_msgs/msg/*.msg)."""
    ts = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), f"multibot_msgs/msg/{f.stem}"))
    ts.register(types)
    return ts


def bag_qos(profile):
    """A publisher's QoS as rosbag2 metadata (offered_qos_profiles)."""
    zero = QosTime(sec=0, nsec=0)
    return Qos(history=QosHistory.KEEP_LAST, depth=max(profile.depth, 1),
               reliability=QosReliability.BEST_EFFORT if profile.reliability == ReliabilityPolicy.BEST_EFFORT
               else QosReliability.RELIABLE,
               durability=QosDurability.TRANSIENT_LOCAL if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
               else QosDurability.VOLATILE,
               deadline=zero, lifespan=zero, liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=zero,
               avoid_ros_namespace_conventions=False)


class Recorder:
    def __init__(self, path, exclude=(), subsample=None, storage="mcap"):
        self.path = Path(path)
        self.exclude = list(exclude)
        self.subsample = dict(subsample or {})
        self.ts = typestore()
        self.storage = storage
        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        self.writer = Writer(self.path, version=9, storage_plugin=plugin)
        self.writer.open()
        self.connections = {}     # topic -> [connection, every, seen, written]
        self.skipped = {}         # topic -> reason
        self.closed = False

    def discover(self, obs):
        """Subscribes every new topic of the graph that is not excluded."""
        for topic, type_name in obs.topic_types().items():
            if topic in self.connections or topic in self.skipped:
                continue
            if matches_any(topic, self.exclude):
                self.skipped[topic] = "excluded"
                continue
            if type_name not in self.ts.types:
                self.skipped[topic] = f"type {type_name} unknown to the type store"
                continue
            qos = obs.qos_for(topic)
            if qos is None:   # no publisher (only subscribers) yet
                continue
            t = obs.topic(topic, type_name, qos)
            if t is None:
                self.skipped[topic] = f"type {type_name} not importable"
                continue
            if t.type_name != type_name:
                self.skipped[topic] = f"type {type_name} differs from {t.type_name}"
                continue
            conn = self.writer.add_connection(topic, type_name, typestore=self.ts,
                                              offered_qos_profiles=[bag_qos(qos)])
            every = next((n for p, n in self.subsample.items() if matches_any(topic, [p])), 1)
            self.connections[topic] = [conn, max(int(every), 1), 0, 0]
            t.raw.append(self._write)
            if t.last is not None:   # a latched message that arrived before the recorder joined
                self._write(t, t.last)

    def _write(self, topic, data):
        if self.closed:
            return
        c = self.connections[topic.name]
        c[2] += 1
        if (c[2] - 1) % c[1] == 0:
            self.writer.write(c[0], time.time_ns(), bytes(data))
            c[3] += 1

    def counts(self):
        return {t: c[3] for t, c in sorted(self.connections.items())}

    def close(self):
        if not self.closed:
            self.closed = True
            self.writer.close()
