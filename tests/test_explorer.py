"""The exploration planner node over DDS. In the office world (simulator + SLAM + controller
on slam/pose + explorer with the Shannon-Renyi utility) the explored share of the
ground-truth free space grows past a stated bound within the time budget, the status carries
candidates with consistent utilities, sigma and alpha, and plan / goal / frontiers are
published. On hand-made maps: an all-unknown map, a robot inside an obstacle, an unreachable
frontier, a fully explored room and malformed input each give a clear status or warning, and
the node keeps running."""
import math
import subprocess

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from multibot_msgs.msg import ExplorationStatus
from nav_msgs.msg import OccupancyGrid, Path
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

from conftest import LATCHED, binary, output

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
START = (3.0, 8.0)
BUDGET = 60.0  # s of simulated time


def explored_share(est, truth):
    """Ground-truth free cells whose centre the SLAM map has as free (p <= 0.35)."""
    r, (ox, oy) = est.info.resolution, (est.info.origin.position.x, est.info.origin.position.y)
    tr, (tx, ty) = truth.info.resolution, (truth.info.origin.position.x, truth.info.origin.position.y)
    free = hit = 0
    for j in range(truth.info.height):
        for i in range(truth.info.width):
            if truth.data[j * truth.info.width + i] != 0:
                continue
            free += 1
            x, y = tx + (i + 0.5) * tr, ty + (j + 0.5) * tr
            a, b = int(math.floor((x - ox) / r)), int(math.floor((y - oy) / r))
            if 0 <= a < est.info.width and 0 <= b < est.info.height:
                v = est.data[b * est.info.width + a]
                hit += 0 <= v <= 35
    return hit / free


@pytest.mark.serial
def test_the_explored_share_grows_in_the_office(ros):
    ros.start("multibot_sim", "--ros-args", "-p", "world:=office", "-p", "robots:=[robot1]",
              "-p", f"robot_x:=[{START[0]}]", "-p", f"robot_y:=[{START[1]}]", "-p", "robot_yaw:=[0.0]",
              "-p", "real_time_factor:=2.0")
    ros.start("multibot_slam", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
              "-p", f"initial_x:={START[0]}", "-p", f"initial_y:={START[1]}")
    ros.start("multibot_controller", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
              "-p", "mode:=kinematic", "-p", "pose_topic:=slam/pose", "-p", "pose_type:=pose_with_covariance",
              "-p", "follower.max_speed:=0.4")
    explorer = ros.start("multibot_explorer", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
                         "-p", "utility:=shannon_renyi", "-p", "criterion:=a")
    ros.wait_node("explorer", "/robot1")
    statuses, maps, world, plans, goals, frontiers, clock = [], [], [], [], [], [], []
    ros.node.create_subscription(ExplorationStatus, "/robot1/exploration/status", statuses.append, RELIABLE)
    ros.node.create_subscription(OccupancyGrid, "/robot1/map", maps.append, LATCHED)
    ros.node.create_subscription(OccupancyGrid, "/sim/world", world.append, LATCHED)
    ros.node.create_subscription(Path, "/robot1/plan", plans.append, LATCHED)
    ros.node.create_subscription(PoseStamped, "/robot1/goal", goals.append, RELIABLE)
    ros.node.create_subscription(MarkerArray, "/robot1/frontiers", frontiers.append, RELIABLE)
    ros.node.create_subscription(PoseWithCovarianceStamped, "/robot1/slam/pose",
                                 lambda m: clock.append(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9), RELIABLE)
    ros.wait_for(lambda: world and maps and clock, timeout=30, what="the world, a map and slam/pose")
    t0 = clock[-1]
    first = explored_share(maps[-1], world[0])
    ros.wait_for(lambda: clock[-1] - t0 > BUDGET, timeout=BUDGET * 2, what=f"{BUDGET} s of exploration")
    ros.spin(2.5)  # the next map render
    last = explored_share(maps[-1], world[0])
    exploring = [s for s in statuses if s.state == ExplorationStatus.STATE_EXPLORING]
    print(f"office exploration over DDS: explored share {first:.3f} -> {last:.3f} in {BUDGET:.0f} s; "
          f"{len(exploring)} planning cycles, {len(plans)} plans, status shares "
          f"{[round(s.explored_share, 2) for s in exploring]}")
    # In-process (same world, start and utility) 40 s give 0.47; over DDS at 0.4 m/s, 60 s.
    assert last > first + 0.15 and last > 0.3, (first, last)
    assert exploring and len(plans) >= 2 and goals and frontiers
    s = exploring[-1]
    assert s.utility.startswith("shannon_renyi") and s.selected == 0 and s.candidates
    for c in s.candidates:
        # Renyi gain: non-negative, at most the Shannon sum of the same cells, alpha = 1 + 1/sigma.
        assert 0.0 <= c.utility <= c.information_gain + 1e-9, (c.utility, c.information_gain)
        assert c.sigma > 0 and abs(c.alpha - (1.0 + 1.0 / c.sigma)) < 1e-9 * c.alpha
        assert c.reachable and c.path_length > 0
    assert all(a.utility >= b.utility for a, b in zip(s.candidates, s.candidates[1:]))
    assert 0.0 < s.explored_share <= 1.0
    # The plan ends at the goal, in the map frame, and the goal is the best candidate's.
    p = plans[-1]
    assert p.header.frame_id == "map" and p.poses
    end = p.poses[-1].pose.position
    assert any(math.hypot(end.x - g.pose.position.x, end.y - g.pose.position.y) < 1e-6 for g in goals)
    markers = frontiers[-1].markers
    assert markers[0].action == 3 and any(m.ns == "frontiers" and m.points for m in markers)  # DELETEALL first
    assert "ERROR" not in output(explorer) and explorer.poll() is None


