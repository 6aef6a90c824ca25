"""A malformed message is logged and dropped and the node keeps working; SIGINT and SIGTERM
stop a node cleanly (exit 0) and its peers are told (it leaves the graph at once, well
before any liveliness timeout)."""
import signal
import time

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message

from conftest import output
from test_messages import reliable


def test_malformed_message_is_dropped_and_node_keeps_running(ros):
    p = ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/bad", "-p", "sample_period:=0.0")
    ros.wait_node("msg_probe", "/bad")
    got = []
    ros.node.create_subscription(Odometry, "/bad/probe/echo/nav_msgs_Odometry", got.append, reliable())
    pub = ros.node.create_publisher(Odometry, "/bad/probe/in/nav_msgs_Odometry", reliable())
    ros.wait_for(lambda: pub.get_subscription_count() > 0 and ros.node.count_publishers("/bad/probe/echo/nav_msgs_Odometry") > 0,
                 what="probe endpoints")
    good = Odometry(child_frame_id="robot1/base_link")
    good.header.frame_id = "robot1/odom"
    raw = serialize_message(good)
    for truncated in (raw[:12], raw[:len(raw) // 2], b"\x00\x01\x00\x00\xff\xff\xff\x7f"):
        pub.publish(truncated)  # rclpy publishes pre-serialized bytes as they are
    ros.spin(1.0)
    assert got == []
    pub.publish(good)
    ros.wait_for(lambda: got, what="echo after malformed input")
    assert got[0].child_frame_id == "robot1/base_link"
    assert p.poll() is None
    assert "dropped an undecodable message" in output(p)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_cleanly_and_peers_are_told(ros, sig):
    p = ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/sig", "-p", "sample_period:=0.0")
    ros.wait_node("msg_probe", "/sig")
    ros.spin(1.0)
    t0 = time.monotonic()
    assert ros.stop(p, sig) == 0
    ros.wait_for(lambda: ("msg_probe", "/sig") not in ros.node.get_node_names_and_namespaces(), timeout=5,
                 what="the node to leave the graph")
    assert time.monotonic() - t0 < 5
    assert "shutting down /sig/msg_probe" in output(p)
