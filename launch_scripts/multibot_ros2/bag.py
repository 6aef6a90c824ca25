"""`ros2 bag info|play|record` on rosbags (rosbag2 has no wheel here): bags written by our
recorder or by `ros2 bag record` (mcap or sqlite3). `record` is the launcher's recorder
(multibot_launch/record.py: raw CDR, message definitions, offered QoS) on the topics chosen as
rosbag2 chooses them. `play` publishes the recorded CDR bytes unchanged,
each topic with its recorded QoS (latched topics replay latched), at the recorded pace times
`--rate`, and with `--clock` publishes /clock from the bag's time line, as rosbag2 does."""
import os
import re
import signal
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


def record(topics=(), all_topics=False, regex=None, exclude_regex=None, output=None, storage="mcap",
           use_sim_time=False, include_hidden=False, log=print):
    """Records until SIGINT/SIGTERM; returns {topic: messages written}. Topics as rosbag2's
    `record` selects them: those named, `-a` every one, `-e` those a regex matches (search),
    minus `-x` ones; hidden names (a token starting with '_') only with --include-hidden-topics.
    New topics are taken as they appear. Log times: receipt in wall time, or with
    --use-sim-time simulated time (a message's header stamp, else the last /clock)."""
    from multibot_launch.observer import Observer
    from multibot_launch.record import Recorder
    if not (topics or all_topics or regex):
        raise SystemExit("error: give topics, -a or -e REGEX")
    try:
        inc = re.compile(regex) if regex else None
        exc = re.compile(exclude_regex) if exclude_regex else None
    except re.error as e:
        raise SystemExit(f"error: bad regular expression: {e}") from None
    if storage not in ("mcap", "sqlite3"):
        raise SystemExit(f"error: storage {storage!r}: mcap or sqlite3")
    out = Path(output or time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S"))
    if out.exists():
        raise SystemExit(f"error: output folder '{out}' already exists")

    def wanted(t):
        hidden = any(part.startswith("_") for part in t.split("/"))
        chosen = t in topics or ((all_topics or (inc is not None and inc.search(t))) and
                                 (include_hidden or not hidden))
        return bool(chosen) and not (exc is not None and exc.search(t))
    obs = Observer(int(os.environ.get("ROS_DOMAIN_ID", "0")), name=f"_ros2bag_record_{os.getpid()}")
    rec = Recorder(out, storage=storage, time_source="sim" if use_sim_time else "wall", select=wanted)
    stop = []
    old = {s: signal.signal(s, lambda *_: stop.append(1)) for s in (signal.SIGINT, signal.SIGTERM)}
    announced = set()
    try:
        log(f"Recording to '{out}' ({storage}, {'simulated' if use_sim_time else 'wall'} time)", flush=True)
        next_scan = 0.0
        while not stop:
            if time.monotonic() >= next_scan:  # the graph, once a second (rosbag2's discovery period)
                rec.discover(obs)
                for t in sorted(set(rec.connections) - announced):
                    log(f"Subscribed to topic '{t}'", flush=True)
                    announced.add(t)
                next_scan = time.monotonic() + 1.0
            obs.spin(0.1)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        rec.close()
        obs.close()
    counts = rec.counts()
    log(f"Recording stopped: {sum(counts.values())} messages on {len(counts)} topics in '{out}'", flush=True)
    return counts
