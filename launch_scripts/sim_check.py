#!/usr/bin/env python3
"""The main scenario's check, as a user would do it by hand: the simulator is in the graph
with the contract's topics; robot1, driven forward on cmd_vel, moves as ground truth shows
while its odometry drifts a little; its laser sees walls; its camera sees landmarks; the
localizer's RTLS and Kalman estimates (rtls/pose, kf/pose) agree with ground truth; an
invalid parameter is refused."""
import math
import sys
import time

import rclpy
from geometry_msgs.msg import TwistStamped
from multibot_msgs.msg import LandmarkBearings
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan


def main():
    rclpy.init()
    n = rclpy.create_node("sim_check")
    deadline = time.monotonic() + 20
    while ("sim", "/") not in n.get_node_names_and_namespaces():
        if time.monotonic() > deadline:
            sys.exit("sim_check: /sim did not appear")
        rclpy.spin_once(n, timeout_sec=0.1)
    last = {}
    be = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
    n.create_subscription(Odometry, "/robot1/ground_truth", lambda m: last.__setitem__("truth", m), 10)
    n.create_subscription(Odometry, "/robot1/odom", lambda m: last.__setitem__("odom", m), 10)
    n.create_subscription(LaserScan, "/robot1/scan", lambda m: last.__setitem__("scan", m), be)
    n.create_subscription(LandmarkBearings, "/robot1/landmarks", lambda m: last.__setitem__("lm", m), 10)
    for k in ("rtls", "kf"):
        n.create_subscription(PoseWithCovarianceStamped, f"/robot1/{k}/pose", lambda m, k=k: last.__setitem__(k, m), 10)
    cmd = n.create_publisher(TwistStamped, "/robot1/cmd_vel", 10)
    deadline = time.monotonic() + 15
    while len(last) < 6 or cmd.get_subscription_count() == 0:
        if time.monotonic() > deadline:
            sys.exit(f"sim_check: no data (have {sorted(last)})")
        rclpy.spin_once(n, timeout_sec=0.1)
    topics = sorted(t for t, _ in n.get_topic_names_and_types() if t.startswith("/robot1/"))
    print("robot1 topics:", ", ".join(topics))
    p0 = last["truth"].pose.pose.position
    o0 = last["odom"].pose.pose.position
    scan = last["scan"]
    finite = [r for r in scan.ranges if math.isfinite(r)]
    print(f"laser: {len(scan.ranges)} beams, {len(finite)} returns, nearest wall {min(finite):.2f} m")
    print(f"camera: {len(last['lm'].bearings)} landmarks in view: {', '.join(b.id for b in last['lm'].bearings)}")
    msg = TwistStamped()
    msg.twist.linear.x = 0.3
    end = time.monotonic() + 3.0
    while time.monotonic() < end:
        msg.header.stamp = n.get_clock().now().to_msg()
        cmd.publish(msg)
        rclpy.spin_once(n, timeout_sec=0.1)
    cmd.publish(TwistStamped())
    end = time.monotonic() + 0.7
    while time.monotonic() < end:
        rclpy.spin_once(n, timeout_sec=0.05)
    p1 = last["truth"].pose.pose.position
    o1 = last["odom"].pose.pose.position
    moved = math.hypot(p1.x - p0.x, p1.y - p0.y)
    print(f"drove 3 s at 0.3 m/s: ground truth moved {moved:.2f} m, odometry says {math.hypot(o1.x - o0.x, o1.y - o0.y):.2f} m")
    if not 0.5 < moved < 1.2:
        sys.exit("sim_check: robot1 did not move as commanded")
    for k in ("rtls", "kf"):
        e = last[k].pose
        err = math.hypot(e.pose.position.x - p1.x, e.pose.position.y - p1.y)
        print(f"localizer {k}/pose: ({e.pose.position.x:.2f}, {e.pose.position.y:.2f}), {err:.3f} m from ground truth, "
              f"stddev {math.sqrt(e.covariance[0]):.3f} m")
        if err > 0.3:
            sys.exit(f"sim_check: {k}/pose is {err:.2f} m off")
    client = n.create_client(SetParameters, "/sim/set_parameters")
    client.wait_for_service(timeout_sec=10)
    req = SetParameters.Request(parameters=[Parameter(name="real_time_factor", value=ParameterValue(
        type=ParameterType.PARAMETER_DOUBLE, double_value=-1.0))])
    for _ in range(3):
        fut = client.call_async(req)
        rclpy.spin_until_future_complete(n, fut, timeout_sec=3)
        if fut.result() is not None:
            break
    r = fut.result().results[0]
    print("set real_time_factor=-1:", "accepted (wrong!)" if r.successful else f"refused ({r.reason})")
    if r.successful:
        sys.exit("sim_check: an invalid parameter was accepted")
    n.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
