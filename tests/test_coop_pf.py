"""The cooperative PF node over DDS with the simulator and robot1's localizer: robot1
(high-level: landmarks, relative sensor) stands in the lab and observes robot2 and robot3
(low-level: odometry only, made deliberately poor) driving circles; their coop/pose stays
within a stated bound of ground truth over a long run while their odometry alone drifts
well beyond it. Bad input (observations of unknown robots, NaN) is warned about."""
import math
import time

from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped, TwistStamped
from multibot_msgs.msg import RelativeObservation, RelativeObservations
from nav_msgs.msg import Odometry
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy

from conftest import output

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
STARTS = {"robot1": (2.5, 2.5, 0.0), "robot2": (1.2, 1.0, 0.0), "robot3": (3.8, 3.0, 0.0)}


def stamp(h):
    return round(h.stamp.sec + h.stamp.nanosec * 1e-9, 3)


def bringup(ros, *coop_params):
    xs, ys, yaws = ([str(s[k]) for s in STARTS.values()] for k in range(3))
    ros.start("multibot_sim", "--ros-args", "-p", "world:=lab", "-p", "robots:=[robot1, robot2, robot3]",
              "-p", f"robot_x:=[{', '.join(xs)}]", "-p", f"robot_y:=[{', '.join(ys)}]",
              "-p", f"robot_yaw:=[{', '.join(yaws)}]", "-p", "high_level:=[true, false, false]",
              "-p", "odom_translation_stddev_per_m:=0.2", "-p", "odom_rotation_stddev_per_45deg:=8.0",
              "-p", "real_time_factor:=4.0")
    ros.start("multibot_localizer", "--ros-args", "-r", "__ns:=/robot1", "-p", "use_sim_time:=true",
              "-p", "initial_yaw:=0.0", "-p", "tf_authority:=none")
    coop = ros.start("multibot_coop_pf", "--ros-args", "-p", "use_sim_time:=true",
                     "-p", "low_level:=[robot2, robot3]", "-p", "high_level:=[robot1]",
                     "-p", "initial_x:=[1.2, 3.8]", "-p", "initial_y:=[1.0, 3.0]", "-p", "initial_yaw:=[0.0, 0.0]",
                     *coop_params)
    ros.wait_node("coop_pf", "/")
    return coop


@pytest.mark.serial
def test_low_level_robots_stay_localized_while_odometry_drifts(ros):
    coop = bringup(ros)
    truth, odom, est = {}, {}, {}
    clouds = []
    for r in ("robot2", "robot3"):
        truth[r], odom[r], est[r] = {}, {}, []
        ros.node.create_subscription(Odometry, f"/{r}/ground_truth",
                                     lambda m, r=r: truth[r].__setitem__(stamp(m.header), m.pose.pose.position), RELIABLE)
        ros.node.create_subscription(Odometry, f"/{r}/odom",
                                     lambda m, r=r: odom[r].__setitem__(stamp(m.header), m.pose.pose.position), RELIABLE)
        ros.node.create_subscription(PoseWithCovarianceStamped, f"/{r}/coop/pose", est[r].append, RELIABLE)
    ros.node.create_subscription(PoseArray, "/robot2/coop/particles", clouds.append, BEST_EFFORT)
    pubs = {r: ros.node.create_publisher(TwistStamped, f"/{r}/cmd_vel", 10) for r in ("robot2", "robot3")}
    ros.wait_for(lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), what="cmd_vel subscribers")
    cmd = TwistStamped()
    cmd.twist.linear.x, cmd.twist.angular.z = 0.25, 0.35
    t0 = time.monotonic()
    while time.monotonic() - t0 < 20.0:  # ~80 s of sim time: about 3 laps each
        for p in pubs.values():
            p.publish(cmd)
        ros.spin(0.1)
    for r in ("robot2", "robot3"):
        errs = []
        for m in est[r]:
            t = stamp(m.header)
            if t in truth[r] and t > 10.0:
                p = m.pose.pose.position
                errs.append((t, math.hypot(p.x - truth[r][t].x, p.y - truth[r][t].y)))
        assert len(errs) > 100, (r, len(errs))
        sx, sy, _ = STARTS[r]
        # Dead reckoning (start yaw 0: odom axes are map axes) over the same period.
        dead = [math.hypot(sx + odom[r][t].x - truth[r][t].x, sy + odom[r][t].y - truth[r][t].y)
                for t, _ in errs if t in odom[r]]
        e = [v for _, v in errs]
        mean, worst = sum(e) / len(e), max(e)
        dead_mean = sum(dead) / len(dead)
        print(f"{r}: coop/pose error mean {mean:.3f} m, max {worst:.3f} m (at {errs[e.index(worst)][0]:.1f} s); "
              f"odometry alone: mean {dead_mean:.2f} m, final {dead[-1]:.2f} m")
        assert mean < 0.15 and worst < 0.6, (r, mean, worst)
        assert dead_mean > 3 * mean and dead[-1] > 3 * mean, (r, dead_mean, dead[-1], mean)
        assert est[r][-1].header.frame_id == "map" and est[r][-1].pose.covariance[0] > 0
    assert clouds and len(clouds[-1].poses) > 10
    assert "ERROR" not in output(coop)


