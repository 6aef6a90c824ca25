"""System reliability over DDS (issue 10).

Bad input: every node's subscriptions are flooded from rclpy at >= 200 Hz per topic with
malformed, out-of-range and non-finite messages (tests/fuzz.py: NaN/inf fields, wrong array
sizes, empty and absurd frame ids, stamps at zero and in the far future and past, huge
values, byte-level garbage, the bytes of other message types) while a second participant
publishes other message types on the same topic names; afterwards the process is alive,
its log has warnings, and a valid input gives a correct output.

Restarts: in a running team (simulator, localizer, SLAM, controller, cooperative PF) each
node in turn is killed (SIGKILL: a crash, not a clean stop) and started again; the others
keep running and the restarted one catches up (latched map to a late subscriber,
re-localisation, latched plan, cooperative estimate). The simulator itself is restarted
under the running nodes: its time goes back, the nodes treat it as a reset, say so, and
their outputs resume.

Load: 16 robots in real time with a localizer each; every robot's odometry and every
localizer's pose keep their rates and /clock keeps real time (generous bounds; the latency
percentiles are a bench: launch_scripts/bench/load.py)."""
import bisect
import math
import subprocess

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist, TwistStamped
from multibot_msgs.msg import (GameState, LandmarkBearing, LandmarkBearings, LearningStats, RelativeObservation,
                               RelativeObservations)
from nav_msgs.msg import OccupancyGrid, Odometry, Path
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Float64MultiArray, String

import fuzz
from conftest import LATCHED, BIN, output

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
RATE = 200.0  # Hz per topic, the minimum
FLOOD_S = 3.0


def stamp(h):
    return h.stamp.sec + h.stamp.nanosec * 1e-9


def set_stamp(h, t, frame=""):
    h.stamp.sec, h.stamp.nanosec = int(t), int(round((t % 1) * 1e9)) % 1_000_000_000
    h.frame_id = frame
    return h


def finite(*v):
    return all(math.isfinite(x) for x in v)


def flood(ros, proc, topics, wrong_types):
    """Floods `topics` [(name, type, qos)] with bad messages at RATE Hz each for FLOOD_S,
    while another participant publishes `wrong_types` [(name, type)] (other types on the
    node's topic names) at the same rate; checks the node survived and warned."""
    pubs = [(ros.node.create_publisher(t, name, q), t) for name, t, q in topics]
    ros.wait_for(lambda: all(p.get_subscription_count() > 0 for p, _ in pubs), what="the node's subscriptions")
    intruder = fuzz.Intruder(ros.domain)
    try:
        for name, t in wrong_types:
            intruder.publisher(t, name, RELIABLE)
        sent, rate = fuzz.flood(ros, pubs + intruder.pubs, seconds=FLOOD_S, rate=RATE)
        # DDS matches endpoints by type name: the wrong-type publishers never reach the node.
        assert intruder.matched() == [0] * len(wrong_types), intruder.matched()
    finally:
        intruder.close()
    print(f"flooded {len(topics)} topics (+{len(wrong_types)} of the wrong type) with {sent} messages each "
          f"at {rate:.0f} Hz")
    assert rate >= 0.95 * RATE, rate
    ros.spin(0.5)
    assert proc.poll() is None, output(proc)[-3000:]
    log = output(proc)
    for name, _, _ in topics:
        assert f"{name}: dropped an undecodable message" in log, name
    return {name: p for (name, _, _), (p, _) in zip(topics, pubs)}, log


def warnings_of(log):
    return [line for line in log.splitlines() if line.startswith("[WARN]")]


# ---------------------------------------------------------------------------------------
# Bad input, node by node


def odom_msg(t, x=0.0, y=0.0, frame="robot1/odom", child="robot1/base_link", v=0.0):
    m = Odometry()
    set_stamp(m.header, t, frame)
    m.child_frame_id = child
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.w = 1.0
    m.twist.twist.linear.x = v
    m.pose.covariance[0] = m.pose.covariance[7] = m.pose.covariance[35] = 1e-4
    return m


@pytest.mark.serial
def test_localizer_survives_bad_input_and_relocalizes(ros):
    loc = ros.start("multibot_localizer", "--ros-args", "-r", "__ns:=/robot1", "-p", "initial_yaw:=0.0")
    ros.wait_node("localizer", "/robot1")
    poses = {"rtls": [], "kf": []}
    for k in poses:
        ros.node.create_subscription(PoseWithCovarianceStamped, f"/robot1/{k}/pose", poses[k].append, RELIABLE)
    pubs, log = flood(ros, loc, [("/robot1/odom", Odometry, RELIABLE), ("/robot1/landmarks", LandmarkBearings, RELIABLE)],
                      [("/robot1/odom", String), ("/robot1/landmarks", Odometry)])
    assert "odometry ignored" in log and "bearings skipped" in log, warnings_of(log)[:20]
    # Valid input: the robot stands at (2, 1) facing +x (odometry at its origin) and sees
    # three landmarks; both estimates must find it.
    marks = {"L1": (5.0, 1.0), "L2": (2.0, 5.0), "L3": (-1.0, -2.0)}
    for k in poses:
        poses[k].clear()
    # 20 s of frames: with bad stamps no longer restarting the estimators, the flood's
    # plausible-looking rows (finite landmark positions given in the messages) are forgotten
    # (forgetting 0.98 per row), not erased.
    for i in range(200):
        t = 1000.0 + 0.1 * i
        pubs["/robot1/odom"].publish(odom_msg(t))
        f = LandmarkBearings()
        set_stamp(f.header, t, "robot1/base_link")
        for lid, (x, y) in marks.items():
            b = LandmarkBearing(id=lid, bearing=math.atan2(y - 1.0, x - 2.0), noise_model=LandmarkBearing.NOISE_GAUSSIAN,
                                bearing_error=0.01)
            b.map_position.x, b.map_position.y = x, y
            f.bearings.append(b)
        pubs["/robot1/landmarks"].publish(f)
        ros.spin(0.02)
    ros.wait_for(lambda: all(m and stamp(m[-1].header) >= 1019.8 for m in poses.values()), what="poses after the flood")
    for k, m in poses.items():
        p = m[-1].pose.pose.position
        print(f"{k} after the flood: ({p.x:.3f}, {p.y:.3f}), truth (2, 1)")
        assert math.hypot(p.x - 2.0, p.y - 1.0) < 0.1, (k, p)
        assert 0 < m[-1].pose.covariance[0] < 0.05, (k, m[-1].pose.covariance[0])
    assert loc.poll() is None