RES = 0.1


def grid_msg(rows, stamp=0.0):
    """An OccupancyGrid from rows of characters (top row first): '.' free, '#' occupied,
    '?' unknown; 0.1 m cells, origin (0, 0)."""
    m = OccupancyGrid()
    m.header.frame_id = "map"
    m.header.stamp.sec = int(stamp)
    m.info.resolution = RES
    m.info.height, m.info.width = len(rows), len(rows[0])
    m.info.origin.orientation.w = 1.0
    value = {".": 0, "#": 100, "?": -1}
    m.data = [value[c] for row in reversed(rows) for c in row]
    return m


def room(width, height, unknown_from=None, inner_wall=None):
    rows = []
    for j in range(height):
        row = ""
        for i in range(width):
            if i in (0, width - 1) or j in (0, height - 1) or i == inner_wall:
                row += "#"
            elif unknown_from is not None and i >= unknown_from:
                row += "?"
            else:
                row += "."
        rows.append(row)
    return rows


def pose_msg(x, y, t, var=0.01, frame="map"):
    m = PoseWithCovarianceStamped()
    m.header.frame_id = frame
    m.header.stamp.sec = int(t)
    m.header.stamp.nanosec = int((t - int(t)) * 1e9)
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.w = 1.0
    cov = [0.0] * 36
    for i in (0, 7, 35):
        cov[i] = var
    for i in (14, 21, 28):
        cov[i] = 1e6
    m.pose.covariance = cov
    return m


def test_bad_maps_and_poses_give_a_clear_status(ros):
    explorer = ros.start("multibot_explorer", "--ros-args", "-r", "__ns:=/robot1", "-p", "utility:=nearest",
                         "-p", "replan_period:=1.0")
    ros.wait_node("explorer", "/robot1")
    statuses, plans = [], []
    ros.node.create_subscription(ExplorationStatus, "/robot1/exploration/status", statuses.append, RELIABLE)
    ros.node.create_subscription(Path, "/robot1/plan", plans.append, LATCHED)
    maps = ros.node.create_publisher(OccupancyGrid, "/robot1/map", LATCHED)
    poses = ros.node.create_publisher(PoseWithCovarianceStamped, "/robot1/slam/pose", RELIABLE)
    ros.wait_for(lambda: statuses and statuses[-1].state == ExplorationStatus.STATE_WAITING_FOR_MAP,
                 what="waiting for the map")
    ros.wait_for(lambda: maps.get_subscription_count() > 0 and poses.get_subscription_count() > 0,
                 what="the explorer's subscriptions")
    clock = [0.0]

    def expect(grid, x, y, state, text):
        clock[0] += 2.0  # past replan_period: every pose after a new map runs a cycle
        maps.publish(grid_msg(grid))
        ros.spin(0.5)
        poses.publish(pose_msg(x, y, clock[0]))
        ros.wait_for(lambda: statuses[-1].state == state and text in statuses[-1].message,
                     what=f"state {state} '{text}' (last: {statuses[-1].state} '{statuses[-1].message}')")

    all_unknown = ["?" * 30] * 20
    expect(all_unknown, 1.5, 1.0, ExplorationStatus.STATE_WAITING_FOR_MAP, "no free cell")
    # A robot inside the wall.
    expect(room(30, 20, unknown_from=20), 0.05, 1.0, ExplorationStatus.STATE_ERROR, "occupied")
    # Frontier only behind a wall: none reachable.
    expect(room(40, 20, unknown_from=30, inner_wall=15), 0.8, 1.0,
           ExplorationStatus.STATE_NO_REACHABLE_FRONTIER, "none reachable")
    # A reachable frontier: exploring, with a plan.
    expect(room(40, 20, unknown_from=30), 0.8, 1.0, ExplorationStatus.STATE_EXPLORING, "goal")
    ros.wait_for(lambda: plans and plans[-1].poses, what="a plan")
    s = statuses[-1]
    assert s.utility == "nearest" and s.candidates and all(math.isnan(c.sigma) for c in s.candidates)
    # Everything seen: done, and the plan is emptied (the controller stops).
    expect(room(40, 20), 0.8, 1.0, ExplorationStatus.STATE_DONE, "exploration complete")
    ros.wait_for(lambda: plans and not plans[-1].poses, what="the empty (stop) plan")
    assert statuses[-1].explored_share == 1.0
    # Malformed input: warned about, the node keeps running and still plans.
    bad = grid_msg(room(40, 20, unknown_from=30))
    bad.data = bad.data[:-7]
    maps.publish(bad)
    poses.publish(pose_msg(float("nan"), 1.0, clock[0] + 0.1))
    poses.publish(pose_msg(0.8, 1.0, clock[0] + 0.2, var=-1.0))
    poses.publish(pose_msg(0.8, 1.0, clock[0] + 0.3, frame="robot1/odom"))
    ros.wait_for(lambda: all(w in output(explorer) for w in ("map ignored", "pose ignored", "frame 'robot1/odom'")),
                 what="warnings for the bad map, the NaN and non-PD poses and the wrong frame")
    expect(room(40, 20, unknown_from=30), 0.8, 1.0, ExplorationStatus.STATE_EXPLORING, "goal")
    assert explorer.poll() is None


