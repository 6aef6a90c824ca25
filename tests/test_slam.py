"""The SLAM node over DDS: a robot driven round a loop in the office world (the controller
node following a path, on ground truth so that only SLAM is judged); the map's balanced
accuracy against /sim/world exceeds a stated bound, the final slam/pose error is far below
odometry's, the pose graph carries marginals, the map is saved on request and at shutdown;
bad scans are warned about."""
import math
import time

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from multibot_msgs.msg import PoseGraph
from multibot_msgs.srv import SaveMap
from nav_msgs.msg import OccupancyGrid, Odometry, Path
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

from conftest import LATCHED, output

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
START = (3.0, 8.0)
LOOP = [START, (7.45, 8.0), (7.45, 6.0), (9.4, 5.0), (9.4, 2.45), (10.7, 2.45), (13.3, 3.0), (13.3, 6.0),
        (12.65, 8.0), (7.45, 8.0), (3.6, 8.0)]  # ends 0.6 m short of the start: a path must not end where it begins


def stamp(h):
    return round(h.stamp.sec + h.stamp.nanosec * 1e-9, 3)


def balanced_accuracy(est, truth):
    """BAC over the ground-truth cells the SLAM map classifies (free < 25, occupied > 65)."""
    hits = {"free": [0, 0], "occ": [0, 0]}
    r, (ox, oy) = est.info.resolution, (est.info.origin.position.x, est.info.origin.position.y)
    tr, (tx, ty) = truth.info.resolution, (truth.info.origin.position.x, truth.info.origin.position.y)
    for j in range(est.info.height):
        for i in range(est.info.width):
            v = est.data[j * est.info.width + i]
            if v < 0:
                continue
            x, y = ox + (i + 0.5) * r, oy + (j + 0.5) * r
            ti, tj = int((x - tx) / tr), int((y - ty) / tr)
            if not (0 <= ti < truth.info.width and 0 <= tj < truth.info.height):
                continue
            t = truth.data[tj * truth.info.width + ti]
            if t < 0:
                continue
            k = "occ" if t > 50 else "free"
            hits[k][1] += 1
            hits[k][0] += (v > 65) if k == "occ" else (v < 25)
    return 0.5 * (hits["free"][0] / max(hits["free"][1], 1) + hits["occ"][0] / max(hits["occ"][1], 1)), hits


def plan_through(world, waypoints, clearance=0.3):
    """A* (8-connected) on the ground-truth grid inflated by `clearance`, through the
    waypoints; a point every ~0.25 m."""
    import heapq
    w, h, r = world.info.width, world.info.height, world.info.resolution
    ox, oy = world.info.origin.position.x, world.info.origin.position.y
    blocked = bytearray(w * h)
    k = int(math.ceil(clearance / r))
    offsets = [(di, dj) for di in range(-k, k + 1) for dj in range(-k, k + 1) if di * di + dj * dj <= k * k]
    for j in range(h):
        for i in range(w):
            if world.data[j * w + i] != 0:
                for di, dj in offsets:
                    a, b = i + di, j + dj
                    if 0 <= a < w and 0 <= b < h:
                        blocked[b * w + a] = 1
    cell = lambda p: (int((p[0] - ox) / r), int((p[1] - oy) / r))
    out = []
    for a, b in zip(waypoints, waypoints[1:]):
        s, g = cell(a), cell(b)
        dist, prev, heap = {s: 0.0}, {}, [(0.0, s)]
        while heap:
            _, c = heapq.heappop(heap)
            if c == g:
                break
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
                n = (c[0] + di, c[1] + dj)
                if not (0 <= n[0] < w and 0 <= n[1] < h) or blocked[n[1] * w + n[0]]:
                    continue
                d = dist[c] + math.hypot(di, dj)
                if d < dist.get(n, float("inf")):
                    dist[n], prev[n] = d, c
                    heapq.heappush(heap, (d + math.hypot(g[0] - n[0], g[1] - n[1]), n))
        assert g in dist, f"no path from {a} to {b}"
        seg = [g]
        while seg[-1] != s:
            seg.append(prev[seg[-1]])
        seg.reverse()
        out += [(ox + (c[0] + 0.5) * r, oy + (c[1] + 0.5) * r) for c in seg[::5]]
    out.append(waypoints[-1])
    return out


