"""The controller node over DDS against the simulator's dynamic (wheel-torque) drive: a
robot follows a published path within a stated bound with SFSMNN; tracking_error is
published; an empty path stops the robot; NaN teleop references, pose jumps and lost feedback stop or hold
the robot with a warning while the node keeps running."""
import math
import time

import pytest

from geometry_msgs.msg import PoseStamped, TwistStamped
from multibot_msgs.srv import Teleport
from nav_msgs.msg import Odometry, Path
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray

from conftest import LATCHED, output

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
PATH = [(1.0, 1.0), (3.8, 1.0), (3.8, 3.8), (2.0, 3.8)]  # an L with a hook, inside the 5 m lab


def start(ros, controller="sfsmnn", *extra):
    ros.start("multibot_sim", "--ros-args", "-p", "world:=lab", "-p", "robots:=[robot1]", "-p", "robot_x:=[1.0]",
              "-p", "robot_y:=[1.0]", "-p", "robot_yaw:=[0.0]", "-p", "robot_drive:=[dynamic]",
              "-p", "randomize_wheels:=0.2", "-p", "real_time_factor:=3.0")
    ctl = ros.start("multibot_controller", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
                    "-p", f"controller:={controller}", "-p", "pose_topic:=ground_truth", *extra)
    ros.wait_node("controller", "/robot1")
    return ctl


def path_msg(points, frame="map"):
    m = Path()
    m.header.frame_id = frame
    for x, y in points:
        p = PoseStamped()
        p.header.frame_id = frame
        p.pose.position.x, p.pose.position.y = x, y
        p.pose.orientation.w = 1.0
        m.poses.append(p)
    return m


def distance_to_path(x, y, points):
    best = float("inf")
    for (ax, ay), (bx, by) in zip(points, points[1:]):
        dx, dy = bx - ax, by - ay
        t = max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.hypot(x - ax - t * dx, y - ay - t * dy))
    return best


@pytest.mark.parametrize("planner,tolerance,phrase", [
    ("pure_pursuit", 0.15, "following"),   # the follower: arrival within 0.1 m
    ("dwa", 0.25, "navigation layer"),     # the navigation layer: arrival within 0.2 m
])
def test_a_dynamic_robot_follows_a_published_path(ros, planner, tolerance, phrase):
    ctl = start(ros, "sfsmnn", "-p", f"local_planner:={planner}")
    truth, errors = [], []
    ros.node.create_subscription(Odometry, "/robot1/ground_truth", lambda m: truth.append(m.pose.pose.position), RELIABLE)
    ros.node.create_subscription(Float64MultiArray, "/robot1/tracking_error", errors.append, RELIABLE)
    pub = ros.node.create_publisher(Path, "/robot1/plan", LATCHED)
    ros.wait_for(lambda: pub.get_subscription_count() > 0 and truth, what="controller and simulator")
    pub.publish(path_msg(PATH))
    end = PATH[-1]
    ros.wait_for(lambda: truth and math.hypot(truth[-1].x - end[0], truth[-1].y - end[1]) < tolerance
                 and phrase in output(ctl), timeout=40, what="arrival at the end of the path")
    ros.spin(1.0)
    last = truth[-1]
    assert math.hypot(last.x - end[0], last.y - end[1]) < tolerance
    # Cross-track error along the whole run (both cut the two corners a little).
    worst = max(distance_to_path(p.x, p.y, PATH) for p in truth)
    print(f"path following ({planner}): worst cross-track {worst:.3f} m over {len(truth)} poses")
    assert worst < 0.3, worst
    assert errors and [d.label for d in errors[-1].layout.dim][0] == "cross_track_m"
    assert len(errors[-1].data) == 7
    # At rest after arrival: the final efforts are small.
    assert abs(errors[-1].data[5]) < 0.1 and abs(errors[-1].data[6]) < 0.1
    assert "ERROR" not in output(ctl)