def test_coop_pf_survives_bad_input_and_tracks_again(ros):
    coop = ros.start("multibot_coop_pf", "--ros-args", "-p", "low_level:=[robot2]", "-p", "high_level:=[robot1]",
                     "-p", "initial_x:=[2.0]", "-p", "initial_y:=[1.0]", "-p", "initial_yaw:=[0.0]")
    ros.wait_node("coop_pf", "/")
    est = []
    ros.node.create_subscription(PoseWithCovarianceStamped, "/robot2/coop/pose", est.append, RELIABLE)
    pubs, log = flood(ros, coop, [("/robot2/odom", Odometry, RELIABLE), ("/robot1/relative", RelativeObservations, RELIABLE),
                                  ("/robot1/rtls/pose", PoseWithCovarianceStamped, RELIABLE)],
                      [("/robot2/odom", Twist), ("/robot1/relative", Odometry)])
    assert "observation ignored" in log and "odometry ignored" in log and "pose estimate ignored" in log, \
        warnings_of(log)[:20]
    # Valid input: robot1 at the origin facing +x (its pose), robot2 standing at (2, 1),
    # observed at its range and bearing; the estimate must settle there.
    est.clear()
    for i in range(60):
        t = 1000.0 + 0.1 * i
        pubs["/robot2/odom"].publish(odom_msg(t, frame="robot2/odom", child="robot2/base_link"))
        p = PoseWithCovarianceStamped()
        set_stamp(p.header, t, "map")
        p.pose.pose.orientation.w = 1.0
        p.pose.covariance[0] = p.pose.covariance[7] = p.pose.covariance[35] = 1e-4
        pubs["/robot1/rtls/pose"].publish(p)
        o = RelativeObservations()
        set_stamp(o.header, t, "robot1/base_link")
        o.observations = [RelativeObservation(observer="robot1", target="robot2", range=math.hypot(2.0, 1.0),
                                              bearing=math.atan2(1.0, 2.0), range_stddev=0.05, bearing_stddev=0.03)]
        pubs["/robot1/relative"].publish(o)
        ros.spin(0.03)
    ros.wait_for(lambda: est and stamp(est[-1].header) >= 1005.0, what="coop/pose after the flood")
    p = est[-1].pose.pose.position
    print(f"coop/pose after the flood: ({p.x:.3f}, {p.y:.3f}), truth (2, 1); {len(est)} estimates")
    assert math.hypot(p.x - 2.0, p.y - 1.0) < 0.25, p
    assert coop.poll() is None


def room_scan(t, n=360, half=(3.0, 2.0), laser_x=0.1):
    """A scan from a laser at (laser_x, 0) in a rectangular room [-hx, hx] x [-hy, hy]."""
    m = LaserScan()
    set_stamp(m.header, t, "robot1/laser")
    m.angle_min, m.angle_increment = -math.pi, 2 * math.pi / n
    m.angle_max = m.angle_min + (n - 1) * m.angle_increment
    m.range_min, m.range_max = 0.05, 10.0
    for i in range(n):
        a = m.angle_min + i * m.angle_increment
        c, s = math.cos(a), math.sin(a)
        r = min((half[0] - laser_x) / c if c > 1e-9 else (-half[0] - laser_x) / c if c < -1e-9 else 1e9,
                half[1] / s if s > 1e-9 else -half[1] / s if s < -1e-9 else 1e9)
        m.ranges.append(r)
    return m


def test_slam_survives_bad_input_and_maps_again(ros):
    slam = ros.start("multibot_slam", "--ros-args", "-r", "__ns:=/robot1", "-p", "map_interval:=0.5")
    ros.wait_node("slam", "/robot1")
    poses = []
    ros.node.create_subscription(PoseWithCovarianceStamped, "/robot1/slam/pose", poses.append, RELIABLE)
    pubs, log = flood(ros, slam, [("/robot1/odom", Odometry, RELIABLE), ("/robot1/scan", LaserScan, BEST_EFFORT)],
                      [("/robot1/odom", LaserScan), ("/robot1/scan", Odometry)])
    assert "scan ignored" in log and "odometry ignored" in log, warnings_of(log)[:20]
    poses.clear()
    for i in range(60):
        t = 1000.0 + 0.02 * i
        pubs["/robot1/odom"].publish(odom_msg(t))
        if i % 5 == 0:
            pubs["/robot1/scan"].publish(room_scan(t))
        ros.spin(0.02)
    ros.wait_for(lambda: poses and stamp(poses[-1].header) >= 1001.0, what="slam/pose after the flood")
    p = poses[-1].pose.pose.position
    assert math.hypot(p.x, p.y) < 0.05, p
    # The map of the room, latched for a late subscriber.
    maps = []
    ros.node.create_subscription(OccupancyGrid, "/robot1/map", maps.append, LATCHED)
    ros.wait_for(lambda: maps and stamp(maps[-1].header) >= 1000.0, what="the map after the flood")
    g = maps[-1]
    occupied = sum(v > 65 for v in g.data)
    print(f"slam after the flood: pose ({p.x:.3f}, {p.y:.3f}), map {g.info.width} x {g.info.height}, {occupied} occupied")
    assert occupied > 100 and g.info.width * g.info.resolution > 5.0, (occupied, g.info.width)
    assert slam.poll() is None


def feed_room(ros, odom_pub, scan_pub, t0, xs, dt=0.1):
    """Odometry and a room scan at each x of `xs` (the robot driving along the room's x
    axis), `dt` s of message time apart; returns the next time."""
    for i, x in enumerate(xs):
        t = t0 + dt * i
        odom_pub.publish(odom_msg(t, x=x))
        scan_pub.publish(room_scan(t, laser_x=0.1 + x))
        ros.spin(0.03)
    return t0 + dt * len(xs)


