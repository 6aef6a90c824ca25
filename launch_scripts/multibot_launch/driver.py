#!/usr/bin/env python3
"""A small driver node (`/driver`) for the scenarios:

    driver.py circles ROBOT... [--v M/S] [--w RAD/S] [--rate HZ]
        publishes geometry_msgs/TwistStamped on /ROBOT/cmd_vel (constant v, w: circles);
    driver.py path ROBOT --points=X,Y;X,Y;... [--frame map]
        publishes a latched nav_msgs/Path on /ROBOT/plan (for the controller).

Runs in $ROS_DOMAIN_ID until SIGINT/SIGTERM (exit status 0)."""
import argparse
import signal
import sys

import rclpy
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def main():
    ap = argparse.ArgumentParser(prog="driver.py", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["circles", "path"])
    ap.add_argument("args", nargs="+", help="circles: robots; path: the robot")
    ap.add_argument("--points", default="", help="path: X,Y;X,Y;... (map frame, m)")
    ap.add_argument("--v", type=float, default=0.25)
    ap.add_argument("--w", type=float, default=0.35)
    ap.add_argument("--rate", type=float, default=10.0)
    ap.add_argument("--frame", default="map")
    a = ap.parse_args()
    stop = []
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda *_: stop.append(1))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("driver")
    if a.mode == "circles":
        pubs = [node.create_publisher(TwistStamped, f"/{r}/cmd_vel", RELIABLE) for r in a.args]
        cmd = TwistStamped()
        cmd.twist.linear.x, cmd.twist.angular.z = a.v, a.w

        def tick():
            cmd.header.stamp = node.get_clock().now().to_msg()
            for p in pubs:
                p.publish(cmd)
        node.create_timer(1.0 / a.rate, tick)
        print(f"driver: circles for {', '.join(a.args)} at v {a.v} m/s, w {a.w} rad/s", flush=True)
    else:
        robot = a.args[0]
        points = [tuple(map(float, p.split(","))) for p in a.points.split(";") if p.strip()]
        pub = node.create_publisher(Path, f"/{robot}/plan", LATCHED)
        m = Path()
        m.header.frame_id = a.frame
        for x, y in points:
            p = PoseStamped()
            p.header.frame_id = a.frame
            p.pose.position.x, p.pose.position.y = x, y
            p.pose.orientation.w = 1.0
            m.poses.append(p)
        pub.publish(m)   # latched: late subscribers get it too
        print(f"driver: path of {len(points)} points published on /{robot}/plan", flush=True)
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_node()
    rclpy.shutdown()
    print("driver: stopped", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
