"""Our `ros2` command (launch_scripts/bin/ros2, issue 20): ros2cli's syntax and output formats.

The YAML of `topic echo` is checked for every message type the nodes publish: the probe
publishes a deterministic sample of each (`--dump-samples` prints them as JSON); each sample
received by rclpy and converted must parse back to exactly those values, with the keys in the
order of rclpy's introspection (`get_fields_and_field_types`), as ros2cli's `message_to_yaml`
writes them."""
import json
import subprocess
import time
import sys

import pytest
import yaml

from conftest import ROOT, binary

sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_ros2 import convert, interfaces  # noqa: E402

ROS2 = str(ROOT / "launch_scripts" / "bin" / "ros2")


def ros2(ros, *args, timeout=30, check=True):
    r = subprocess.run([ROS2, *args], capture_output=True, text=True, env=ros.env(), timeout=timeout)
    if check:
        assert r.returncode == 0, (args, r.stdout[-2000:], r.stderr[-2000:])
    return r


def same_order(data, cls):
    """The YAML's keys are the message's fields in introspection order, recursively."""
    fields = cls.get_fields_and_field_types()
    assert list(data) == list(fields), (cls.__name__, list(data), list(fields))
    for name, t in fields.items():
        base = convert.element_type(t) or t
        if "/" in base:
            sub = interfaces.interface_class(base)
            for item in (data[name] if isinstance(data[name], list) else [data[name]]):
                same_order(item, sub)


def test_interface_show_and_list():
    show = interfaces.show("geometry_msgs/msg/PoseStamped")
    assert "std_msgs/Header header" in show and "\tbuiltin_interfaces/Time stamp" in show
    assert "\t\tfloat64 x" in show  # Pose -> Point -> x, two levels down
    assert "geometry_msgs/msg/Twist" in interfaces.listing("msg")
    assert "multibot_msgs/srv/Teleport" in interfaces.listing("srv")
    with pytest.raises(LookupError):
        interfaces.show("geometry_msgs/msg/NoSuchThing")


def test_set_message_fields_refuses_unknown_fields_and_bad_types():
    from geometry_msgs.msg import PoseStamped, Twist
    t = convert.set_message_fields(Twist(), {"linear": {"x": 1}, "angular": {"z": -0.5}})
    assert t.linear.x == 1.0 and isinstance(t.linear.x, float) and t.angular.z == -0.5
    with pytest.raises(ValueError, match="no field 'lineer'"):
        convert.set_message_fields(Twist(), {"lineer": {"x": 1}})
    with pytest.raises(ValueError, match="frame_id"):
        convert.set_message_fields(PoseStamped(), {"header": {"frame_id": 5}})


def test_echo_yaml_is_ros2cli_yaml_for_every_published_type(ros):
    samples = json.loads(subprocess.run([binary("multibot_msg_probe"), "--dump-samples"], capture_output=True,
                                        text=True, check=True).stdout)
    p = ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/cli", "-p", "sample_period:=0.2")
    ros.wait_node("msg_probe", "/cli")
    got = {}
    for type_name in samples:
        pkg, name = type_name.split("/")
        cls = interfaces.interface_class(type_name)
        topic = f"/cli/probe/sample/{pkg}_{name}"
        ros.node.create_subscription(cls, topic, lambda m, t=type_name: got.setdefault(t, m), 10)
    ros.wait_for(lambda: len(got) == len(samples), timeout=20, what=f"one sample of each of {len(samples)} types")
    for type_name, msg in got.items():
        text = convert.to_yaml(msg)  # ros2 topic echo --full-length
        data = yaml.safe_load(text)
        same_order(data, type(msg))
        expected = samples[type_name]
        assert json.loads(json.dumps(data)) == json.loads(json.dumps(expected)), (type_name, text)
    print(f"{len(got)} message types: YAML equal to the published samples, keys in field order")
    assert p.poll() is None


