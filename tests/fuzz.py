"""Bad input for the reliability tests (tests/test_reliability.py): for every message type a
node subscribes, a deterministic cycle of malformed, out-of-range and non-finite messages
(NaN/inf fields, wrong array sizes, empty and absurd frame ids, stamps at zero and in the
far future and past, huge values), byte-level garbage (truncated and corrupted CDR, a huge
length prefix, random bytes, the CDR bytes of other message types; published pre-serialized
through rclpy), a flood helper that publishes them at a fixed rate per topic while spinning
the test's executor, and `Intruder`, a participant that publishes other types on the same
topic names."""
import math
import random
import time

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist, TwistStamped
from geometry_msgs.msg import PoseWithCovariance
from multibot_msgs.msg import (GameState, LandmarkBearing, LandmarkBearings, PoseGraph, RelativeObservation,
                               RelativeObservations)
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.serialization import serialize_message
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Float64MultiArray, String

NAN, INF = float("nan"), float("inf")
# Non-finite, huge, tiny and signed-zero values; the finite ones are what a corrupted sensor
# or a unit bug would send.
NASTY = [NAN, INF, -INF, 1e300, -1e300, 1e18, -1e18, 5e-324, -0.0, 1e9, NAN, 3.0]
# (sec, nanosec): zero, far future, far past, out-of-range nanoseconds, a plain one.
STAMPS = [(0, 0), (2**31 - 1, 999_999_999), (-2**31, 0), (12, 2**32 - 1), (-1, 5), (1_000_000_000, 0), (5, 0)]
FRAMES = ["", "x" * 4096, "robot1/odom", "/", "\u00e9\u00e8\u2603", "robot9/base_link", " "]


def nasty(k):
    return NASTY[k % len(NASTY)]


def header(h, k, frame=None):
    h.stamp.sec, h.stamp.nanosec = STAMPS[k % len(STAMPS)]
    h.frame_id = FRAMES[k % len(FRAMES)] if frame is None else frame
    return h


def _pose(p, k):
    p.position.x, p.position.y, p.position.z = nasty(k), nasty(k + 3), nasty(k + 5)
    q = [(nasty(k + 1), 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), (1e300, 1e300, 1e300, 1e300),
         (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, NAN, NAN), (0.0, 0.0, 0.7, -0.7)][k % 6]
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = q


def odometry(k):
    m = Odometry()
    header(m.header, k)
    m.child_frame_id = FRAMES[(k + 2) % len(FRAMES)]
    _pose(m.pose.pose, k)
    m.pose.covariance = [nasty(k + i) for i in range(36)]
    m.twist.twist.linear.x, m.twist.twist.angular.z = nasty(k + 2), nasty(k + 4)
    return m


def twist_stamped(k):
    m = TwistStamped()
    header(m.header, k)
    m.twist.linear.x, m.twist.linear.y, m.twist.angular.z = nasty(k), nasty(k + 1), nasty(k + 2)
    return m


def twist(k):
    return twist_stamped(k).twist


def float_array(k):
    m = Float64MultiArray()
    m.data = [[], [nasty(k)], [nasty(k), nasty(k + 1), nasty(k + 2)], [nasty(k), nasty(k + 1)],
              [1e300, -1e300], [0.0] * 1000][k % 6]
    return m