@pytest.mark.serial
def test_mapping_a_loop_in_the_office(ros, tmp_path):
    ros.start("multibot_sim", "--ros-args", "-p", "world:=office", "-p", "robots:=[robot1]",
              "-p", f"robot_x:=[{START[0]}]", "-p", f"robot_y:=[{START[1]}]", "-p", "robot_yaw:=[0.0]",
              "-p", "odom_translation_stddev_per_m:=0.1", "-p", "odom_rotation_stddev_per_45deg:=2.0",
              "-p", "real_time_factor:=1.5")
    ros.start("multibot_controller", "--ros-args", "-r", "__ns:=/robot1", "-p", "mode:=kinematic",
              "-p", "pose_topic:=ground_truth", "-p", "follower.lookahead:=0.35", "-p", "follower.max_speed:=0.35",
              "-p", "follower.goal_tolerance:=0.15")
    slam = ros.start("multibot_slam", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
                     "-p", f"initial_x:={START[0]}", "-p", f"initial_y:={START[1]}",
                     "-p", f"map_file:={tmp_path / 'at_shutdown'}",
                     # The simulator's odometry noise, modelled as it is (see docs/known-issues.md).
                     "-p", "odom_translation_stddev_per_m:=0.1", "-p", "odom_rotation_stddev_per_45deg:=2.0")
    ros.wait_node("slam", "/robot1")
    truth, odom, est, maps, world, graphs = {}, {}, [], [], [], []
    ros.node.create_subscription(Odometry, "/robot1/ground_truth",
                                 lambda m: truth.__setitem__(stamp(m.header), m.pose.pose.position), RELIABLE)
    ros.node.create_subscription(Odometry, "/robot1/odom",
                                 lambda m: odom.__setitem__(stamp(m.header), m.pose.pose.position), RELIABLE)
    ros.node.create_subscription(PoseWithCovarianceStamped, "/robot1/slam/pose", est.append, RELIABLE)
    ros.node.create_subscription(OccupancyGrid, "/robot1/map", maps.append, LATCHED)
    ros.node.create_subscription(OccupancyGrid, "/sim/world", world.append, LATCHED)
    ros.node.create_subscription(PoseGraph, "/robot1/slam/pose_graph", graphs.append, LATCHED)
    markers = []
    ros.node.create_subscription(MarkerArray, "/robot1/slam/graph", markers.append, RELIABLE)
    plan = ros.node.create_publisher(Path, "/robot1/plan", LATCHED)
    ros.wait_for(lambda: plan.get_subscription_count() > 0 and truth and world, what="controller and simulator")
    m = Path()
    m.header.frame_id = "map"
    for x, y in plan_through(world[0], LOOP):
        p = PoseStamped()
        p.header.frame_id = "map"
        p.pose.position.x, p.pose.position.y = x, y
        p.pose.orientation.w = 1.0
        m.poses.append(p)
    plan.publish(m)

    def back_home():
        ts = sorted(truth)
        far = any(truth[t].x > 12.0 for t in ts)
        last = truth[ts[-1]]
        return far and math.hypot(last.x - LOOP[-1][0], last.y - LOOP[-1][1]) < 0.25
    ros.wait_for(back_home, timeout=120, what="the robot back at the start after the loop")
    ros.spin(3.0)
    # The map rendered with the last graph (every map_interval of simulated time, after the
    # scan that added a node: under load, seconds of wall time after it). An older render
    # lacks the last loop closure's correction: the end of the loop drawn twice.
    newest = stamp(graphs[-1].header)
    ros.wait_for(lambda: stamp(maps[-1].header) >= newest, timeout=30, what="a map rendered with the last graph")
    # The last estimate whose stamp the truth and the odometry have (three topics: the
    # estimate can arrive before the ground truth of its instant).
    last = next(m for m in reversed(est) if stamp(m.header) in truth and stamp(m.header) in odom)
    t = stamp(last.header)
    g = truth[t]
    e = last.pose.pose.position
    o = odom[t]
    slam_err = math.hypot(e.x - g.x, e.y - g.y)
    odom_err = math.hypot(START[0] + o.x - g.x, START[1] + o.y - g.y)  # start yaw 0
    # The RMS position errors along the loop (every slam/pose stamp the truth and odometry have).
    pairs = [(m.pose.pose.position, truth[s], odom[s]) for m in est
             if (s := stamp(m.header)) in truth and s in odom]
    slam_rms = math.sqrt(sum((p.x - g.x) ** 2 + (p.y - g.y) ** 2 for p, g, _ in pairs) / len(pairs))
    odom_rms = math.sqrt(sum((START[0] + o.x - g.x) ** 2 + (START[1] + o.y - g.y) ** 2
                             for _, g, o in pairs) / len(pairs))
    bac, hits = balanced_accuracy(maps[-1], world[0])
    print(f"office loop: slam/pose error {slam_err:.3f} m (RMS {slam_rms:.3f} m over {len(pairs)} poses), "
          f"odometry {odom_err:.3f} m (RMS {odom_rms:.3f} m); map BAC {bac:.3f} {hits}; "
          f"{len(graphs[-1].nodes)} graph nodes, {sum(k == PoseGraph.EDGE_LOOP_CLOSURE for k in graphs[-1].edge_kind)} closures")
    # With the odometry noise modelled as the simulator makes it (9 runs): final 0.002-0.107 m,
    # RMS along the loop 0.050-0.071 m against odometry's 0.69-1.01 m, map BAC 0.913-0.944.
    # Modelled at half the noise it was 0.01-0.32 m and BAC 0.65-0.94 (closures refused, see
    # docs/known-issues.md). The odometry's final error can be small by chance (0.006 m once):
    # the RMS is what is compared with it.
    assert slam_err < 0.25 and slam_rms < max(0.5 * odom_rms, 0.15), (slam_err, slam_rms, odom_rms)
    assert bac > 0.85 and hits["free"][0] > 0.9 * hits["free"][1], (bac, hits)
    # The graph markers: nodes (sphere list), odometry edges, loop closures (line lists).
    ms = markers[-1].markers
    assert [(m.ns, m.id, m.type) for m in ms] == [("slam", 0, 7), ("slam", 1, 5), ("slam", 2, 5)]
    assert len(ms[0].points) > 30 and len(ms[1].points) % 2 == 0 and ms[0].header.frame_id == "map"
    pg = graphs[-1]
    assert len(pg.nodes) > 30 and len(pg.edge_from) == len(pg.edge_to) == len(pg.edge_kind) == len(pg.edge_weight)
    assert all(n.covariance[0] > 0 and n.covariance[7] > 0 for n in pg.nodes[1:])
    # Saved on request (a name inside map_dir: here map_file's directory), and at shutdown.
    r = ros.call(SaveMap, "/robot1/slam/save_map", SaveMap.Request(path="requested"))
    assert r.success, r.message
    assert (tmp_path / "requested.yaml").exists() and (tmp_path / "requested.pgm").exists()
    assert r.yaml_path == str(tmp_path / "requested.yaml")
    # A peer cannot write elsewhere: absolute paths, '..', overlong names are refused with
    # the reason, and nothing is written.
    before = sorted(p.name for p in tmp_path.parent.rglob("*"))
    for bad, why in [(str(tmp_path.parent / "outside"), "absolute"), ("../outside", ".."),
                     ("x" * 300, "bytes")]:
        r = ros.call(SaveMap, "/robot1/slam/save_map", SaveMap.Request(path=bad))
        assert not r.success and why in r.message, (bad[:40], r.message)
    assert sorted(p.name for p in tmp_path.parent.rglob("*")) == before
    assert not list(tmp_path.parent.glob("outside*"))
    ros.stop(slam)
    assert (tmp_path / "at_shutdown.yaml").exists() and "map saved" in output(slam)


