"""`ros2 bag info|play` on rosbags (rosbag2 has no wheel here): bags written by our recorder
or by `ros2 bag record` (mcap or sqlite3). `play` publishes the recorded CDR bytes unchanged,
each topic with its recorded QoS (latched topics replay latched), at the recorded pace times
`--rate`, and with `--clock` publishes /clock from the bag's time line, as rosbag2 does."""
import time
from pathlib import Path

from rosbags.rosbag2 import Reader


def info(path):
    with Reader(path) as r:
        dur = (r.end_time - r.start_time) * 1e-9 if r.message_count else 0.0
        files = sorted(f for f in Path(path).iterdir() if f.suffix in (".mcap", ".db3"))
        storage = "mcap" if any(f.suffix == ".mcap" for f in files) else "sqlite3"
        lines = [f"Files:             {', '.join(f.name for f in files)}",
                 f"Bag size:          {sum(f.stat().st_size for f in files) / 1024:.1f} KiB",
                 f"Storage id:        {storage}",
                 f"Duration:          {dur:.3f}s",
                 f"Start:             {r.start_time * 1e-9:.3f}",
                 f"End:               {r.end_time * 1e-9:.3f}",
                 f"Messages:          {r.message_count}"]
        for i, c in enumerate(sorted(r.connections, key=lambda c: c.topic)):
            pre = "Topic information: " if i == 0 else " " * 19
            lines.append(f"{pre}Topic: {c.topic} | Type: {c.msgtype} | Count: {c.msgcount} | "
                         f"Serialization Format: {c.ext.serialization_format}")
        return "\n".join(lines)


def _qos(conn):
    """The first recorded QoS profile of a connection (rosbags parses them into `Qos`)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosbags.interfaces import QosDurability, QosReliability
    q = QoSProfile(depth=10)
    profiles = conn.ext.offered_qos_profiles
    if profiles:
        if profiles[0].reliability == QosReliability.BEST_EFFORT:
            q.reliability = ReliabilityPolicy.BEST_EFFORT
        if profiles[0].durability == QosDurability.TRANSIENT_LOCAL:
            q.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return q


def play(node, spin, path, rate=1.0, clock_hz=0.0, topics=None, delay=0.5, log=print):
    """Publishes the bag; returns {topic: messages published}."""
    from rosgraph_msgs.msg import Clock
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from . import interfaces
    counts = {}
    with Reader(path) as r:
        conns = [c for c in r.connections if not topics or c.topic in topics]
        pubs = {}
        for c in conns:
            try:
                cls = interfaces.interface_class(c.msgtype)
            except (ImportError, AttributeError, LookupError):
                log(f"[bag] skipping {c.topic}: type {c.msgtype} not available")
                continue
            pubs[c.id] = (c.topic, node.create_publisher(cls, c.topic, _qos(c)))
        clock = node.create_publisher(Clock, "/clock", QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)) \
            if clock_hz > 0 else None
        spin(delay)  # let subscribers match (rosbag2's --delay)
        t0_bag, t0 = r.start_time, time.monotonic()
        next_clock = 0.0
        for conn, stamp, data in r.messages(connections=[c for c in conns if c.id in pubs]):
            due = (stamp - t0_bag) * 1e-9 / rate
            while True:  # until the message is due, publishing /clock on its ticks
                now = time.monotonic() - t0
                if clock is not None and now >= next_clock:
                    clock.publish(Clock(clock=_time(t0_bag + int(now * rate * 1e9))))
                    next_clock += 1.0 / clock_hz
                if now >= due:
                    break
                spin(min(due, next_clock) - now if clock is not None else due - now)
            topic, pub = pubs[conn.id]
            pub.publish(bytes(data))
            counts[topic] = counts.get(topic, 0) + 1
        spin(0.3)
    return counts


def _time(ns):
    from builtin_interfaces.msg import Time
    return Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))
