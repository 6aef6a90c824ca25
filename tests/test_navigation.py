"""Team navigation over DDS (multibot_controller's navigation layer, `local_planner: dwa`):
the simulator on small map_server worlds written here, kinematic robots navigating on their
ground-truth pose with the world map as the costmap's static layer, plans published by the
test. Each test checks what a user would: the robots get where they were sent, nobody is
ever in contact (/sim/collisions stays silent), and the navigation status tells what
happened (yields, recoveries, warnings for bad teammate data)."""
import math
import time

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from multibot_msgs.msg import Collision, NavigationStatus
from nav_msgs.msg import Odometry, Path
from rclpy.qos import QoSProfile, ReliabilityPolicy

from conftest import LATCHED, output

# A team on both cores: one at a time (see tests/conftest.py).
pytestmark = pytest.mark.serial

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
RTF = 2.0


def write_world(path, w, h, blocks):
    """A closed w x h m world at 5 cm with `blocks` ([x0, y0, x1, y1] m) occupied, as
    map_server PGM + YAML; returns the YAML's path."""
    res = 0.05
    nx, ny = int(round(w / res)), int(round(h / res))
    xs = (np.arange(nx) + 0.5) * res
    ys = (np.arange(ny) + 0.5) * res
    X, Y = np.meshgrid(xs, ys)
    occ = (X < 0.1) | (Y < 0.1) | (X > w - 0.1) | (Y > h - 0.1)
    for x0, y0, x1, y1 in blocks:
        occ |= (X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)
    img = np.where(occ, 0, 254).astype(np.uint8)[::-1]
    pgm = path.with_suffix(".pgm")
    with open(pgm, "wb") as f:
        f.write(f"P5\n{nx} {ny}\n255\n".encode())
        f.write(img.tobytes())
    yaml = path.with_suffix(".yaml")
    yaml.write_text(f"image: {pgm.name}\nmode: trinary\nresolution: {res}\norigin: [0.0, 0.0, 0.0]\n"
                    "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return yaml


def door_world(tmp_path, door=0.6):
    """10 x 4 m, a wall at x = 5 with a door `door` m wide at y = 2 (one robot wide)."""
    h = door / 2
    return write_world(tmp_path / "door", 10.0, 4.0, [[4.9, 0.0, 5.1, 2.0 - h], [4.9, 2.0 + h, 5.1, 4.0]])


class Team:
    """The simulator and one controller per navigating robot; collects ground truth,
    navigation statuses and contacts."""

    def __init__(self, ros, world, starts, navigating, extra=()):
        self.ros = ros
        names = list(starts)
        f = lambda k: ", ".join(f"{starts[n][k]:.3f}" for n in names)  # noqa: E731
        ros.start("multibot_sim", "--ros-args", "-p", f"world_file:={world}", "-p", f"robots:=[{', '.join(names)}]",
                  "-p", f"robot_x:=[{f(0)}]", "-p", f"robot_y:=[{f(1)}]", "-p", f"robot_yaw:=[{f(2)}]",
                  "-p", f"real_time_factor:={RTF}")
        self.controllers = {}
        for r in navigating:
            mates = [m for m in navigating if m != r] + list(extra)
            self.controllers[r] = ros.start(
                "multibot_controller", "--ros-args", "-r", f"__ns:=/{r}", "-p", "use_sim_time:=true",
                "-p", "mode:=kinematic", "-p", "pose_topic:=ground_truth", "-p", "pose_type:=odometry",
                "-p", "map_topic:=/sim/world", "-p", f"team:=[{', '.join(mates)}]")
        ros.wait_node("sim")
        for r in navigating:
            ros.wait_node("controller", f"/{r}")
        self.gt = {r: [] for r in names}
        self.status = {r: [] for r in navigating}
        self.contacts = []
        for r in names:
            ros.node.create_subscription(Odometry, f"/{r}/ground_truth", self.gt[r].append, RELIABLE)
        for r in navigating:
            ros.node.create_subscription(NavigationStatus, f"/{r}/nav/status", self.status[r].append, RELIABLE)
        ros.node.create_subscription(Collision, "/sim/collisions", self.contacts.append, RELIABLE)
        self.plans = {r: ros.node.create_publisher(Path, f"/{r}/plan", LATCHED) for r in navigating}
        ros.wait_for(lambda: all(self.gt.values()) and all(self.status.values()), timeout=30,
                     what="ground truth and every nav/status")

    def send(self, robot, points):
        path = Path()
        path.header.frame_id = "map"
        for k in range(len(points) - 1):
            (x0, y0), (x1, y1) = points[k], points[k + 1]
            n = max(1, int(math.ceil(math.hypot(x1 - x0, y1 - y0) / 0.2)))
            for i in range(n + (k == len(points) - 2)):
                p = PoseStamped()
                p.header.frame_id = "map"
                p.pose.position.x = x0 + (x1 - x0) * i / n
                p.pose.position.y = y0 + (y1 - y0) * i / n
                p.pose.orientation.w = 1.0
                path.poses.append(p)
        self.plans[robot].publish(path)

    def pos(self, r):
        p = self.gt[r][-1].pose.pose.position
        return p.x, p.y

    def now(self):
        m = self.gt[next(iter(self.gt))][-1]
        return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9

    def arrived(self, r):
        return bool(self.status[r]) and self.status[r][-1].state == NavigationStatus.STATE_ARRIVED

    def run_until(self, done, sim_seconds, what):
        t0 = self.now()
        self.ros.wait_for(lambda: done() or self.now() - t0 > sim_seconds, timeout=sim_seconds / RTF * 2 + 20,
                          what=what)
        return self.now() - t0

    def separation(self, a, b, radius=0.18):
        """Smallest footprint gap between robots a and b over the run (ground truth)."""
        ta = np.array([[m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.pose.pose.position.x,
                        m.pose.pose.position.y] for m in self.gt[a]])
        tb = np.array([[m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.pose.pose.position.x,
                        m.pose.pose.position.y] for m in self.gt[b]])
        ts = np.arange(max(ta[0, 0], tb[0, 0]), min(ta[-1, 0], tb[-1, 0]), 0.05)
        d = np.hypot(np.interp(ts, ta[:, 0], ta[:, 1]) - np.interp(ts, tb[:, 0], tb[:, 1]),
                     np.interp(ts, ta[:, 0], ta[:, 2]) - np.interp(ts, tb[:, 0], tb[:, 2]))
        return float(d.min()) - 2 * radius


def test_two_robots_head_on_through_a_one_robot_door_both_pass_without_contact(ros, tmp_path):
    world = door_world(tmp_path)
    starts = {"robot1": (1.5, 2.0, 0.0), "robot2": (8.5, 2.0, math.pi)}
    team = Team(ros, world, starts, list(starts))
    team.send("robot1", [(1.5, 2.0), (4.5, 2.0), (5.5, 2.0), (8.5, 2.3)])
    team.send("robot2", [(8.5, 2.0), (5.5, 2.0), (4.5, 2.0), (1.5, 1.7)])
    took = team.run_until(lambda: team.arrived("robot1") and team.arrived("robot2"), 90, "both robots through")
    s1, s2 = team.status["robot1"][-1], team.status["robot2"][-1]
    print(f"[test_navigation] door: {took:.1f} s; robot1 at {team.pos('robot1')}, yields {s1.yields}, recoveries "
          f"{s1.recoveries}; robot2 at {team.pos('robot2')}, yields {s2.yields}, recoveries {s2.recoveries}; "
          f"gap {team.separation('robot1', 'robot2'):.3f} m; contacts {len(team.contacts)}")
    assert not team.contacts, [(c.robot, c.obstacle, c.other_robot) for c in team.contacts]
    assert team.arrived("robot1") and team.arrived("robot2"), (team.pos("robot1"), team.pos("robot2"))
    assert team.pos("robot1")[0] > 7.5 and team.pos("robot2")[0] < 2.5
    assert s1.yields + s2.yields >= 1, "one of them gave the other the way"
    assert team.separation("robot1", "robot2") > 0.0


def test_three_robots_meeting_at_a_junction_all_get_through(ros, tmp_path):
    # A plus of 1.2 m corridors centred at (5, 5).
    world = write_world(tmp_path / "junction", 10.0, 10.0,
                        [[0, 0, 4.4, 4.4], [5.6, 0, 10, 4.4], [0, 5.6, 4.4, 10], [5.6, 5.6, 10, 10]])
    starts = {"robot1": (1.0, 5.0, 0.0), "robot2": (9.0, 5.0, math.pi), "robot3": (5.0, 1.0, math.pi / 2)}
    team = Team(ros, world, starts, list(starts))
    team.send("robot1", [(1.0, 5.0), (9.0, 5.0)])
    team.send("robot2", [(9.0, 5.0), (5.0, 5.0), (5.0, 9.0)])
    team.send("robot3", [(5.0, 1.0), (5.0, 5.0), (1.0, 5.0)])
    took = team.run_until(lambda: all(team.arrived(r) for r in starts), 120, "all three through the junction")
    print(f"[test_navigation] junction: {took:.1f} s; " + "; ".join(
        f"{r} at ({team.pos(r)[0]:.2f}, {team.pos(r)[1]:.2f}) yields {team.status[r][-1].yields}" for r in starts))
    assert not team.contacts, [(c.robot, c.obstacle, c.other_robot) for c in team.contacts]
    assert all(team.arrived(r) for r in starts), {r: team.pos(r) for r in starts}


def test_a_teammate_parked_in_the_doorway_is_never_pushed_and_a_robot_at_a_wall_backs_out(ros, tmp_path):
    world = door_world(tmp_path)
    # robot1 faces the wall 2.5 cm from touching it; robot2 stands in the door (no controller).
    starts = {"robot1": (4.9 - 0.18 - 0.025, 1.0, 0.0), "robot2": (5.0, 2.0, 0.0)}
    team = Team(ros, world, starts, ["robot1"])
    x0 = team.pos("robot1")[0]
    team.send("robot1", [team.pos("robot1"), (3.5, 1.5), (4.5, 2.0), (5.5, 2.0), (8.5, 2.0)])
    team.run_until(lambda: False, 40, "40 s of a shut door")
    s = team.status["robot1"][-1]
    log = output(team.controllers["robot1"])
    print(f"[test_navigation] parked teammate: robot1 at {team.pos('robot1')}, state {s.state}, recoveries "
          f"{s.recoveries}, contacts {len(team.contacts)}")
    assert not team.contacts, [(c.robot, c.obstacle, c.other_robot) for c in team.contacts]
    assert team.pos("robot1")[0] < x0 - 0.1 or team.pos("robot1")[1] > 1.2, "it left the wall"
    assert not team.arrived("robot1"), "the door is shut"
    assert s.recoveries >= 1 and "recovery" in log, log[-2000:]
    assert team.separation("robot1", "robot2") > 0.02


def test_a_teammate_in_the_corridor_is_avoided_and_bad_teammate_statuses_are_ignored(ros, tmp_path):
    world = write_world(tmp_path / "corridor", 10.0, 2.4, [])
    starts = {"robot1": (1.0, 1.2, 0.0)}
    team = Team(ros, world, starts, ["robot1"], extra=["robot2"])
    fake = ros.node.create_publisher(NavigationStatus, "/robot2/nav/status", RELIABLE)

    def status(x, y, frame="map", age=0.0):
        m = NavigationStatus()
        t = team.now() - age
        m.header.stamp.sec, m.header.stamp.nanosec = int(t), int((t % 1) * 1e9)
        m.header.frame_id = frame
        m.robot, m.state, m.radius = "robot2", NavigationStatus.STATE_IDLE, 0.18
        m.pose.position.x, m.pose.position.y, m.pose.orientation.w = x, y, 1.0
        return m

    team.send("robot1", [(1.0, 1.2), (9.0, 1.2)])
    # A teammate standing on the path at x = 5 (only in its status: the laser cannot see
    # it, so only the costmap's teammate layer keeps robot1 off it), and bad statuses that
    # must change nothing: NaN, an hour old, another frame.
    closest = math.inf
    end = time.monotonic() + 60
    while not team.arrived("robot1") and time.monotonic() < end:
        fake.publish(status(5.0, 1.2))
        fake.publish(status(float("nan"), 1.2))
        fake.publish(status(2.0, 1.2, age=3600.0))
        fake.publish(status(2.0, 1.2, frame="odom"))
        ros.spin(0.05)
        x, y = team.pos("robot1")
        closest = min(closest, math.hypot(x - 5.0, y - 1.2))
    log = output(team.controllers["robot1"])
    print(f"[test_navigation] corridor: closest to the standing teammate {closest:.2f} m; at {team.pos('robot1')}")
    assert team.arrived("robot1"), team.pos("robot1")
    assert closest > 0.36 + 0.03, "kept clear of the teammate's footprint"
    for warning in ("robot2's nav/status ignored: non-finite", "s old: ignored", "in frame 'odom'"):
        assert warning in log, (warning, log[-3000:])
    assert not team.contacts


def test_a_goal_pose_is_planned_round_a_wall_on_the_map(ros, tmp_path):
    """A user's goal (RViz's "2D Goal Pose" on the robot's `goal_pose`) behind a wall: the
    controller plans on the world map (A*) over the wall's end, and the robot gets there
    without contact; a goal deep in an obstacle is refused with a warning and changes nothing."""
    # 10 x 6 m, a wall at x = 5 from the floor to y = 4.5 (the way is over its top), and a
    # 2.5 m block in the north-east.
    world = write_world(tmp_path / "wall", 10.0, 6.0, [[4.9, 0.0, 5.1, 4.5], [7.0, 3.0, 9.5, 5.5]])
    starts = {"robot1": (2.0, 1.0, 0.0)}
    team = Team(ros, world, starts, list(starts))
    pub = ros.node.create_publisher(PoseStamped, "/robot1/goal_pose", RELIABLE)
    ros.wait_for(lambda: pub.get_subscription_count() > 0, timeout=10, what="the controller on goal_pose")
    ros.spin(1.0)   # the world map (latched) reaches the controller with its subscription

    def goal(x, y):
        g = PoseStamped()
        g.header.frame_id = "map"
        g.pose.position.x, g.pose.position.y, g.pose.orientation.w = x, y, 1.0
        pub.publish(g)
    goal(8.25, 4.25)   # inside the block, 1.25 m from free space
    ros.spin(1.5)
    assert math.hypot(team.pos("robot1")[0] - 2.0, team.pos("robot1")[1] - 1.0) < 0.05
    goal(8.0, 1.0)
    took = team.run_until(lambda: team.arrived("robot1"), 90, "robot1 at its goal_pose")
    x, y = team.pos("robot1")
    print(f"[test_navigation] goal_pose round the wall: {took:.1f} s, at ({x:.2f}, {y:.2f})")
    assert team.arrived("robot1") and math.hypot(x - 8.0, y - 1.0) < 0.3, (x, y)
    assert max(m.pose.pose.position.y for m in team.gt["robot1"]) > 4.5, "went over the wall's top"
    assert not team.contacts, [(c.robot, c.obstacle) for c in team.contacts]
    log = output(team.controllers["robot1"])
    assert "not planned: the goal is in an obstacle" in log and "goal_pose (8.00, 1.00): planned" in log, log[-3000:]
