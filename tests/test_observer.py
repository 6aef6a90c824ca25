"""The launcher's observer serves every subscription fairly when its callbacks cannot keep
up (multibot_ros2/spin.py, Topic.DRAIN). In CI it once received nothing of robot3's topics
in a run while robot1's came through: a spin loop that shortened its last timeout made
rclpy's executor wait afresh, and serve the first subscriptions only."""
import math
import random
import threading
import time

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from multibot_launch.observer import Observer

TOPICS = [f"/starve/t{i}" for i in range(4)]


@pytest.mark.serial
def test_an_overloaded_observer_serves_every_topic(ros):
    qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    obs = Observer(ros.domain, name="observer_under_test")
    got = {t: 0 for t in TOPICS}

    # 1 ms a message: 1000 messages/s at most, of about 1200 offered. (Short callbacks and a
    # pass over all topics longer than the spin timeout: what starved the old loop.)
    def slow(topic, data):
        got[topic.name] += 1
        time.sleep(0.001)
    try:
        for t in TOPICS:
            obs.topic(t, "std_msgs/msg/String", qos).raw.append(slow)
        pubs = [ros.node.create_publisher(String, t, qos) for t in TOPICS]
        ros.wait_for(lambda: all(p.get_subscription_count() for p in pubs), what="the observer's subscriptions")
        stop = threading.Event()

        def publish():   # 300 Hz on each topic
            k = 0
            t = time.monotonic()
            while not stop.is_set():
                for p in pubs:
                    p.publish(String(data=f"m{k}"))
                k += 1
                t += 1 / 300
                time.sleep(max(0.0, t - time.monotonic()))
        th = threading.Thread(target=publish, daemon=True)
        th.start()
        t0 = time.monotonic()
        while time.monotonic() - t0 < 4.0:   # the launcher's own loop: spin 0.1 s, then its checks
            obs.spin(0.1)
        stop.set()
        th.join()
    finally:
        obs.close()
    total = sum(got.values())
    print(f"[test_observer] served {got} of about {4 * 300} each in 4 s")
    assert total > 1000, got   # it did work
    # Fair shares: each topic at least 0.8 of the even share. (Measured 0.97-1.03. The old spin
    # loop gave the last topic 0; a drain of 256 queued messages a callback gave the last two
    # 0.67: a long drain goes on taking what arrives meanwhile.)
    assert all(n > 0.8 * total / len(TOPICS) for n in got.values()), got


# --- what the launcher reads from CDR bytes (cdr.py), and the recorder's time stamps --------
def _odometry(rng):
    from nav_msgs.msg import Odometry
    o = Odometry()
    o.header.stamp.sec, o.header.stamp.nanosec = rng.randint(0, 10**6), rng.randint(0, 999_999_999)
    o.header.frame_id = "m" * rng.randint(0, 9)      # every alignment of what follows
    o.child_frame_id = "b" * rng.randint(0, 9)
    o.pose.pose.position.x, o.pose.pose.position.y = rng.uniform(-50, 50), rng.uniform(-50, 50)
    a = rng.uniform(-math.pi, math.pi)
    o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(a / 2), math.cos(a / 2)
    o.pose.covariance[0] = 7.0
    return o, a


def test_the_fields_read_from_cdr_bytes_are_rclpys():
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    from multibot_launch import cdr
    rng = random.Random(5)
    for _ in range(300):
        o, yaw = _odometry(rng)
        t = o.header.stamp.sec + o.header.stamp.nanosec * 1e-9
        p = o.pose.pose.position
        data = serialize_message(o)
        got = cdr.odometry(data)
        assert got[:3] == (t, p.x, p.y) and abs(math.remainder(got[3] - yaw, 2 * math.pi)) < 1e-9, (got, t, p, yaw)
        pc = PoseWithCovarianceStamped(header=o.header)
        pc.pose.pose = o.pose.pose
        assert cdr.pose_with_covariance_stamped(serialize_message(pc)) == (t, p.x, p.y)
        c = Clock()
        c.clock = o.header.stamp
        assert cdr.clock(serialize_message(c)) == t
        # Cut short anywhere (or a bad encapsulation): None, never an exception or garbage (a
        # message cut after its pose, where the covariances are, still has the right pose).
        cut = [cdr.odometry(data[:n]) for n in range(len(data))]
        assert all(c is None or c == got for c in cut) and cut[len(data) - 8 * 78 - 1] is None and cut[len(data) - 8 * 78] == got
        assert cdr.odometry(b"\x07" + data[1:]) is None
    # A big-endian message reads the same.
    import struct
    be = b"\x00\x00\x00\x00" + struct.pack(">iI", 3, 500_000_000) + struct.pack(">I", 4) + b"map\x00" + \
        struct.pack(">7d", 1.5, -2.5, 0.0, 0.0, 0.0, 0.0, 1.0)
    assert cdr.pose_with_covariance_stamped(be) == (3.5, 1.5, -2.5)


def test_the_recorder_logs_a_message_at_its_header_stamp_unless_absurd(tmp_path):
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from rclpy.serialization import serialize_message
    from rosbags.rosbag2 import Reader
    from rosgraph_msgs.msg import Clock

    from multibot_launch.record import Recorder

    class T:   # what the recorder's handlers get: the observer's Topic (its name)
        name = "/p"
    rec = Recorder(tmp_path / "bag")
    conn = rec.writer.add_connection("/p", "geometry_msgs/msg/PoseWithCovarianceStamped", typestore=rec.ts)
    rec.connections["/p"] = [conn, 1, 0, 0, True]

    def at(clock_s, stamp_s):
        c = Clock()
        c.clock.sec, c.clock.nanosec = int(clock_s), round(clock_s % 1 * 1e9)
        rec.stamps._on_clock(None, serialize_message(c))
        m = PoseWithCovarianceStamped()
        m.header.stamp.sec, m.header.stamp.nanosec = int(stamp_s), round(stamp_s % 1 * 1e9)
        rec._write(T, serialize_message(m))
    cases = [(0.03, 0.0, 0.0),        # the simulator's first step: 0 is a real time
             (5.0, 0.0, 5.0),         # later, 0 is a stamp never set: the clock
             (5.0, 4.9, 4.9),         # a late message keeps its own time
             (5.0, 3.0, 3.0),
             (5.0, 40.0, 5.0),        # far ahead of the clock: the clock
             (400.0, 50.0, 400.0),    # far behind: the clock
             (400.0, 390.0, 390.0)]
    for clock_s, stamp_s, _ in cases:
        at(clock_s, stamp_s)
    rec.close()
    with Reader(tmp_path / "bag") as r:
        got = [t for _, t, _ in r.messages()]
    assert got == sorted(round(want * 1e9) for _, _, want in cases), got   # (a bag reads in time order)
