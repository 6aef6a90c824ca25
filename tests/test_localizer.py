"""The localizer node over DDS: in the simulator's lab world (8 landmarks, bearings with the
default +-2 degree error, noisy odometry) both rtls/pose and kf/pose converge to ground
truth and follow the robot while it moves; map -> robot1/odom is published; bad input
(NaN bearings, unknown landmarks, parallel bearings, long gaps) gives warnings and a
covariance that says how little is known, and the node keeps running."""
import math
import time

from geometry_msgs.msg import PoseWithCovarianceStamped, TwistStamped
from multibot_msgs.msg import LandmarkBearing, LandmarkBearings
from nav_msgs.msg import Odometry
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from tf2_msgs.msg import TFMessage

from conftest import output

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def stamp(h):
    return h.stamp.sec + h.stamp.nanosec * 1e-9


@pytest.mark.serial
def test_poses_converge_to_ground_truth_and_follow_the_robot(ros):
    ros.start("multibot_sim", "--ros-args", "-p", "world:=lab", "-p", "robots:=[robot1]", "-p", "robot_x:=[1.0]",
              "-p", "robot_y:=[1.0]", "-p", "robot_yaw:=[0.0]", "-p", "real_time_factor:=2.0")
    loc = ros.start("multibot_localizer", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
                    "-p", "initial_yaw:=0.0")
    ros.wait_node("localizer", "/robot1")
    truth, est, tfs = {}, {"rtls": [], "kf": []}, []
    ros.node.create_subscription(Odometry, "/robot1/ground_truth",
                                 lambda m: truth.__setitem__(round(stamp(m.header), 3), m.pose.pose.position), RELIABLE)
    for k in est:
        ros.node.create_subscription(PoseWithCovarianceStamped, f"/robot1/{k}/pose", est[k].append, RELIABLE)
    ros.node.create_subscription(TFMessage, "/tf", lambda m: tfs.extend(
        t for t in m.transforms if t.child_frame_id == "robot1/odom"), QoSProfile(depth=100))
    pub = ros.node.create_publisher(TwistStamped, "/robot1/cmd_vel", 10)
    ros.wait_for(lambda: pub.get_subscription_count() > 0, what="cmd_vel subscriber")
    t0 = time.monotonic()
    while time.monotonic() - t0 < 12.0:  # ~24 s of sim time: a loop through the lab
        cmd = TwistStamped()
        cmd.twist.linear.x, cmd.twist.angular.z = 0.25, 0.3
        pub.publish(cmd)
        ros.spin(0.1)
    pub.publish(TwistStamped())
    ros.spin(0.5)
    for k, msgs in est.items():
        assert len(msgs) > 50, (k, len(msgs))
        assert all(m.header.frame_id == "map" for m in msgs)
        errs = []
        for m in msgs:
            t = round(stamp(m.header), 3)
            if t in truth and t > stamp(msgs[0].header) + 5.0:
                p = m.pose.pose.position
                errs.append(math.hypot(p.x - truth[t].x, p.y - truth[t].y))
        assert len(errs) > 30, (k, len(errs))
        print(f"{k}: {len(errs)} estimates, error max {max(errs):.3f} m, mean {sum(errs) / len(errs):.3f} m")
        # Following the moving robot: every estimate after the first 5 s within 0.25 m,
        # and the mean within 0.1 m (measured: a few cm).
        assert max(errs) < 0.25 and sum(errs) / len(errs) < 0.1, (k, max(errs), sum(errs) / len(errs))
        cov = msgs[-1].pose.covariance
        assert 0 < cov[0] < 0.05 and 0 < cov[7] < 0.05, (k, cov[0], cov[7])
    moved = [truth[t] for t in sorted(truth)]
    assert math.hypot(moved[-1].x - moved[0].x, moved[-1].y - moved[0].y) > 0.5 or len(moved) > 100
    assert tfs and tfs[-1].header.frame_id == "map"
    assert "ERROR" not in output(loc)


def frame(t, bearings, frame_id="robot1/base_link"):
    m = LandmarkBearings()
    m.header.stamp.sec, m.header.stamp.nanosec = int(t), int((t % 1) * 1e9)
    m.header.frame_id = frame_id
    for lid, (x, y), b in bearings:
        lb = LandmarkBearing(id=lid, bearing=b, noise_model=LandmarkBearing.NOISE_GAUSSIAN, bearing_error=0.01)
        lb.map_position.x, lb.map_position.y = x, y
        m.bearings.append(lb)
    return m


def odom(t, x, y=0.0):
    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = int(t), int((t % 1) * 1e9)
    m.header.frame_id, m.child_frame_id = "robot1/odom", "robot1/base_link"
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.w = 1.0
    return m