def test_a_frontier_nearer_to_a_teammate_is_left_to_it(ros):
    """Division of the frontier by the teammates' poses: in a 10 m corridor unknown at both
    ends, robot1 at x = 5.5 alone heads for the east end (the nearer); with robot2 at x = 8
    the east end is robot2's region and robot1 goes west. A stale teammate pose, a NaN one
    and one in another frame are ignored with a warning (robot1 takes the east end again)."""
    explorer = ros.start("multibot_explorer", "--ros-args", "-r", "__ns:=/robot1", "-p", "utility:=nearest",
                         "-p", "replan_period:=1.0", "-p", "team:=[robot2]")
    ros.wait_node("explorer", "/robot1")
    statuses = []
    ros.node.create_subscription(ExplorationStatus, "/robot1/exploration/status", statuses.append, RELIABLE)
    maps = ros.node.create_publisher(OccupancyGrid, "/robot1/map", LATCHED)
    poses = ros.node.create_publisher(PoseWithCovarianceStamped, "/robot1/slam/pose", RELIABLE)
    mate = ros.node.create_publisher(PoseWithCovarianceStamped, "/robot2/slam/pose", RELIABLE)
    ros.wait_for(lambda: all(p.get_subscription_count() > 0 for p in (maps, poses, mate)),
                 what="the explorer's subscriptions")
    corridor = ["#" * 100] + ["?" * 10 + "." * 80 + "?" * 10] * 13 + ["#" * 100]
    maps.publish(grid_msg(corridor))
    ros.spin(0.5)

    def goal_x(t, teammate=None):
        if teammate is not None:
            mate.publish(teammate)
            ros.spin(0.5)
        n = len(statuses)
        poses.publish(pose_msg(5.5, 0.75, t))
        ros.wait_for(lambda: len(statuses) > n and statuses[-1].message.startswith("goal ("),
                     what=f"a planning cycle at t {t}")
        return float(statuses[-1].message.split("(")[1].split(",")[0])

    assert goal_x(2.0) > 8.0, statuses[-1].message
    assert goal_x(4.0, pose_msg(8.0, 0.75, 4.0)) < 2.0, statuses[-1].message
    assert goal_x(6.0) < 2.0, "2 s old: still robot2's region"
    assert goal_x(20.0) > 8.0, "16 s old: stale"
    assert goal_x(22.0, pose_msg(float("nan"), 0.75, 22.0)) > 8.0
    assert goal_x(24.0, pose_msg(8.0, 0.75, 24.0, frame="robot2/odom")) > 8.0
    assert goal_x(26.0, pose_msg(8.0, 0.75, 26.0)) < 2.0, "a good pose again"
    ros.wait_for(lambda: all(w in output(explorer) for w in ("pose is 16.0 s from mine", "robot2's pose ignored",
                                                              "frame 'robot2/odom'")),
                 what="warnings for the stale, NaN and wrong-frame teammate poses")
    assert explorer.poll() is None


def test_bad_parameters_are_refused():
    r = subprocess.run([binary("multibot_explorer"), "--ros-args", "-p", "utility:=bogus"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and "utility" in r.stderr + r.stdout
    r = subprocess.run([binary("multibot_explorer"), "--ros-args", "-p", "inflation_radius:=-1.0"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and "inflation_radius" in r.stderr + r.stdout
