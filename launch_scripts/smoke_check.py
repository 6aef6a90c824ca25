#!/usr/bin/env python3
"""What a user checks first: the node is in the graph with its topics and standard types,
data flows both ways, and its parameters can be read and changed (an invalid value refused)."""
import sys
import time

import rclpy
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters


def main():
    rclpy.init()
    n = rclpy.create_node("smoke_check")
    deadline = time.monotonic() + 20
    while ("msg_probe", "/robot1") not in n.get_node_names_and_namespaces():
        if time.monotonic() > deadline:
            sys.exit("smoke: /robot1/msg_probe did not appear")
        rclpy.spin_once(n, timeout_sec=0.1)
    print("node list:", sorted(f"{ns.rstrip('/')}/{name}" for name, ns in n.get_node_names_and_namespaces()))
    topics = dict(n.get_topic_names_and_types())
    print(f"{len(topics)} topics, e.g. /robot1/probe/echo/nav_msgs_OccupancyGrid:",
          topics.get("/robot1/probe/echo/nav_msgs_OccupancyGrid"))
    got = []
    n.create_subscription(PoseStamped, "/robot1/probe/echo/geometry_msgs_PoseStamped", got.append, 10)
    pub = n.create_publisher(PoseStamped, "/robot1/probe/in/geometry_msgs_PoseStamped", 10)
    msg = PoseStamped()
    msg.header.frame_id = "map"
    msg.pose.position.x = 1.25
    msg.pose.orientation.w = 1.0
    deadline = time.monotonic() + 15
    while not got and time.monotonic() < deadline:
        if pub.get_subscription_count():
            pub.publish(msg)
        rclpy.spin_once(n, timeout_sec=0.2)
    if not got or got[0].pose.position.x != 1.25:
        sys.exit("smoke: no round trip through the Rust node")
    print("round trip rclpy -> Rust -> rclpy:", got[0].header.frame_id, got[0].pose.position.x)
    client = n.create_client(SetParameters, "/robot1/msg_probe/set_parameters")
    client.wait_for_service(timeout_sec=10)
    results = []
    for value in (42.0, 1000.0):
        req = SetParameters.Request(parameters=[Parameter(
            name="gain", value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
        for _ in range(3):  # retry: see launch_scripts/ros2.py call()
            fut = client.call_async(req)
            rclpy.spin_until_future_complete(n, fut, timeout_sec=3)
            if fut.result() is not None:
                break
        r = fut.result().results[0]
        print(f"set gain={value}:", "ok" if r.successful else f"refused ({r.reason})")
        results.append(r.successful)
    if results != [True, False]:
        sys.exit("smoke: parameter services misbehave")
    n.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
