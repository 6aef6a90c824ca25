"""Recording of the run's topics as a rosbag2 bag (mcap storage, format version 9) that ROS
tools read: raw rclpy subscriptions hand over the CDR bytes, which go into the bag unchanged
with their message definitions (rosbags' Jazzy type store, plus our multibot_msgs from the
.msg files, the source of truth) and the publishers' QoS (latched topics replay latched).
Topics are found in the graph as they appear; `exclude` patterns are skipped and
`subsample` patterns keep one message in N. The bag's time stamps are, with `time: sim` (the
default), simulated time, so that `ros2 bag play --clock` replays the time line the nodes ran
on as a clock for `use_sim_time` nodes: a message with a `std_msgs/Header` is logged at its
header stamp (the simulated time it was published at), any other at the last `/clock`
received before it (0 before the first). `ros2 bag record --use-sim-time` logs the clock at
receipt for all; the header stamp keeps the time line right when this recorder falls behind a
burst of reliable messages (the launcher's rclpy queue runs up to a few seconds late on a
loaded 2-core machine, which made odometry play seconds after the scans of its time; the
last `/clock` it took can lag as much, so it only guards against absurd stamps). A header
stamp more than 300 s before or 30 s after that clock (a node's bad stamp), or of 0 once the
clock is past its first second (a node that never set it; at the start, 0 is the simulator's
first step), is not trusted: the clock is used. With `time: wall`, receive times (wall clock, ns), as plain
`ros2 bag record` writes them. Messages carry simulated time in their headers either way."""
import struct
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


def clock_ns(data):
    """The time of a CDR rosgraph_msgs/Clock (ns), or None if it is not one."""
    if len(data) < 12 or data[1] not in (0, 1):
        return None
    sec, nsec = struct.unpack_from("<iI" if data[1] == 1 else ">iI", data, 4)
    return sec * 1_000_000_000 + nsec if nsec < 1_000_000_000 else None


def is_stamped(ts, type_name):
    """Whether messages of `type_name` start with a std_msgs/Header."""
    fields = ts.fielddefs[type_name][1]
    return bool(fields) and fields[0][1][1] == "std_msgs/msg/Header"


class SimStamps:
    """The simulated time line of the run for messages taken raw (the bag's log times, the
    live view's): a stamped message at its header stamp unless that is not trusted (see the
    module's doc), any other at the last `/clock` followed (`follow`)."""

    def __init__(self):
        self.clock = 0          # ns: the last /clock
        self.topic = None
        self.listeners = []     # called with each new clock (ns)

    def follow(self, obs, types=None):
        """Subscribes `/clock` once it is in the graph (call again until it is); `types`: the
        graph's topic types when the caller has just read them."""
        if self.topic is None and (types or obs.topic_types()).get("/clock") == "rosgraph_msgs/msg/Clock":
            qos = obs.qos_for("/clock")
            if qos is not None:
                self.topic = obs.topic("/clock", "rosgraph_msgs/msg/Clock", qos)
                if self.topic is not None:
                    self.topic.raw.insert(0, self._on_clock)

    def _on_clock(self, topic, data):
        t = clock_ns(bytes(data))
        if t is not None and t >= 0:
            self.clock = t
            for f in self.listeners:
                f(t)

    def stamp(self, data, stamped):
        """The log time (ns) of the CDR message `data`."""
        if stamped:
            t = clock_ns(data)   # a Header starts with the same Time as a Clock
            if t is not None and (t or self.clock < 1_000_000_000) and \
                    self.clock - 300_000_000_000 <= t <= self.clock + 30_000_000_000:
                return t
        return self.clock


class Recorder:
    def __init__(self, path, exclude=(), subsample=None, storage="mcap", time_source="sim", select=None):
        if time_source not in ("sim", "wall"):
            raise ValueError(f"time_source must be sim or wall, not {time_source!r}")
        self.path = Path(path)
        self.exclude = list(exclude)
        self.select = select      # topic -> bool: only these (None: all that are not excluded)
        self.subsample = dict(subsample or {})
        self.time_source = time_source
        self.stamps = SimStamps()   # time: sim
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
        types = obs.topic_types()
        if self.time_source == "sim":
            self.stamps.follow(obs, types)   # followed even when not recorded: it is the bag's time line
        for topic, type_name in types.items():
            if topic in self.connections or topic in self.skipped:
                continue
            if matches_any(topic, self.exclude) or (self.select is not None and not self.select(topic)):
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
            self.connections[topic] = [conn, max(int(every), 1), 0, 0, is_stamped(self.ts, type_name)]
            t.raw.append(self._write)
            if t.last is not None:   # a latched message that arrived before the recorder joined
                self._write(t, t.last)

    def _write(self, topic, data):
        if self.closed:
            return
        c = self.connections[topic.name]
        c[2] += 1
        if (c[2] - 1) % c[1] == 0:
            data = bytes(data)
            stamp = time.time_ns() if self.time_source == "wall" else self.stamps.stamp(data, c[4])
            self.writer.write(c[0], stamp, data)
            c[3] += 1

    def counts(self):
        return {t: c[3] for t, c in sorted(self.connections.items())}

    def close(self):
        if not self.closed:
            self.closed = True
            self.writer.close()