def sync(ros, odom_pub, scan_pub, poses, t, dt=0.1):
    """Frames at x = 0 until SLAM answers one with a pose: its readers have matched ours
    (what is sent before the match is lost, or comes later as a burst of history)."""
    for _ in range(100):
        t = feed_room(ros, odom_pub, scan_pub, t, [0.0], dt)
        ros.spin(0.1)
        if poses and stamp(poses[-1].header) >= t - 2 * dt:
            return feed_room(ros, odom_pub, scan_pub, t, [0.0] * 5, dt)
    raise AssertionError("no slam/pose for 100 frames")


def test_slam_state_survives_a_crash_and_a_damaged_file_is_set_aside(ros, tmp_path):
    """SLAM with state_file and resume: killed (SIGKILL) after mapping and started again,
    it resumes with its graph and goes on in the same session; a damaged state file is
    set aside, never overwritten, and the node maps anew; save_state / load_state take
    names inside map_dir only."""
    from multibot_msgs.msg import PoseGraph
    from multibot_msgs.srv import SaveMap
    tmp_path = tmp_path / "maps"
    tmp_path.mkdir()
    state = tmp_path / "robot1.slam"
    args = ("multibot_slam", "--ros-args", "-r", "__ns:=/robot1", "-p", f"state_file:={state}", "-p", "resume:=true",
            "-p", "autosave_period:=0.5", "-p", f"map_dir:={tmp_path}", "-p", "map_interval:=0.5",
            "-p", "graph_interval:=0.5")
    slam = ros.start(*args)
    ros.wait_node("slam", "/robot1")
    assert "no saved state" in output(slam)
    graphs, poses = [], []
    ros.node.create_subscription(PoseGraph, "/robot1/slam/pose_graph", graphs.append, LATCHED)
    ros.node.create_subscription(PoseWithCovarianceStamped, "/robot1/slam/pose", poses.append, RELIABLE)
    # Depth 1: a reader that matches late (the restarted node) gets at most the newest
    # sample, not a burst of history older than the scans it already has.
    odom = ros.node.create_publisher(Odometry, "/robot1/odom", QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))
    scan = ros.node.create_publisher(LaserScan, "/robot1/scan", BEST_EFFORT)
    ros.wait_for(lambda: odom.get_subscription_count() and scan.get_subscription_count(), what="SLAM's inputs")
    out_and_back = [0.05 * k for k in range(31)] + [1.5 - 0.05 * k for k in range(1, 31)]
    t = feed_room(ros, odom, scan, 100.0, out_and_back)
    ros.wait_for(lambda: graphs and stamp(graphs[-1].header) >= t - 1.0 and len(graphs[-1].nodes) >= 8,
                 what="the pose graph")
    nodes = len(graphs[-1].nodes)
    r = ros.call(SaveMap, "/robot1/slam/save_state", SaveMap.Request(path="snap.slam"))
    assert r.success and (tmp_path / "snap.slam").exists(), r.message
    for bad in ("/etc/multibot_probe_state", "../escape.slam", "x" * 300):
        r = ros.call(SaveMap, "/robot1/slam/save_state", SaveMap.Request(path=bad))
        assert not r.success and "refused" in r.message, (bad, r.message)
    assert not (tmp_path.parent / "escape.slam").exists()
    assert {f.name for f in tmp_path.iterdir()} == {"robot1.slam", "snap.slam"}, list(tmp_path.iterdir())

    # A crash: SIGKILL, then the same command again. The graph is back, and the same session
    # goes on (its odometry continues).
    slam.kill()
    slam.wait(10)
    saved = state.stat().st_size
    slam = ros.start(*args)
    ros.wait_for(lambda: "resumed from" in output(slam), what="the resume")
    resumed = int(output(slam).split("resumed from")[1].split("(")[1].split(" nodes")[0])
    print(f"slam killed with {nodes} nodes; resumed with {resumed} ({saved} bytes of state)")
    assert resumed >= nodes - 2, (resumed, nodes)
    graphs.clear()
    poses.clear()
    t = sync(ros, odom, scan, poses, t)
    t = feed_room(ros, odom, scan, t, [0.05 * k for k in range(25)])
    # Nodes at 0.3, 0.6, 0.9 and 1.2 m: the graph grows from the resumed one.
    ros.wait_for(lambda: graphs and len(graphs[-1].nodes) >= resumed + 2, what="the pose graph growing after the restart")
    assert "the saved session goes on" in output(slam)
    # The pose of the last frame (stamped t - 0.1), not of one before it.
    ros.wait_for(lambda: poses and stamp(poses[-1].header) >= t - 0.1 - 1e-6, what="slam/pose of the last frame")
    p = poses[-1].pose.pose.position
    assert math.hypot(p.x - 1.2, p.y) < 0.05, p   # the last frame: x = 1.2

    # A damaged state file: set aside with the reason, and a new map.
    slam.kill()
    slam.wait(10)
    data = state.read_bytes()
    state.write_bytes(data[: len(data) // 2])
    slam = ros.start(*args)
    ros.wait_for(lambda: "cannot resume" in output(slam), what="the refusal")
    assert "checksum" in output(slam) and "moved to" in output(slam), output(slam)[-2000:]
    assert (tmp_path / "robot1.damaged").read_bytes() == data[: len(data) // 2]
    graphs.clear()
    poses.clear()
    t = sync(ros, odom, scan, poses, t)
    t = feed_room(ros, odom, scan, t, [0.05 * k for k in range(11)])
    ros.wait_for(lambda: graphs and stamp(graphs[-1].header) >= t - 1.0, what="a new pose graph")
    assert len(graphs[-1].nodes) < nodes, len(graphs[-1].nodes)
    # The snapshot, loaded on request: the whole graph of before the crash.
    r = ros.call(SaveMap, "/robot1/slam/load_state", SaveMap.Request(path="snap.slam"))
    assert r.success and f"({nodes} nodes)" in r.message, r.message
    r = ros.call(SaveMap, "/robot1/slam/load_state", SaveMap.Request(path="../robot1.slam"))
    assert not r.success and "refused" in r.message
    assert slam.poll() is None


def test_explorer_survives_bad_input_and_plans_again(ros):
    """The explorer's map, pose, pose graph and a teammate's goal flooded; then a valid room
    with a frontier gives a plan."""
    from multibot_msgs.msg import ExplorationStatus, PoseGraph
    from test_explorer import grid_msg, pose_msg, room
    explorer = ros.start("multibot_explorer", "--ros-args", "-r", "__ns:=/robot1", "-p", "utility:=nearest",
                         "-p", "replan_period:=1.0", "-p", "team:=[robot2]")
    ros.wait_node("explorer", "/robot1")
    statuses, plans = [], []
    ros.node.create_subscription(ExplorationStatus, "/robot1/exploration/status", statuses.append, RELIABLE)
    ros.node.create_subscription(Path, "/robot1/plan", plans.append, LATCHED)
    pubs, log = flood(ros, explorer, [("/robot1/map", OccupancyGrid, LATCHED),
                                      ("/robot1/slam/pose", PoseWithCovarianceStamped, RELIABLE),
                                      ("/robot1/slam/pose_graph", PoseGraph, LATCHED),
                                      ("/robot2/goal", PoseStamped, RELIABLE)],
                      [("/robot1/map", Odometry), ("/robot1/slam/pose", LaserScan)])
    w = warnings_of(log)
    assert any("map" in x and "ignored" in x for x in w) and any("pose ignored" in x for x in w), w[:20]
    plans.clear()
    t = 3000.0
    for _ in range(10):
        pubs["/robot1/map"].publish(grid_msg(room(40, 20, unknown_from=30)))
        ros.spin(0.3)
        t += 2.0
        pubs["/robot1/slam/pose"].publish(pose_msg(0.8, 1.0, t))
        ros.spin(0.3)
        if plans and plans[-1].poses and statuses and statuses[-1].state == ExplorationStatus.STATE_EXPLORING:
            break
    ros.wait_for(lambda: plans and plans[-1].poses, what="a plan after the flood")
    end = plans[-1].poses[-1].pose.position
    print(f"explorer after the flood: {statuses[-1].message!r}, plan to ({end.x:.2f}, {end.y:.2f})")
    assert 0.0 < end.x < 4.0 and 0.0 < end.y < 2.0, (end.x, end.y)
    assert explorer.poll() is None


def test_map_merge_survives_bad_input_and_merges_again(ros):
    """map_merge's robot maps flooded (sizes that disagree with the data, absurd origins and
    resolutions, 1e10-cell headers); then two valid maps give a team map that holds both."""
    from test_explorer import grid_msg, room
    merge = ros.start("multibot_map_merge", "--ros-args", "-p", "robots:=[robot1, robot2]")
    ros.wait_node("map_merge")
    team = []
    ros.node.create_subscription(OccupancyGrid, "/map", team.append, LATCHED)
    pubs, log = flood(ros, merge, [("/robot1/map", OccupancyGrid, LATCHED), ("/robot2/map", OccupancyGrid, LATCHED)],
                      [("/robot1/map", Odometry)])
    assert warnings_of(log), log[-2000:]
    a = grid_msg(room(20, 10))
    b = grid_msg(room(20, 10))
    b.info.origin.position.x = 1.9   # overlapping by one cell column
    for m in (a, b):
        m.header.stamp.sec = 4000
    team.clear()
    pubs["/robot1/map"].publish(a)
    pubs["/robot2/map"].publish(b)
    ros.wait_for(lambda: team and team[-1].info.width * team[-1].info.resolution > 3.5, what="the merged map")
    g = team[-1]
    print(f"map_merge after the flood: {g.info.width} x {g.info.height} at {g.info.resolution} m")
    assert abs(g.info.width * g.info.resolution - 3.9) < 0.15 and abs(g.info.height * g.info.resolution - 1.0) < 0.15
    assert merge.poll() is None and max(int(v) for v in g.data) == 100


def test_controller_survives_bad_input_and_drives_again(ros):
    # The pose from its own topic (as from SLAM or a localizer), so that plan, goal, pose,
    # odometry and teleop are all fed separately.
    ctl = ros.start("multibot_controller", "--ros-args", "-r", "__ns:=/robot1", "-p", "mode:=dynamic",
                    "-p", "pose_topic:=slam/pose", "-p", "pose_type:=pose_with_covariance")
    ros.wait_node("controller", "/robot1")
    efforts, errors = [], []
    ros.node.create_subscription(Float64MultiArray, "/robot1/wheel_effort", efforts.append, RELIABLE)
    ros.node.create_subscription(Float64MultiArray, "/robot1/tracking_error", errors.append, RELIABLE)
    pubs, log = flood(ros, ctl, [("/robot1/odom", Odometry, RELIABLE), ("/robot1/slam/pose", PoseWithCovarianceStamped, RELIABLE),
                                 ("/robot1/plan", Path, LATCHED), ("/robot1/goal", PoseStamped, RELIABLE),
                                 ("/robot1/cmd_vel", TwistStamped, RELIABLE)],
                      [("/robot1/goal", Odometry), ("/robot1/cmd_vel", Twist), ("/robot1/slam/pose", PoseStamped)])
    assert "non-finite" in log and "refused" in log, warnings_of(log)[:20]

    def feedback(t):
        pubs["/robot1/odom"].publish(odom_msg(t))
        p = PoseWithCovarianceStamped()
        set_stamp(p.header, t, "map")
        p.pose.pose.position.x, p.pose.pose.position.y, p.pose.pose.orientation.w = 1.0, 1.0, 1.0
        pubs["/robot1/slam/pose"].publish(p)
    # Valid input: standing at (1, 1) in the map, facing +x; a goal 2 m ahead must give
    # forward effort on both wheels.
    t = 1000.0
    for _ in range(10):
        feedback(t)
        t += 0.02
        ros.spin(0.02)
    g = PoseStamped()
    set_stamp(g.header, t, "map")
    g.pose.position.x, g.pose.position.y, g.pose.orientation.w = 3.0, 1.0, 1.0
    pubs["/robot1/goal"].publish(g)
    ros.spin(0.2)
    efforts.clear()
    errors.clear()
    for _ in range(50):
        feedback(t)
        t += 0.02
        ros.spin(0.02)
    ros.wait_for(lambda: len(efforts) > 20 and len(errors) > 20, what="efforts after the flood")
    last = efforts[-1].data
    print(f"controller after the flood: effort {list(last)}, tracking error {list(errors[-1].data)}")
    assert len(last) == 2 and finite(*last) and last[0] > 0.01 and last[1] > 0.01, list(last)
    assert all(len(e.data) == 7 and finite(*e.data) for e in errors[-10:])
    assert ctl.poll() is None


SIM = ("multibot_sim", "--ros-args", "-p", "world:=arena", "-p", "game:=true", "-p", "robots:=[robot1, robot2]",
       "-p", "robot_drive:=[kinematic, dynamic]", "-p", "robot_x:=[-2.0, -2.0]", "-p", "robot_y:=[-1.5, 1.5]",
       "-p", "robot_yaw:=[0.0, 0.0]", "-p", "laser_beams:=90")


def test_sim_survives_bad_commands_and_obeys_again(ros):
    sim = ros.start(*SIM)
    ros.wait_node("sim", "/")
    truth = {"robot1": [], "robot2": []}
    for r in truth:
        ros.node.create_subscription(Odometry, f"/{r}/ground_truth", truth[r].append, RELIABLE)
    states = []
    ros.node.create_subscription(GameState, "/game/state", states.append, QoSProfile(depth=10))
    pubs, log = flood(ros, sim, [("/robot1/cmd_vel", TwistStamped, RELIABLE),
                                 ("/robot2/wheel_effort", Float64MultiArray, RELIABLE),
                                 ("/attacker/goal", PoseStamped, RELIABLE), ("/defender/goal", PoseStamped, RELIABLE)],
                      [("/robot1/cmd_vel", Float64MultiArray), ("/robot2/wheel_effort", TwistStamped),
                       ("/attacker/goal", Odometry)])
    assert "cmd_vel ignored" in log and "wheel_effort ignored" in log and "goal ignored" in log, warnings_of(log)[:20]
    # The robots are somewhere sane (huge but finite commands must not throw them out of
    # the world or make their poses NaN), and they obey valid commands again.
    ros.spin(0.5)
    start = {}
    for r, msgs in truth.items():
        p = msgs[-1].pose.pose.position
        assert finite(p.x, p.y) and -4 < p.x < 4 and -3 < p.y < 3, (r, p)
        start[r] = (p.x, p.y)
    pubs["/robot1/cmd_vel"].publish(TwistStamped())
    cmd = TwistStamped()
    cmd.twist.linear.x = 0.3
    effort = Float64MultiArray(data=[0.5, 0.5])
    for _ in range(30):
        pubs["/robot1/cmd_vel"].publish(cmd)
        pubs["/robot2/wheel_effort"].publish(effort)
        ros.spin(0.05)
    ros.spin(0.3)
    moved = {r: math.hypot(m[-1].pose.pose.position.x - start[r][0], m[-1].pose.pose.position.y - start[r][1])
             for r, m in truth.items()}
    print(f"sim after the flood: moved {moved} under valid commands")
    assert 0.2 < moved["robot1"] < 1.0 and moved["robot2"] > 0.05, moved
    # The game runs on: states keep coming with finite positions.
    n = len(states)
    ros.spin(0.5)
    assert len(states) > n and finite(states[-1].attacker_position.x, states[-1].defender_position.y)
    assert sim.poll() is None


def test_learner_survives_bad_game_states_and_plays_again(ros, tmp_path):
    policy = tmp_path / "p.mbgw"
    r = subprocess.run([str(BIN / "learning_train"), "--out", str(policy), "--trials", "20", "--every", "20"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    lrn = ros.start("multibot_learner", "--ros-args", "-p", f"policy_file:={policy}", "-p", "learn:=true",
                    "-p", f"checkpoint_file:={tmp_path / 'live.mbgw'}", "-p", "checkpoint_every:=100000")
    ros.wait_node("learner", "/")
    goals, stats = [], []
    ros.node.create_subscription(PoseStamped, "/attacker/goal", goals.append, RELIABLE)
    ros.node.create_subscription(LearningStats, "/game/stats", stats.append, RELIABLE)
    pubs, log = flood(ros, lrn, [("/game/state", GameState, RELIABLE)], [("/game/state", Odometry)])
    # And by name: running states with huge but finite trial times (the agent catches up on
    # its decision ticks one by one: 1e18 s would hang it), ends with a NaN reward, a
    # negative time, an unknown outcome.
    for t, outcome, reward in [(1e18, 0, 0.0), (1e9, 0, 0.0), (2.0, 1, float("nan")), (-5.0, 2, 0.0), (2.0, 9, 1.0)]:
        s = GameState(trial=2, trial_time=t, goal_radius=0.5, outcome=outcome, attacker_reward=reward)
        pubs["/game/state"].publish(s)
    ros.spin(0.5)
    log = output(lrn)
    assert "game state ignored: trial time" in log and "unknown outcome" in log, warnings_of(log)[-20:]
    trials_before = stats[-1].trials if stats else 0
    goals.clear()
    stats.clear()
    # A valid trial: running states every 0.1 s, then the attacker scores.
    for i in range(15):
        s = GameState(trial=3, trial_time=0.1 * i, goal_radius=0.5, outcome=GameState.OUTCOME_RUNNING)
        set_stamp(s.header, 1000.0 + 0.1 * i, "map")
        s.attacker_position.x, s.defender_position.x = -2.0 + 0.1 * i, 1.0
        pubs["/game/state"].publish(s)
        ros.spin(0.03)
    end = GameState(trial=3, trial_time=1.5, goal_radius=0.5, outcome=GameState.OUTCOME_ATTACKER_SCORED,
                    attacker_reward=1.0, defender_reward=-1.0)
    set_stamp(end.header, 1001.5, "map")
    pubs["/game/state"].publish(end)
    ros.wait_for(lambda: goals and stats, what="a goal and the trial's stats after the flood")
    g = goals[-1].pose.position
    s = stats[-1]
    print(f"learner after the flood: goal ({g.x:.2f}, {g.y:.2f}); trials {trials_before} -> {s.trials}, "
          f"mean discounted reward {s.mean_discounted_reward}")
    assert finite(g.x, g.y) and goals[-1].header.frame_id == "map"
    assert s.trials == trials_before + 1, (trials_before, s.trials)
    # These states claim a 0.5 m circle, the policy's arena has 0.25 m: said once.
    assert output(lrn).count("the policy was trained with 0.25 m") == 1, warnings_of(output(lrn))[-5:]
    assert finite(s.mean_discounted_reward, s.winning_share) and all(finite(p) for p in s.policy)
    assert abs(sum(s.policy) - 1.0) < 1e-6
    assert lrn.poll() is None


# ---------------------------------------------------------------------------------------
# Restarts: kill a node (SIGKILL, as a crash) in the middle of a run and start it again

LANES = [(1.0, 1.0), (4.0, 1.0), (4.0, 1.7), (1.3, 1.7), (1.3, 3.3), (4.0, 3.3), (4.0, 4.0), (1.0, 4.0)]


def team_commands():
    """robot1 (high-level) stands in the middle of the lab with its localizer and SLAM;
    robot2 (low-level) drives lanes under the controller and is localized by the
    cooperative PF. The simulator stops a robot whose commands stop (command_timeout)."""
    return {
        "sim": ("multibot_sim", "--ros-args", "-p", "world:=lab", "-p", "robots:=[robot1, robot2]",
                "-p", "robot_x:=[2.5, 1.0]", "-p", "robot_y:=[2.5, 1.0]", "-p", "robot_yaw:=[0.0, 0.0]",
                "-p", "high_level:=[true, false]", "-p", "real_time_factor:=2.0", "-p", "command_timeout:=0.5"),
        "localizer": ("multibot_localizer", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
                      "-p", "initial_yaw:=0.0"),
        "slam": ("multibot_slam", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
                 "-p", "initial_x:=2.5", "-p", "initial_y:=2.5", "-p", "tf_authority:=false", "-p", "map_interval:=1.0"),
        "controller": ("multibot_controller", "--ros-args", "-r", "__ns:=/robot2", "-p", "use_sim_time:=true",
                       "-p", "mode:=kinematic", "-p", "pose_topic:=ground_truth", "-p", "follower.max_speed:=0.25",
                       "-p", "follower.lookahead:=0.3", "-p", "follower.goal_tolerance:=0.15"),
        "coop_pf": ("multibot_coop_pf", "--ros-args", "-p", "use_sim_time:=true", "-p", "low_level:=[robot2]",
                    "-p", "high_level:=[robot1]"),
    }


class Team:
    """The running team and what the test hears of it (every list holds (stamp, message))."""

    def __init__(self, ros):
        self.ros = ros
        self.cmds = team_commands()
        # Started together; wait_node checks that the test's participant lists each one.
        self.procs = {}
        for (k, c), ns in zip(self.cmds.items(), ["/", "/robot1", "/robot1", "/robot2", "/"]):
            self.procs[k] = ros.start(*c)
            ros.wait_node(k, ns)
        self.heard = {k: [] for k in ("truth1", "truth2", "rtls", "slam", "coop", "cmd", "map")}
        for key, t, topic in [("truth1", Odometry, "/robot1/ground_truth"), ("truth2", Odometry, "/robot2/ground_truth"),
                              ("rtls", PoseWithCovarianceStamped, "/robot1/rtls/pose"),
                              ("slam", PoseWithCovarianceStamped, "/robot1/slam/pose"),
                              ("coop", PoseWithCovarianceStamped, "/robot2/coop/pose"),
                              ("cmd", TwistStamped, "/robot2/cmd_vel")]:
            ros.node.create_subscription(t, topic, lambda m, key=key: self._record(key, m), RELIABLE)
        ros.node.create_subscription(OccupancyGrid, "/robot1/map", lambda m: self.heard["map"].append((stamp(m.header), m)),
                                     LATCHED)
        self.plan = ros.node.create_publisher(Path, "/robot2/plan", LATCHED)
        ros.wait_for(lambda: self.plan.get_subscription_count() > 0 and self.heard["truth2"], what="the team")
        m = Path()
        m.header.frame_id = "map"
        for x, y in LANES:
            p = PoseStamped()
            p.header.frame_id = "map"
            p.pose.position.x, p.pose.position.y, p.pose.orientation.w = x, y, 1.0
            m.poses.append(p)
        self.plan.publish(m)

    def _record(self, key, m):
        t = stamp(m.header)
        h = self.heard[key]
        # A test injects bad stamps (0, an hour ahead) on /robot2/ground_truth too: those are
        # its own messages, not the simulator's clock, and would make now() jump an hour and
        # the nearest-stamp search of error() meet an unsorted list. (A restarted simulator
        # starts again near 0, after the test cleared what it had heard.)
        if key.startswith("truth") and h and (t > h[-1][0] + 60.0 or (t == 0.0 and h[-1][0] > 1.0)):
            return
        h.append((t, m))

    def now(self):
        """The latest sim time heard."""
        return self.heard["truth2"][-1][0] if self.heard["truth2"] else 0.0

    def error(self, est_key, truth_key, after):
        """Errors of the estimates stamped after `after` against the ground truth of robot1
        ("truth1") or robot2 ("truth2") at the nearest stamp."""
        truth = self.heard[truth_key]
        stamps = [t for t, _ in truth]
        out = []
        for t, m in self.heard[est_key]:
            if t > after and truth:
                i = bisect.bisect_left(stamps, t)
                g = min(truth[max(i - 1, 0):i + 1], key=lambda e: abs(e[0] - t))[1].pose.pose.position
                p = m.pose.pose.position
                out.append(math.hypot(p.x - g.x, p.y - g.y))
        return out

    def kill(self, name):
        p = self.procs[name]
        p.kill()
        p.wait(10)
        return self.now()

    def restart(self, name, *extra):
        self.procs[name] = self.ros.start(*self.cmds[name], *extra)
        return self.procs[name]

    def others_alive(self, but=None):
        dead = {k: p.returncode for k, p in self.procs.items() if k != but and p.poll() is not None}
        assert not dead, (dead, {k: output(self.procs[k])[-2000:] for k in dead})

    def moving(self, key, seconds=1.0):
        """Distance robot `key` covered over the last `seconds` of sim time."""
        h = self.heard[key]
        t1 = h[-1][0] if h else 0.0
        old = next((m for t, m in reversed(h) if t <= t1 - seconds), None)
        if old is None:
            return 0.0  # not heard for that long yet
        a, b = old.pose.pose.position, h[-1][1].pose.pose.position
        return math.hypot(a.x - b.x, a.y - b.y)


@pytest.mark.serial
def test_each_node_killed_and_restarted_the_others_run_on_and_it_catches_up(ros):
    team = Team(ros)
    ros.wait_for(lambda: team.now() > 6.0 and team.heard["coop"] and team.heard["slam"] and team.heard["map"]
                 and team.moving("truth2") > 0.1, timeout=30, what="the team running, robot2 on its lanes")

    # The controller: its robot stops (the simulator's watchdog), the restarted controller
    # picks up the latched plan and drives on.
    killed = team.kill("controller")
    ros.wait_for(lambda: team.now() > killed + 1.5, what="sim time after killing the controller")
    team.others_alive(but="controller")
    assert team.moving("truth2", 0.5) < 0.02, "robot2 kept driving without its controller"
    assert "robot2: no command for 0.5 s: stopped" in output(team.procs["sim"])
    ctl = team.restart("controller")
    ros.wait_for(lambda: team.heard["cmd"][-1][0] > killed + 2.0 and team.moving("truth2", 1.0) > 0.1,
                 timeout=20, what="robot2 driving again under the restarted controller")
    assert "following a path" in output(ctl)
    print(f"controller restarted: robot2 drives on ({team.moving('truth2', 1.0):.2f} m in the last second)")

    # SLAM: the restarted node maps again; its map is latched for a subscriber that joins
    # after it was published.
    killed = team.kill("slam")
    ros.wait_for(lambda: team.now() > killed + 1.0, what="sim time after killing SLAM")
    team.others_alive(but="slam")
    assert team.error("rtls", "truth1", killed)  # the localizer did not notice
    team.restart("slam")
    ros.wait_for(lambda: team.heard["map"][-1][0] > killed and team.heard["slam"][-1][0] > killed + 1.0,
                 timeout=20, what="a map and poses from the restarted SLAM")
    late = []
    ros.node.create_subscription(OccupancyGrid, "/robot1/map", late.append, LATCHED)
    ros.wait_for(lambda: late and stamp(late[-1].header) > killed, timeout=5, what="the latched map, late")
    slam_err = team.error("slam", "truth1", killed)
    occupied = sum(v > 65 for v in late[-1].data)
    print(f"slam restarted: late subscriber got a {late[-1].info.width} x {late[-1].info.height} map "
          f"({occupied} occupied cells); slam/pose error max {max(slam_err):.3f} m")
    assert occupied > 50 and max(slam_err) < 0.1, (occupied, max(slam_err))

    # The localizer: restarted mid-run, it localizes robot1 again from the bearings.
    killed = team.kill("localizer")
    ros.wait_for(lambda: team.now() > killed + 1.0, what="sim time after killing the localizer")
    team.others_alive(but="localizer")
    team.restart("localizer")
    ros.wait_for(lambda: len(team.error("rtls", "truth1", killed + 2.0)) > 10, timeout=20,
                 what="estimates from the restarted localizer")
    rtls_err = team.error("rtls", "truth1", killed + 2.0)
    print(f"localizer restarted: rtls/pose error max {max(rtls_err):.3f} m over {len(rtls_err)} estimates")
    assert max(rtls_err) < 0.15, rtls_err

    # The cooperative PF: restarted without a prior, it finds robot2 again from robot1's
    # observations.
    killed = team.kill("coop_pf")
    ros.wait_for(lambda: team.now() > killed + 1.0, what="sim time after killing the coop PF")
    team.others_alive(but="coop_pf")
    team.restart("coop_pf")
    ros.wait_for(lambda: len(team.error("coop", "truth2", killed + 4.0)) > 10, timeout=20,
                 what="estimates from the restarted coop PF")
    coop_err = team.error("coop", "truth2", killed + 4.0)
    print(f"coop_pf restarted: coop/pose error mean {sum(coop_err) / len(coop_err):.3f} m, max {max(coop_err):.3f} m")
    assert sum(coop_err) / len(coop_err) < 0.2 and max(coop_err) < 0.5, coop_err
    team.others_alive()
    for k in ("sim", "localizer", "slam", "controller", "coop_pf"):
        assert "panicked" not in output(team.procs[k]), k


def test_one_message_stamped_0_or_an_hour_ahead_erases_nothing(ros):
    """rclpy's default header (stamp 0) and a stamp an hour ahead, on every stateful input
    of the running team: each node drops them with a warning and restarts nothing."""
    team = Team(ros)
    ros.wait_for(lambda: team.now() > 8.0 and team.heard["coop"] and team.heard["slam"] and team.heard["map"],
                 timeout=30, what="the team running")
    t_in = team.now()
    pubs = [(ros.node.create_publisher(Odometry, f"/{r}/{topic}", RELIABLE), Odometry)
            for r, topic in (("robot1", "odom"), ("robot2", "odom"), ("robot2", "ground_truth"))]
    pubs.append((ros.node.create_publisher(LaserScan, "/robot1/scan", BEST_EFFORT), LaserScan))
    ros.wait_for(lambda: all(p.get_subscription_count() > 0 for p, _ in pubs), what="the nodes' subscriptions")
    for bad in (0.0, t_in + 3600.0):
        for p, t in pubs:
            m = t()
            set_stamp(m.header, bad, "robot1/odom" if t is Odometry else "robot1/base_laser")
            if t is Odometry:
                m.pose.pose.orientation.w = 1.0
            else:
                m.angle_min, m.angle_increment, m.range_max = -1.5, 0.01, 5.0
                m.ranges = [2.0] * 300
            p.publish(m)
        ros.spin(0.2)
    ros.wait_for(lambda: team.now() > t_in + 4.0, timeout=20, what="4 s more of the run")
    team.others_alive()
    for k in ("localizer", "slam", "controller", "coop_pf"):
        out = output(team.procs[k])
        assert "time went back" not in out, (k, warnings_of(out)[-10:])
    for k in ("localizer", "slam", "coop_pf"):
        assert "ignored" in output(team.procs[k]), (k, warnings_of(output(team.procs[k]))[-10:])
    # Outputs go on and stay right.
    rtls_err = team.error("rtls", "truth1", t_in + 1.0)
    coop_err = team.error("coop", "truth2", t_in + 1.0)
    slam_err = team.error("slam", "truth1", t_in + 1.0)
    print(f"after the bad stamps: rtls/pose max error {max(rtls_err):.3f} m, slam/pose {max(slam_err):.3f} m, "
          f"coop/pose mean {sum(coop_err) / len(coop_err):.3f} m")
    assert max(rtls_err) < 0.15 and max(slam_err) < 0.1, (rtls_err, slam_err)
    assert sum(coop_err) / len(coop_err) < 0.2, coop_err


@pytest.mark.serial
def test_simulator_restarted_under_the_running_team(ros):
    team = Team(ros)
    ros.wait_for(lambda: team.now() > 8.0 and team.heard["coop"] and team.heard["slam"], timeout=30,
                 what="the team running")
    team.kill("sim")
    ros.spin(1.0)  # what the nodes still had queued comes out
    team.others_alive(but="sim")
    for h in team.heard.values():
        h.clear()
    # The new simulator starts again at time 0, the robots at their start poses.
    team.restart("sim")
    ros.wait_for(lambda: len(team.error("rtls", "truth1", 2.0)) > 10 and len(team.error("coop", "truth2", 3.0)) > 10
                 and len(team.error("slam", "truth1", 1.0)) > 3 and team.heard["cmd"],
                 timeout=30, what="every node's output after the simulator's restart")
    team.others_alive()
    rtls_err, coop_err = team.error("rtls", "truth1", 2.0), team.error("coop", "truth2", 3.0)
    slam_err = team.error("slam", "truth1", 1.0)
    print(f"after the simulator's restart: rtls/pose max error {max(rtls_err):.3f} m, slam/pose {max(slam_err):.3f} m, "
          f"coop/pose mean {sum(coop_err) / len(coop_err):.3f} m (max {max(coop_err):.3f} m)")
    assert max(rtls_err) < 0.15 and max(slam_err) < 0.1, (rtls_err, slam_err)
    assert sum(coop_err) / len(coop_err) < 0.2 and max(coop_err) < 0.5, coop_err
    # Each node took time going back for a reset, and said so.
    said = {"localizer": "odometry time went back", "slam": "time went back", "coop_pf": "time went back",
            "controller": "odometry time went back"}
    for k, text in said.items():
        assert text in output(team.procs[k]), (k, warnings_of(output(team.procs[k]))[-10:])


# ---------------------------------------------------------------------------------------
# Load: 16 robots in real time, a localizer each


@pytest.mark.serial
@pytest.mark.exclusive
def test_sixteen_robots_in_real_time_nobody_falls_behind(ros):
    import sys
    from conftest import ROOT
    sys.path.insert(0, str(ROOT / "launch_scripts" / "bench"))
    import load
    names = load.robot_names(16)
    procs = [ros.start("multibot_sim", *load.sim_args(16))]
    procs += [ros.start("multibot_localizer", *load.localizer_args(n)) for n in names]
    ros.wait_node("sim", "/")
    # Every localizer in this node's graph before subscribing (17 participants started
    # together: issue 17's discovery miss, fixed, was most likely here).
    for n in names:
        ros.wait_node("localizer", f"/{n}")
    rec = load.Recorder(ros.node, names)
    rec.on = True
    try:
        ros.wait_for(rec.everyone_heard, timeout=40, what="odometry and a pose from every robot")
    except AssertionError:
        silent = [n for n in names if not rec.odom[n] or not rec.pose[n]]
        raise AssertionError(f"nothing heard from {silent} (odom/pose) within 40 s; this node sees "
                             f"{len(ros.node.get_node_names_and_namespaces())} nodes; their logs: "
                             + " | ".join(output(procs[1 + names.index(n)])[-300:] for n in silent[:3]))
    ros.spin(1.0)
    rec.start()
    ros.spin(8.0)
    rec.stop()
    r = rec.report()
    print(f"16 robots, 16 localizers: {r['real_time_factor']:.3f} x real time; odom {r['odom_rate_min']:.1f}-"
          f"{r['odom_rate_max']:.1f} Hz per robot, rtls/pose {r['pose_rate_min']:.1f}-{r['pose_rate_max']:.1f} Hz; "
          f"latency P50/P90/P99 odom {[round(x, 1) for x in r['odom_latency_ms'][:3]]} ms, "
          f"rtls/pose {[round(x, 1) for x in r['pose_latency_ms'][:3]]} ms (this rclpy subscriber shares the cores)")
    dead = [p.args[0] for p in procs if p.poll() is not None]
    assert not dead, dead
    # Generous bounds: the 2 cores are shared with other work (and with this subscriber;
    # with a load average of 17 the bench measured 0.99 x real time and 42-44 Hz).
    assert 0.8 < r["real_time_factor"] < 1.2, r
    assert r["odom_rate_min"] > 35.0 and r["odom_stamp_rate_min"] > 40.0, r  # 50 Hz published
    assert r["pose_rate_min"] > 6.0, r  # every camera frame, 10 Hz
    for p in procs:
        assert "panicked" not in output(p) and "ERROR" not in output(p), output(p)[-2000:]
