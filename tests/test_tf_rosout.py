"""tf and rosout as ROS tools see them: dynamic transforms on /tf, the static tree latched on
/tf_static (a late subscriber still gets it), and a Rust node's logs on /rosout."""
import math

from rcl_interfaces.msg import Log
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from tf2_msgs.msg import TFMessage

from test_params import ParameterValue, ParameterType, set_one


def test_tf_and_latched_tf_static(ros):
    ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/cfg", "-p", "sample_period:=0.0")
    ros.wait_node("msg_probe", "/cfg")
    ros.spin(1.5)  # subscribe late: /tf_static must still arrive (transient local)
    static, dynamic = [], []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros.node.create_subscription(TFMessage, "/tf_static", static.append, latched)
    ros.node.create_subscription(TFMessage, "/tf", dynamic.append, QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    ros.wait_for(lambda: static and len(dynamic) >= 3, what="tf messages")
    s = static[0].transforms[0]
    assert (s.header.frame_id, s.child_frame_id) == ("cfg/probe_base", "cfg/probe_laser")
    assert abs(s.transform.translation.x - 0.1) < 1e-12 and abs(s.transform.rotation.w - 1.0) < 1e-12
    d = [t for m in dynamic for t in m.transforms]
    assert all((t.header.frame_id, t.child_frame_id) == ("cfg/probe_odom", "cfg/probe_base") for t in d)
    yaw = 2 * math.atan2(d[-1].transform.rotation.z, d[-1].transform.rotation.w)
    assert abs(yaw - 0.5) < 1e-9
    xs = [t.transform.translation.x for t in d]
    assert xs == sorted(xs) and xs[-1] > xs[0]
    stamps = [t.header.stamp.sec + t.header.stamp.nanosec * 1e-9 for t in d]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))


def test_logs_reach_rosout(ros):
    logs = []
    ros.node.create_subscription(Log, "/rosout", logs.append, QoSProfile(
        depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/cfg", "-p", "sample_period:=0.0")
    ros.wait_node("msg_probe", "/cfg")
    assert set_one(ros, "gain", ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=7.5)).successful
    mine = lambda: [m for m in logs if m.name == "/cfg/msg_probe" and "parameter 'gain' set to" in m.msg]
    ros.wait_for(mine, what="the node's log line on /rosout")
    assert mine()[0].level == Log.INFO