def test_bad_observations_are_warned_about_and_the_node_keeps_running(ros):
    coop = ros.start("multibot_coop_pf", "--ros-args", "-p", "low_level:=[robot2]", "-p", "high_level:=[robot1]")
    ros.wait_node("coop_pf", "/")
    pub = ros.node.create_publisher(RelativeObservations, "/robot1/relative", RELIABLE)
    ros.wait_for(lambda: pub.get_subscription_count() > 0, what="subscriber")
    m = RelativeObservations()
    m.header.frame_id = "robot1/base_link"
    m.observations = [RelativeObservation(observer="robot1", target="robot9", range=1.0, bearing=0.0,
                                          range_stddev=0.05, bearing_stddev=0.03),
                      RelativeObservation(observer="robot1", target="robot2", range=float("nan"), bearing=0.0,
                                          range_stddev=0.05, bearing_stddev=0.03)]
    pub.publish(m)
    ros.wait_for(lambda: "robot9" in output(coop) and "robot2: observation ignored" in output(coop),
                 what="warnings")
    assert coop.poll() is None
    p = ros.start("multibot_coop_pf", "--ros-args", "-p", "algorithm:=magic")
    assert p.wait(20) == 2 and "algorithm" in output(p)


def test_robots_join_and_leave_at_run_time(ros):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    coop = ros.start("multibot_coop_pf", "--ros-args", "-p", "low_level:=[robot2]", "-p", "high_level:=[robot1]",
                     "-p", "initial_x:=[1.0]", "-p", "initial_y:=[1.0]", "-p", "initial_yaw:=[0.0]")
    ros.wait_node("coop_pf", "/")
    poses = []
    ros.node.create_subscription(PoseWithCovarianceStamped, "/robot2/coop/pose", poses.append, RELIABLE)
    odom = ros.node.create_publisher(Odometry, "/robot2/odom", RELIABLE)
    ros.wait_for(lambda: odom.get_subscription_count() > 0, what="robot2's odometry subscriber")

    def drive(k0):
        for k in range(k0, k0 + 5):
            m = Odometry()
            m.header.stamp.sec, m.header.frame_id = k, "robot2/odom"
            m.pose.pose.position.x, m.pose.pose.orientation.w = 0.1 * k, 1.0
            odom.publish(m)
            ros.spin(0.05)
    drive(1)
    ros.wait_for(lambda: poses, what="robot2's coop/pose")
    assert ros.node.count_publishers("/robot3/coop/pose") == 0

    def set_low(names):
        v = ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=names)
        r = ros.call(SetParameters, "/coop_pf/set_parameters",
                     SetParameters.Request(parameters=[Parameter(name="low_level", value=v)]))
        assert r.results[0].successful, r.results[0].reason
    set_low(["robot3"])
    ros.wait_for(lambda: ros.node.count_publishers("/robot3/coop/pose") == 1, what="robot3 joining")
    ros.wait_for(lambda: "robot2 left the team" in output(coop), what="robot2 leaving")
    poses.clear()
    drive(10)
    ros.spin(1.5)
    assert not poses  # robot2's filter is gone: its odometry is no longer fused
    assert "robot3 joined as low-level" in output(coop) and coop.poll() is None