def test_bad_input_stops_or_holds_with_a_warning(ros):
    ctl = start(ros, "pid")
    truth, efforts = [], []
    ros.node.create_subscription(Odometry, "/robot1/ground_truth", lambda m: truth.append(m.pose.pose.position), RELIABLE)
    ros.node.create_subscription(Float64MultiArray, "/robot1/wheel_effort", efforts.append, RELIABLE)
    cmd = ros.node.create_publisher(TwistStamped, "/robot1/cmd_vel", 10)
    plan = ros.node.create_publisher(Path, "/robot1/plan", LATCHED)
    ros.wait_for(lambda: cmd.get_subscription_count() > 0 and truth, what="controller and simulator")
    # Teleop through the torque loop moves the robot.
    t = TwistStamped()
    t.twist.linear.x = 0.3
    x0 = truth[-1].x
    for _ in range(20):
        cmd.publish(t)
        ros.spin(0.05)
    ros.wait_for(lambda: truth[-1].x > x0 + 0.2, what="teleop motion")
    # A NaN reference: stop with a warning.
    nan = TwistStamped()
    nan.twist.linear.x = float("nan")
    cmd.publish(nan)
    ros.spin(2.0)
    assert "non-finite cmd_vel reference" in output(ctl)
    x1 = truth[-1].x
    ros.spin(1.0)
    assert abs(truth[-1].x - x1) < 0.05  # stopped
    # An empty path is a stop (what a planner with nothing left to do publishes).
    plan.publish(path_msg(PATH))
    x2 = truth[-1].x
    ros.wait_for(lambda: truth[-1].x > x2 + 0.2, what="motion along the path")
    plan.publish(path_msg([]))
    ros.wait_for(lambda: "empty plan: stopping" in output(ctl), what="the stop")
    ros.spin(1.5)
    x3 = (truth[-1].x, truth[-1].y)
    ros.spin(1.0)
    assert math.hypot(truth[-1].x - x3[0], truth[-1].y - x3[1]) < 0.05  # stopped
    # A path in another frame is refused, not followed in the wrong frame.
    plan.publish(path_msg(PATH, frame="robot1/odom"))
    ros.spin(1.0)
    assert "refused" in output(ctl) and "robot1/odom" in output(ctl)
    # A pose jump (teleport) makes the controller hold and restart its loops.
    assert ros.call(Teleport, "/sim/teleport", Teleport.Request(robot="robot1", x=2.5, y=2.5, yaw=0.0)).success
    ros.wait_for(lambda: "pose jumped" in output(ctl), what="the pose-jump warning")
    assert ctl.poll() is None


def test_lost_feedback_stops_the_robot(ros):
    ctl = start(ros)
    sim = ros.procs[0]
    pub = ros.node.create_publisher(Path, "/robot1/plan", LATCHED)
    efforts = []
    ros.node.create_subscription(Float64MultiArray, "/robot1/wheel_effort", efforts.append, RELIABLE)
    ros.wait_for(lambda: pub.get_subscription_count() > 0 and efforts, what="controller output")
    pub.publish(path_msg(PATH))
    ros.wait_for(lambda: any(abs(e.data[0]) > 0.01 for e in efforts), what="non-zero effort")
    ros.stop(sim)
    ros.wait_for(lambda: "no odometry" in output(ctl), what="the lost-feedback warning")
    ros.spin(0.5)
    assert list(efforts[-1].data) == [0.0, 0.0]
    assert ctl.poll() is None


def test_kinematic_mode_turns_round_to_a_path_behind(ros):
    """cmd_vel mode: a path that starts behind the robot (it faces +x, the path runs -x)
    makes it turn in place, then follow; it arrives at the end.

    The plan goes through the navigation layer (`local_planner` defaults to dwa), which
    stops once its own pose (odometry through the ground_truth correction) is within
    `arrival_tolerance` (0.2 m) of the end: the ground truth then ends a few mm either side
    of 0.2 m (0.195 to 0.2001 m over a dozen runs), so arrival is checked with a margin,
    as in test_a_dynamic_robot_follows_a_published_path."""
    ros.start("multibot_sim", "--ros-args", "-p", "world:=lab", "-p", "robots:=[robot1]", "-p", "robot_x:=[3.5]",
              "-p", "robot_y:=[1.0]", "-p", "robot_yaw:=[0.0]", "-p", "real_time_factor:=3.0")
    ctl = ros.start("multibot_controller", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
                    "-p", "mode:=kinematic", "-p", "pose_topic:=ground_truth")
    ros.wait_node("controller", "/robot1")
    truth = []
    ros.node.create_subscription(Odometry, "/robot1/ground_truth", lambda m: truth.append(m.pose.pose.position), RELIABLE)
    pub = ros.node.create_publisher(Path, "/robot1/plan", LATCHED)
    ros.wait_for(lambda: pub.get_subscription_count() > 0 and truth, what="controller and simulator")
    back = [(3.5, 1.0), (2.0, 1.0), (1.0, 1.5)]
    pub.publish(path_msg(back))
    ros.wait_for(lambda: math.hypot(truth[-1].x - 1.0, truth[-1].y - 1.5) < 0.25, timeout=30,
                 what="arrival at the end of a path behind the robot")
    # It turned round where it stood (no arc forward, away from the path, first).
    assert max(p.x for p in truth) < 3.6, max(p.x for p in truth)
    assert "navigation layer" in output(ctl)
    assert ctl.poll() is None