def laser_scan(k):
    m = LaserScan()
    header(m.header, k)
    # Angles that do not fit the ranges' length, a zero or non-finite increment, reversed
    # limits, NaN/inf/negative ranges, huge arrays.
    n = [360, 0, 1, 100, 20000, 360, 7][k % 7]
    m.angle_min = [-math.pi, NAN, INF, 0.0, -1e30, 3.0, -math.pi][k % 7]
    m.angle_max = [math.pi, 0.0, -math.pi, 0.0, 1e30, -3.0, math.pi][k % 7]
    m.angle_increment = [2 * math.pi / 100, 0.0, NAN, -0.01, 1e-30, INF, 2 * math.pi / 360][k % 7]
    m.range_min, m.range_max = [(0.0, 10.0), (NAN, NAN), (5.0, 1.0), (-1.0, INF), (0.0, 1e30)][k % 5]
    m.ranges = [[NAN, INF, -INF, -1.0, 1e30, 0.0, 2.0][(i + k) % 7] for i in range(n)]
    m.intensities = [1.0] * (n // 2)
    return m


def landmarks(k):
    m = LandmarkBearings()
    header(m.header, k)
    for j in range(k % 4):
        b = LandmarkBearing(id=["", "L1", "x" * 1000, "L1"][j], bearing=nasty(k + j), noise_model=(k * 7 + j) % 256,
                            bearing_error=nasty(k + j + 1))
        b.map_position.x, b.map_position.y = nasty(k + j + 2), nasty(k + j + 3)
        m.bearings.append(b)
    if k % 9 == 8:
        m.bearings = [LandmarkBearing(id="L1", bearing=0.1 * i) for i in range(3000)]  # a huge frame
    return m


def relative(k, observer="robot1", targets=("robot2", "robot9", "")):
    m = RelativeObservations()
    header(m.header, k)
    for j, t in enumerate(targets):
        m.observations.append(RelativeObservation(observer=[observer, "", "robot7"][(k + j) % 3], target=t,
                                                  range=nasty(k + j), bearing=nasty(k + j + 1),
                                                  range_stddev=nasty(k + j + 2), bearing_stddev=nasty(k + j + 3)))
    return m


def pose_stamped(k):
    m = PoseStamped()
    header(m.header, k, frame=["", "map", "robot1/odom", "x" * 4096][k % 4])
    _pose(m.pose, k)
    return m


def pose_with_covariance(k):
    m = PoseWithCovarianceStamped()
    header(m.header, k, frame=["", "map", "robot1/odom"][k % 3])
    _pose(m.pose.pose, k)
    m.pose.covariance = [nasty(k + i) for i in range(36)]
    return m


def path(k):
    m = Path()
    header(m.header, k, frame=["", "map", "robot1/odom"][k % 3])
    n = [0, 1, 2, 50, 5000][k % 5]
    for i in range(n):
        p = PoseStamped()
        p.header.frame_id = "map"
        p.pose.position.x, p.pose.position.y = (nasty(k + i) if i % 3 == 0 else 0.1 * i), 1.0
        m.poses.append(p)
    return m


def game_state(k):
    m = GameState()
    header(m.header, k, frame="map")
    m.trial = [0, 2**32 - 1, 7, 0][k % 4]
    m.trial_time = nasty(k)
    m.goal_radius = nasty(k + 1)
    for p in (m.goal_center, m.attacker_position, m.defender_position):
        p.x, p.y = nasty(k + 2), nasty(k + 3)
    for v in (m.attacker_velocity, m.defender_velocity):
        v.x, v.y = nasty(k + 4), nasty(k + 5)
    m.outcome = [0, 1, 2, 255, 0, 3][k % 6]
    m.attacker_reward, m.defender_reward = nasty(k + 6), nasty(k + 7)
    return m


def occupancy_grid(k):
    """Maps whose header disagrees with their data (short, long, empty), absurd sizes,
    resolutions and origins (NaN, 1 km away, 1e300), values outside -1..100."""
    m = OccupancyGrid()
    header(m.header, k, frame=["map", "", "robot1/odom", "map"][k % 4])
    w, h = [(10, 10), (0, 0), (3, 5), (100000, 100000), (20, 20), (1, 1)][k % 6]
    m.info.width, m.info.height = w, h
    m.info.resolution = [0.05, 0.0, -0.1, NAN, 1e-9, 1e6][k % 6]
    m.info.origin.position.x, m.info.origin.position.y = [(0.0, 0.0), (NAN, 0.0), (1000.0, -1000.0),
                                                          (1e300, 1e300), (INF, 0.0), (-3.0, 2.0)][k % 6]
    m.info.origin.orientation.w = [1.0, 0.0, NAN][k % 3]
    n = [w * h, w * h - 7, w * h + 3, 0, 400, 1][k % 6] if w * h < 10**6 else [0, 400, 1000][k % 3]
    m.data = [[-1, 0, 100, 50, 127, -128, -2][(i + k) % 7] for i in range(max(n, 0))]
    return m


def pose_graph(k):
    """Pose graphs with mismatched array lengths, edges to nodes that do not exist, NaN
    poses and covariances, out-of-range edge kinds, huge node counts."""
    m = PoseGraph()
    header(m.header, k, frame=["map", "", "robot1/odom"][k % 3])
    n = [0, 1, 5, 500][k % 4]
    for i in range(n):
        p = PoseWithCovariance()
        _pose(p.pose, k + i) if i % 2 == 0 else setattr(p.pose.orientation, "w", 1.0)
        p.covariance = [nasty(k + i + j) if (i + j) % 5 == 0 else 0.01 * (j in (0, 7, 35)) for j in range(36)]
        m.nodes.append(p)
    m.node_stamps = [nasty(k + i) for i in range([n, n - 1, n + 4, 0][k % 4] if n else 3)]
    e = [0, 2, 7, 3000][k % 4]
    m.edge_from = [(i * 7 + k) % max(n + 3, 1) for i in range(e)]
    m.edge_to = [(i * 11 + k) % max(n + 5, 1) for i in range([e, e - 1, e + 2, e][k % 4] if e else 0)]
    m.edge_kind = [[0, 1, 7, 255][(i + k) % 4] for i in range(e)]
    m.edge_weight = [nasty(k + i) for i in range(e)]
    return m


def string(k):
    return String(data=["", "x" * 10000, "\u00e9\u2603", "robot1"][k % 4])


GENERATORS = {
    String: string,
    Odometry: odometry, TwistStamped: twist_stamped, Twist: twist, Float64MultiArray: float_array,
    LaserScan: laser_scan, LandmarkBearings: landmarks, RelativeObservations: relative,
    PoseStamped: pose_stamped, PoseWithCovarianceStamped: pose_with_covariance, Path: path, GameState: game_state,
    OccupancyGrid: occupancy_grid, PoseGraph: pose_graph,
}


def garbage(msg_type, k, rng):
    """Byte-level garbage for a topic of `msg_type`: a valid message's CDR bytes truncated,
    with corrupted bytes (sequence lengths included), a huge length prefix, random bytes, or
    the bytes of a message of another type (what a publisher of the wrong type would send,
    had DDS matched it: DDS matches by type name, so a real wrong-type publisher never
    reaches the node; see `Intruder`)."""
    raw = serialize_message(GENERATORS[msg_type](k) if k % 2 else msg_type())
    head, body = raw[:4], raw[4:]  # the encapsulation header stays valid: rmw refuses others
    kind = k % 6
    if kind == 0:
        return head + body[: rng.randrange(0, max(1, len(body)))]
    if kind == 1:
        b = bytearray(body)
        for _ in range(len(b) // 16 + 1 if b else 0):
            b[rng.randrange(len(b))] = rng.randrange(256)
        return head + bytes(b)
    if kind == 2:  # after a stamp (8 bytes): a string or sequence length of 2^31 - 1
        return head + body[:8] + b"\xff\xff\xff\x7f" + body[12:44]
    if kind == 3:
        return head + bytes(rng.randrange(256) for _ in range(rng.randrange(0, 300)))
    if kind == 4:
        return head + b"\xff" * rng.randrange(0, 64)
    others = [t for t in GENERATORS if t is not msg_type]
    return serialize_message(GENERATORS[others[k % len(others)]](k))


# Types without strings or sequences: Fast DDS refuses to write a payload longer than their
# fixed serialized size.
FIXED_SIZE = (Twist,)


def pool(msg_type, n=84, raw_share=0.25, seed=1):
    """`n` bad messages for `msg_type`, about `raw_share` of them byte-level garbage, all as
    CDR bytes (precomputed and pre-serialized: building and serializing a 5000-pose path per
    message would cap the rate; rclpy publishes bytes as they are)."""
    rng = random.Random(seed)
    out = [garbage(msg_type, k, rng) if rng.random() < raw_share else serialize_message(GENERATORS[msg_type](k))
           for k in range(n)]
    if msg_type in FIXED_SIZE:
        size = len(serialize_message(msg_type()))
        out = [m[:size] for m in out]
    return out


def flood(ros, targets, seconds=3.0, rate=200.0):
    """Publishes bad messages on every (publisher, msg_type) in `targets`, each at `rate` Hz
    for `seconds`, cycling through `pool(msg_type)`; spins the test's executor in between.
    Returns how many were published per target and the achieved rate per target."""
    pools = [pool(t, seed=i + 1) for i, (_, t) in enumerate(targets)]
    sent = 0
    t0 = time.monotonic()
    period = 1.0 / rate
    while True:
        now = time.monotonic()
        if now - t0 >= seconds:
            break
        due = int((now - t0) / period) + 1
        while sent < due:
            for (pub, _), msgs in zip(targets, pools):
                pub.publish(msgs[sent % len(msgs)])
            sent += 1
        ros.executor.spin_once(timeout_sec=0)
        time.sleep(max(0.0, t0 + sent * period - time.monotonic()))
    return sent, sent / (time.monotonic() - t0)


class Intruder:
    """A second rclpy participant in the test's domain that publishes DIFFERENT types on the
    node's topic names (rclpy allows it; DDS then refuses to match the endpoints, since the
    type names differ). Its publishers go into `flood` beside the test's own."""

    def __init__(self, domain):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("intruder", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.pubs = []

    def publisher(self, msg_type, topic, qos):
        p = self.node.create_publisher(msg_type, topic, qos)
        self.pubs.append((p, msg_type))
        return p

    def matched(self):
        return [p.get_subscription_count() for p, _ in self.pubs]

    def close(self):
        import rclpy
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
