"""rclpy sees a Rust node's name, namespace, topics, types and services as `ros2 node list`,
`ros2 topic list -t` and `ros2 service list -t` would; remapping and namespacing work."""
from std_msgs.msg import Header

from test_messages import reliable


def by_node(ros, fn, name, ns):
    return dict(fn(name, ns))


def test_name_namespace_topics_and_types(ros):
    ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/robot1", "-p", "sample_period:=0.0")
    ros.wait_node("msg_probe", "/robot1")
    n = ros.node
    # Discovery brings the writers in one by one: wait for every one asserted below (a
    # count alone passed with GameState's still missing under load).
    expected = ["/robot1/probe/echo/geometry_msgs_PoseStamped", "/robot1/probe/echo/multibot_msgs_GameState",
                "/robot1/probe/echo/tf2_msgs_TFMessage", "/rosout", "/parameter_events"]
    pubs = ros.wait_for(lambda: (lambda d: d if len(d) > 40 and all(k in d for k in expected) else None)(
        by_node(ros, n.get_publisher_names_and_types_by_node, "msg_probe", "/robot1")), what="publishers")
    assert pubs["/robot1/probe/echo/geometry_msgs_PoseStamped"] == ["geometry_msgs/msg/PoseStamped"]
    assert pubs["/robot1/probe/echo/multibot_msgs_GameState"] == ["multibot_msgs/msg/GameState"]
    assert pubs["/robot1/probe/echo/tf2_msgs_TFMessage"] == ["tf2_msgs/msg/TFMessage"]
    assert pubs["/rosout"] == ["rcl_interfaces/msg/Log"]
    assert pubs["/parameter_events"] == ["rcl_interfaces/msg/ParameterEvent"]
    # sample_period 0: no sample publishers
    assert not [t for t in pubs if "/probe/sample/" in t]
    subs = by_node(ros, n.get_subscriber_names_and_types_by_node, "msg_probe", "/robot1")
    assert subs["/robot1/probe/in/nav_msgs_OccupancyGrid"] == ["nav_msgs/msg/OccupancyGrid"]
    srvs = ros.wait_for(lambda: (lambda d: d if len(d) >= 13 else None)(
        by_node(ros, n.get_service_names_and_types_by_node, "msg_probe", "/robot1")), what="services")
    for s in ["get_parameters", "set_parameters", "list_parameters", "describe_parameters",
              "get_parameter_types", "set_parameters_atomically"]:
        assert f"/robot1/msg_probe/{s}" in srvs
    assert srvs["/robot1/probe/srv/multibot_msgs_Teleport"] == ["multibot_msgs/srv/Teleport"]
    assert srvs["/robot1/probe/srv/std_srvs_Trigger"] == ["std_srvs/srv/Trigger"]
    # the whole-graph view (`ros2 topic list -t`) agrees
    topics = dict(n.get_topic_names_and_types())
    assert topics["/robot1/probe/in/sensor_msgs_LaserScan"] == ["sensor_msgs/msg/LaserScan"]


def test_remapping_node_name_and_nested_namespace(ros):
    ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/team/robot2", "-r", "__node:=renamed",
              "-r", "probe/in/std_msgs_Header:=/elsewhere/header_in",
              "-r", "renamed:probe/echo/std_msgs_Header:=~/header_out",
              "-r", "other_node:probe/echo/std_msgs_Header:=/never", "-p", "sample_period:=0.0")
    ros.wait_node("renamed", "/team/robot2")
    got = []
    ros.node.create_subscription(Header, "/team/robot2/renamed/header_out", got.append, reliable())
    pub = ros.node.create_publisher(Header, "/elsewhere/header_in", reliable())
    ros.wait_for(lambda: pub.get_subscription_count() > 0 and
                 ros.node.count_publishers("/team/robot2/renamed/header_out") > 0, what="remapped endpoints")
    topics = dict(ros.node.get_topic_names_and_types())
    assert "/team/robot2/probe/in/std_msgs_Header" not in topics
    assert "/never" not in topics
    h = Header(frame_id="remapped")
    h.stamp.sec = 7
    pub.publish(h)
    ros.wait_for(lambda: got, what="echo through remapped names")
    assert got[0].frame_id == "remapped" and got[0].stamp.sec == 7