def test_bad_scans_are_warned_about(ros):
    slam = ros.start("multibot_slam", "--ros-args", "-r", "__ns:=/robot1")
    ros.wait_node("slam", "/robot1")
    po = ros.node.create_publisher(Odometry, "/robot1/odom", RELIABLE)
    ps = ros.node.create_publisher(LaserScan, "/robot1/scan", 10)
    ros.wait_for(lambda: po.get_subscription_count() > 0 and ps.get_subscription_count() > 0, what="subscribers")
    for k, n in enumerate([360, 360, 100]):  # the beam count changes on the third scan
        o = Odometry()
        o.header.stamp.sec = k + 1
        o.header.frame_id = "robot1/odom"
        o.pose.pose.orientation.w = 1.0
        po.publish(o)
        s = LaserScan()
        s.header.stamp.sec = k + 1
        s.angle_min, s.angle_increment, s.range_max = -math.pi, 2 * math.pi / n, 10.0
        s.ranges = [float("nan") if i % 7 == 0 else 2.0 + 0.3 * math.sin(i / 10) for i in range(n)]
        ps.publish(s)
        ros.spin(0.3)
    ros.wait_for(lambda: "scan ignored" in output(slam), what="the beam-count warning")
    assert slam.poll() is None


def test_scans_wait_for_odometry_but_never_stall(ros):
    # A scan that comes before the odometry of its stamp waits for it (odom_wait_scans, 3 by
    # default); without any odometry the scans are still mapped, three behind, with a warning.
    slam = ros.start("multibot_slam", "--ros-args", "-r", "__ns:=/robot1")
    ros.wait_node("slam", "/robot1")
    poses = []
    ros.node.create_subscription(PoseWithCovarianceStamped, "/robot1/slam/pose", poses.append, RELIABLE)
    po = ros.node.create_publisher(Odometry, "/robot1/odom", RELIABLE)
    ps = ros.node.create_publisher(LaserScan, "/robot1/scan", RELIABLE)
    ros.wait_for(lambda: po.get_subscription_count() > 0 and ps.get_subscription_count() > 0, what="subscribers")

    def scan(t):
        s = LaserScan()
        s.header.stamp.sec, s.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
        s.angle_min, s.angle_increment, s.range_max = -math.pi, 2 * math.pi / 360, 10.0
        s.ranges = [2.0 + 0.3 * math.sin(i / 10) for i in range(360)]
        return s

    def odom(t):
        o = Odometry()
        o.header.stamp.sec, o.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
        o.header.frame_id = "robot1/odom"
        o.pose.pose.orientation.w = 1.0
        return o

    # This side sees the node's readers before the node has matched this side's writers, and
    # the scan reader is best effort: a message sent in between is lost. An odometry and a
    # scan at 0.5 s, sent until a pose of 0.5 s comes back, make sure both are matched.
    def warm():
        po.publish(odom(0.5))
        ps.publish(scan(0.5))
        ros.spin(0.2)
        return poses
    ros.wait_for(warm, what="a first pose (both topics matched)")
    ros.spin(0.3)
    since = lambda t: [p for p in poses if stamp(p.header) >= t]
    # Scan first, its odometry 0.5 s later: no pose until the odometry comes.
    ps.publish(scan(1.0))
    ros.spin(0.5)
    assert not since(1.0), "a scan was used before the odometry of its stamp"
    po.publish(odom(1.0))
    ros.wait_for(lambda: since(1.0), what="slam/pose once the odometry came")
    assert stamp(poses[-1].header) == 1.0
    # No odometry at all from here: scans 2..8 s; all but the newest three are mapped.
    for k in range(2, 9):
        ps.publish(scan(float(k)))
        ros.spin(0.1)
    ros.wait_for(lambda: poses and stamp(poses[-1].header) == 5.0, what="scans mapped without odometry")
    ros.spin(0.5)
    assert stamp(poses[-1].header) == 5.0, "the newest three scans wait"
    assert "without odometry up to their stamp" in output(slam)
    assert slam.poll() is None
