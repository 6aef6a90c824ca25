"""Team exploration over DDS: two robots at the two ends of the office corridor, each with
SLAM, a controller on slam/pose and an explorer that plans on the team map
(multibot_map_merge fusing both SLAM maps) and ranks frontiers near its teammate's goal last.
The team map covers more of the ground-truth free space than either robot's own map, the two
robots do not chase the same frontier, and the map-merge node refuses bad maps with a warning."""
import math
import time

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy

from conftest import LATCHED, output
from test_explorer import explored_share

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
STARTS = {"robot1": (3.0, 8.0, 0.0), "robot2": (17.0, 8.0, math.pi)}
BUDGET = 40.0  # s of simulated time


@pytest.mark.serial
def test_two_robots_share_a_map_and_split_the_frontiers(ros):
    xs, ys, yaws = ([str(s[k]) for s in STARTS.values()] for k in range(3))
    ros.start("multibot_sim", "--ros-args", "-p", "world:=office", "-p", "robots:=[robot1, robot2]",
              "-p", f"robot_x:=[{', '.join(xs)}]", "-p", f"robot_y:=[{', '.join(ys)}]",
              "-p", f"robot_yaw:=[{', '.join(yaws)}]", "-p", "high_level:=[true, true]", "-p", "real_time_factor:=1.5")
    merge = ros.start("multibot_map_merge", "--ros-args", "-p", "robots:=[robot1, robot2]")
    explorers = []
    for r, (x, y, yaw) in STARTS.items():
        other = [o for o in STARTS if o != r][0]
        ns = ["--ros-args", "-r", f"__ns:=/{r}", "-p", "use_sim_time:=true"]
        ros.start("multibot_slam", *ns, "-p", f"initial_x:={x}", "-p", f"initial_y:={y}", "-p", f"initial_yaw:={yaw}")
        ros.start("multibot_controller", *ns, "-p", "mode:=kinematic", "-p", "pose_topic:=slam/pose",
                  "-p", "pose_type:=pose_with_covariance")
        explorers.append(ros.start("multibot_explorer", *ns, "-r", "map:=/map", "-p", f"team:=[{other}]",
                                   "-p", "utility:=shannon_renyi"))
    # Every publisher this test listens to, in the test's graph before it subscribes.
    ros.wait_node("map_merge")
    ros.wait_node("sim")
    for r in STARTS:
        ros.wait_node("slam", f"/{r}")
        ros.wait_node("explorer", f"/{r}")
    world, team, own, goals = [], [], {r: [] for r in STARTS}, {r: [] for r in STARTS}
    ros.node.create_subscription(OccupancyGrid, "/sim/world", world.append, LATCHED)
    ros.node.create_subscription(OccupancyGrid, "/map", team.append, LATCHED)
    for r in STARTS:
        ros.node.create_subscription(OccupancyGrid, f"/{r}/map", own[r].append, LATCHED)
        ros.node.create_subscription(PoseStamped, f"/{r}/goal", goals[r].append, RELIABLE)
    def missing():
        topics = {"/sim/world": world, "/map": team}
        topics.update({f"/{r}/map": own[r] for r in STARTS})
        topics.update({f"/{r}/goal": goals[r] for r in STARTS})
        return [t for t, got in topics.items() if not got]
    started = time.monotonic()
    try:
        ros.wait_for(lambda: not missing(), timeout=40,
                     what="the world, the team map, both SLAM maps and both robots' goals")
    except AssertionError as e:
        raise AssertionError(f"{e}; nothing yet on {missing()}") from None
    print(f"[test_team] every topic after {time.monotonic() - started:.1f} s")
    stamp = lambda m: m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
    t0 = stamp(team[-1])
    ros.wait_for(lambda: stamp(team[-1]) - t0 > BUDGET, timeout=BUDGET * 3, what=f"{BUDGET} s of team exploration")
    shares = {r: explored_share(own[r][-1], world[0]) for r in STARTS}
    merged = explored_share(team[-1], world[0])
    # Goals: how often were the two robots' current goals within 2 m of each other?
    events = sorted([(stamp(g), r, g.pose.position) for r in STARTS for g in goals[r]], key=lambda e: e[0])
    current, close, total = {}, 0, 0
    for _, r, p in events:
        current[r] = p
        if len(current) == 2:
            total += 1
            a, b = current.values()
            close += math.hypot(a.x - b.x, a.y - b.y) < 2.0
    print(f"team exploration over DDS, {BUDGET:.0f} s: own maps {shares}, team map {merged:.3f}; "
          f"goals within 2 m of the teammate's: {close}/{total}")
    assert merged > max(shares.values()) + 0.05, (merged, shares)
    assert merged > 0.3, merged
    assert total >= 2 and close <= total // 3, (close, total)
    assert all(e.poll() is None for e in explorers) and merge.poll() is None
    assert "ERROR" not in output(merge)


def test_map_merge_refuses_bad_maps(ros):
    merge = ros.start("multibot_map_merge", "--ros-args", "-p", "robots:=[robot1, robot2]")
    ros.wait_node("map_merge")
    team = []
    ros.node.create_subscription(OccupancyGrid, "/map", team.append, LATCHED)
    pubs = {r: ros.node.create_publisher(OccupancyGrid, f"/{r}/map", LATCHED) for r in ("robot1", "robot2")}
    ros.wait_for(lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), what="the merge subscriptions")

    def grid(x0, values, frame="map", res=0.5):
        m = OccupancyGrid()
        m.header.frame_id = frame
        m.info.resolution, m.info.width, m.info.height = res, len(values), 1
        m.info.origin.position.x = x0
        m.info.origin.orientation.w = 1.0
        m.data = values
        return m

    pubs["robot1"].publish(grid(0.0, [0, 100]))
    pubs["robot2"].publish(grid(0.5, [100, 0]))
    ros.wait_for(lambda: team and team[-1].info.width == 3, what="the merged map of both")
    assert list(team[-1].data) == [2, 100, 2]  # log-odds of 98 % twice: 99.96 %
    # Bad maps: wrong length, wrong frame, other resolution; warned about, the last good map kept.
    bad = grid(0.0, [0, 0])
    bad.info.width = 3
    pubs["robot2"].publish(bad)
    ros.wait_for(lambda: "robot2's map ignored" in output(merge), what="the warning for a bad map")
    pubs["robot2"].publish(grid(0.0, [0], frame="robot2/odom"))
    ros.wait_for(lambda: "frame 'robot2/odom'" in output(merge), what="the warning for a wrong frame")
    pubs["robot2"].publish(grid(0.0, [0], res=0.05))
    ros.wait_for(lambda: "resolution" in output(merge), what="the warning for another resolution")
    ros.spin(1.0)
    assert merge.poll() is None
    # Correct input resumes: robot2's map replaced.
    pubs["robot2"].publish(grid(1.0, [0]))
    ros.wait_for(lambda: team[-1].info.width == 3 and team[-1].data[1] == 98 and team[-1].data[2] == 2,
                 what="the merge of the corrected maps")