def test_bad_input_warns_and_the_covariance_says_how_little_is_known(ros):
    loc = ros.start("multibot_localizer", "--ros-args", "-r", "__ns:=/robot1", "-p", "landmark_ids:=[A, B]",
                    "-p", "landmark_x:=[10.0, 0.0]", "-p", "landmark_y:=[0.0, 5.0]", "-p", "publish_rate:=1000.0")
    ros.wait_node("localizer", "/robot1")
    poses = []
    ros.node.create_subscription(PoseWithCovarianceStamped, "/robot1/rtls/pose", poses.append, RELIABLE)
    po = ros.node.create_publisher(Odometry, "/robot1/odom", RELIABLE)
    pl = ros.node.create_publisher(LandmarkBearings, "/robot1/landmarks", RELIABLE)
    ros.wait_for(lambda: po.get_subscription_count() > 0 and pl.get_subscription_count() > 0, what="subscribers")
    # Driving straight at landmark A (dead ahead): all rows are the same line.
    for k in range(30):
        t = 1.0 + 0.1 * k
        po.publish(odom(t, 0.05 * k))
        pl.publish(frame(t, [("A", (10.0, 0.0), 0.0), ("Z", (3.0, 3.0), 0.5), ("A", (10.0, 0.0), float("nan"))]))
        ros.spin(0.02)
    ros.wait_for(lambda: any(stamp(p.header) >= 3.9 for p in poses), what="poses")
    assert poses[-1].pose.covariance[0] > 100.0 or poses[-1].pose.covariance[7] > 100.0
    # A frame stamped an hour away from the odometry.
    pl.publish(frame(3600.0, [("A", (10.0, 0.0), 0.0)]))
    ros.spin(1.0)
    out = output(loc)
    assert "unknown landmarks skipped: Z" in out
    assert "non-finite" in out
    assert "outside the odometry history" in out
    # Still running, still answering: a good frame with landmark B moves on.
    po.publish(odom(4.5, 1.5))
    pl.publish(frame(4.5, [("B", (0.0, 5.0), math.atan2(5.0, -1.5))]))
    ros.spin(0.5)
    assert loc.poll() is None


def test_bad_parameters_are_refused_by_name(ros):
    p = ros.start("multibot_localizer", "--ros-args", "-p", "forgetting:=1.5")
    assert p.wait(20) == 2 and "forgetting" in output(p)
    p2 = ros.start("multibot_localizer", "--ros-args", "-p", "landmark_ids:=[A]")
    assert p2.wait(20) == 2 and "landmark_x" in output(p2)


def test_an_initial_pose_restarts_both_estimates_where_it_says(ros):
    """RViz's "2D Pose Estimate" on the robot's `initialpose`: the robot stands at (1, 1)
    facing 1.2 rad, the localizer was told the odom frame's heading is 0 (and corrects none):
    its estimates are far off; one initialpose with the true pose puts the Kalman filter there
    at once and RTLS, solving anew with the right heading, follows. A pose in another frame is
    refused with a warning."""
    ros.start("multibot_sim", "--ros-args", "-p", "world:=lab", "-p", "robots:=[robot1]", "-p", "robot_x:=[1.0]",
              "-p", "robot_y:=[1.0]", "-p", "robot_yaw:=[1.2]", "-p", "real_time_factor:=2.0")
    loc = ros.start("multibot_localizer", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
                    "-p", "initial_yaw:=0.0", "-p", "heading_gain:=0.0")
    ros.wait_node("localizer", "/robot1")
    est = {"rtls": [], "kf": []}
    for k in est:
        ros.node.create_subscription(PoseWithCovarianceStamped, f"/robot1/{k}/pose", est[k].append, RELIABLE)
    pub = ros.node.create_publisher(PoseWithCovarianceStamped, "/robot1/initialpose", RELIABLE)
    ros.wait_for(lambda: pub.get_subscription_count() > 0 and est["rtls"] and est["kf"], timeout=20,
                 what="the localizer's estimates and its initialpose subscription")
    ros.spin(2.0)

    def err(m):
        p = m.pose.pose.position
        return math.hypot(p.x - 1.0, p.y - 1.0)
    before = (err(est["rtls"][-1]), err(est["kf"][-1]))
    print(f"[test_localizer] with the heading 1.2 rad off: rtls {before[0]:.2f} m, kf {before[1]:.2f} m off")
    assert before[0] > 0.3, before

    def initial(frame):
        m = PoseWithCovarianceStamped()
        m.header.frame_id = frame   # stamp 0: "now" (the newest odometry)
        m.pose.pose.position.x, m.pose.pose.position.y = 1.0, 1.0
        m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(0.6), math.cos(0.6)
        m.pose.covariance[0] = m.pose.covariance[7] = 0.05
        m.pose.covariance[35] = 0.01
        pub.publish(m)
    initial("robot1/odom")
    ros.spin(1.0)
    initial("map")
    # (The estimates before it had a covariance of about 3e-5 m^2: the first with the given
    # 0.05 is the restarted filter's.)
    restarted = lambda: [m for m in est["kf"] if m.pose.covariance[0] >= 0.05]  # noqa: E731
    ros.wait_for(restarted, timeout=10, what="the estimate restarted by the initialpose")
    assert err(restarted()[0]) < 0.05, err(restarted()[0])
    ros.spin(3.0)
    after = (err(est["rtls"][-1]), err(est["kf"][-1]))
    print(f"[test_localizer] after the initialpose: rtls {after[0]:.3f} m, kf {after[1]:.3f} m off")
    assert after[0] < 0.15 and after[1] < 0.15, after
    log = output(loc)
    assert "initialpose in frame 'robot1/odom' ignored" in log and "initialpose (1.00, 1.00, 1.20 rad)" in log, log