def test_the_command_line(ros, tmp_path):
    from geometry_msgs.msg import Point
    p = ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/cli", "-p", "sample_period:=0.2")
    ros.wait_node("msg_probe", "/cli")
    assert "/cli/msg_probe" in ros2(ros, "node", "list").stdout.split()
    node_info = ros2(ros, "node", "info", "/cli/msg_probe").stdout.splitlines()
    sections = [line.strip() for line in node_info if line.startswith("  ") and not line.startswith("    ")]
    assert node_info[0] == "/cli/msg_probe" and sections == [
        "Subscribers:", "Publishers:", "Service Servers:", "Service Clients:", "Action Servers:", "Action Clients:"]
    assert "    /cli/probe/sample/geometry_msgs_Point: geometry_msgs/msg/Point" in node_info
    topics = ros2(ros, "topic", "list", "-t").stdout
    assert "/cli/probe/sample/geometry_msgs_Point [geometry_msgs/msg/Point]" in topics and "_ros2cli_" not in topics
    echo = ros2(ros, "topic", "echo", "/cli/probe/sample/geometry_msgs_PoseStamped", "--once", "--field", "pose.position")
    head = echo.stdout.split("---")[0]
    assert set(yaml.safe_load(head)) == {"x", "y", "z"} and echo.stdout.rstrip().endswith("---")
    scan = ros2(ros, "topic", "echo", "/cli/probe/sample/sensor_msgs_LaserScan", "--once", "--no-arr").stdout
    assert "ranges: '<array type: f, length:" in scan
    info = ros2(ros, "topic", "info", "-v", "/cli/probe/sample/geometry_msgs_Point").stdout
    assert "Publisher count: 1" in info and "Node name: msg_probe" in info and "Reliability: RELIABLE" in info
    dump = yaml.safe_load(ros2(ros, "param", "dump", "/cli/msg_probe").stdout)
    assert dump["/cli/msg_probe"]["ros__parameters"]["label"] == "probe"
    assert "Double value is: 1.0" in ros2(ros, "param", "get", "/cli/msg_probe", "gain").stdout
    assert "Set parameter successful" in ros2(ros, "param", "set", "/cli/msg_probe", "gain", "5").stdout
    refused = ros2(ros, "param", "set", "/cli/msg_probe", "gain", "500", check=False)
    assert refused.returncode == 1 and "Setting parameter failed" in refused.stdout and "gain" in refused.stdout
    described = ros2(ros, "param", "describe", "/cli/msg_probe", "gain").stdout
    assert described.startswith("Parameter name: gain\n  Type: double\n  Description: An example parameter"), described
    assert "  Constraints:\n    Min value: 0.0\n    Max value: 100.0\n    Step: 0.0\n" in described, described
    # param load: the node's section of a file in `param dump`'s format (an integer for a double
    # taken as the double, as `param set` does); one refused value fails the command and says why.
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump({"/cli/msg_probe": {"ros__parameters": {"gain": 7, "label": "loaded"}},
                                    "/other/node": {"ros__parameters": {"gain": 99.0}}}))
    loaded = ros2(ros, "param", "load", "/cli/msg_probe", str(good)).stdout
    assert loaded.splitlines() == ["Set parameter gain successful", "Set parameter label successful"], loaded
    assert "Double value is: 7.0" in ros2(ros, "param", "get", "/cli/msg_probe", "gain").stdout
    assert "String value is: loaded" in ros2(ros, "param", "get", "/cli/msg_probe", "label").stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"/**": {"ros__parameters": {"label": "wild"}},
                                   "cli/msg_probe": {"ros__parameters": {"gain": 500.0}}}))
    refused = ros2(ros, "param", "load", "/cli/msg_probe", str(bad), check=False)
    assert refused.returncode == 1 and "Set parameter gain failed" in refused.stderr, refused
    assert "Double value is: 7.0" in ros2(ros, "param", "get", "/cli/msg_probe", "gain").stdout
    elsewhere = ros2(ros, "param", "load", "/cli/msg_probe", str(good), "--no-use-wildcard", check=False)
    assert elsewhere.returncode == 0
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump({"/other/node": {"ros__parameters": {"gain": 2.0}}}))
    missing = ros2(ros, "param", "load", "/cli/msg_probe", str(other), check=False)
    assert missing.returncode != 0 and "does not contain parameters for /cli/msg_probe" in missing.stderr, missing
    # topic bw: the probe's Point every 0.2 s, 28 bytes serialized (4 of encapsulation, 3 doubles).
    bw = subprocess.Popen([ROS2, "topic", "bw", "/cli/probe/sample/geometry_msgs_Point", "-w", "5"],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ros.env())
    time.sleep(5.0)
    bw.send_signal(2)
    out, err = bw.communicate(timeout=10)
    assert out.startswith("Subscribed to [/cli/probe/sample/geometry_msgs_Point]\n"), (out, err)
    lines = [ln for ln in out.splitlines() if " B/s from " in ln]
    assert lines, (out, err)
    rate, n = float(lines[-1].split()[0]), int(lines[-1].split()[3])
    assert n <= 5 and 28 * 5 * 0.7 < rate < 28 * 5 * 1.4, out
    assert "\tMessage size mean: 28 B min: 28 B max: 28 B" in out, out
    # bag record: the topics a regex picks minus those another one excludes, wall receive times,
    # the CDR as published (it deserializes to the probe's Point).
    bag = tmp_path / "rec"
    t0 = time.time()
    rec = subprocess.Popen([ROS2, "bag", "record", "-e", "geometry_msgs_(Point|PoseStamped)$", "-x", "Stamped$",
                            "-o", str(bag), "-s", "sqlite3"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ros.env())
    time.sleep(4.0)
    rec.send_signal(2)
    out, err = rec.communicate(timeout=15)
    assert rec.returncode == 0 and "Subscribed to topic '/cli/probe/sample/geometry_msgs_Point'" in out, (out, err)
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    with Reader(bag) as r:
        assert {c.topic for c in r.connections} <= {"/cli/probe/sample/geometry_msgs_Point",
                                                    "/cli/probe/echo/geometry_msgs_Point"}
        got = [(t, deserialize_message(bytes(d), Point)) for c, t, d in r.messages()
               if c.topic.endswith("sample/geometry_msgs_Point")]
    assert len(got) >= 8, out   # 5 Hz for about 3 s after the first discovery round
    assert all(t0 < t * 1e-9 < time.time() for t, _ in got)
    assert all(p.x == got[0][1].x for _, p in got)
    assert "already exists" in ros2(ros, "bag", "record", "-a", "-o", str(bag), check=False).stderr
    call = ros2(ros, "service", "call", "/cli/probe/srv/multibot_msgs_Teleport", "multibot_msgs/srv/Teleport",
                "{robot: robot7, x: 1.5, y: -2, yaw: 0.25}").stdout
    # The probe answers with the request as JSON in `message`.
    assert "requester: making request: multibot_msgs.srv.Teleport_Request(robot='robot7', x=1.5, y=-2.0" in call
    assert "response:\nmultibot_msgs.srv.Teleport_Response(success=True" in call and "robot7" in call
    assert ros2(ros, "service", "type", "/cli/msg_probe/list_parameters").stdout.strip() == \
        "rcl_interfaces/srv/ListParameters"
    # topic pub: the probe echoes what it receives on probe/in/... to probe/echo/...
    echoed = []
    ros.node.create_subscription(Point, "/cli/probe/echo/geometry_msgs_Point", echoed.append, 10)
    ros.spin(0.5)
    ros2(ros, "topic", "pub", "--once", "/cli/probe/in/geometry_msgs_Point", "geometry_msgs/msg/Point",
         "{x: 1, y: 2.5, z: -3}")
    ros.wait_for(lambda: echoed, timeout=10, what="the published Point echoed back")
    assert (echoed[0].x, echoed[0].y, echoed[0].z) == (1.0, 2.5, -3.0)
    assert "std_msgs/Header header" in ros2(ros, "interface", "show", "geometry_msgs/msg/PoseStamped").stdout
    assert p.poll() is None


def test_bag_info_and_play_with_clock(ros, tmp_path):
    """`ros2 bag play` publishes a bag's messages in order, at its pace times --rate, with the
    recorded QoS (a latched topic reaches a subscriber that joins later) and /clock."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosbags.rosbag2 import Writer
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String
    sys.path.insert(0, str(ROOT / "launch_scripts"))
    from multibot_launch.record import bag_qos, typestore
    ts = typestore()
    path = tmp_path / "bag"
    t0 = 1_000_000_000_000
    with Writer(path, version=9) as w:
        chatter = w.add_connection("/chatter", "std_msgs/msg/String", typestore=ts,
                                   offered_qos_profiles=[bag_qos(QoSProfile(depth=10))])
        latched = w.add_connection("/latched", "std_msgs/msg/String", typestore=ts, offered_qos_profiles=[bag_qos(
            QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))])
        w.write(latched, t0, ts.serialize_cdr(ts.types["std_msgs/msg/String"](data="map"), "std_msgs/msg/String"))
        for i in range(10):
            msg = ts.types["std_msgs/msg/String"](data=f"m{i}")
            w.write(chatter, t0 + int(0.1e9) * (i + 1), ts.serialize_cdr(msg, "std_msgs/msg/String"))
    info = ros2(ros, "bag", "info", str(path)).stdout
    assert "Messages:          11" in info and "Topic: /chatter | Type: std_msgs/msg/String | Count: 10" in info
    got, clocks = [], []
    ros.node.create_subscription(String, "/chatter", lambda m: got.append((m.data, time.monotonic())), 10)
    ros.node.create_subscription(Clock, "/clock", lambda m: clocks.append(m.clock.sec + m.clock.nanosec * 1e-9),
                                 QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    # --delay: the player waits for subscribers before the first message (an rclpy participant
    # that was already running, as this test's, takes up to ~3 s here to list a new one).
    play = subprocess.Popen([ROS2, "bag", "play", str(path), "--rate", "2", "--clock", "20", "--delay", "6"],
                            env=ros.env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ros.wait_for(lambda: ros.node.count_publishers("/chatter") and ros.node.count_publishers("/clock"), timeout=6,
                 what="the player's publishers")
    # The latched message goes out just before the first /chatter one; a transient-local
    # subscriber that joins after it still gets it.
    ros.wait_for(lambda: got, timeout=10, what="the first played message")
    late = []
    ros.node.create_subscription(String, "/latched", late.append,
                                 QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    ros.wait_for(lambda: play.poll() is not None, timeout=30, what="bag play to finish")
    out, err = play.communicate()
    assert play.returncode == 0, (out, err)
    assert "played 11 messages on 2 topics" in out
    ros.spin(0.3)
    assert [d for d, _ in got] == [f"m{i}" for i in range(10)], got
    span = got[-1][1] - got[0][1]
    assert 0.3 < span < 1.2, f"10 messages 0.1 s apart at rate 2 took {span:.2f} s"   # 0.45 s nominal
    assert clocks and all(1000.0 <= c <= 1001.2 for c in clocks), clocks[:5]
    assert [m.data for m in late] == ["map"], late
