"""The live view (`launch.py --view`, issue 20): the run served over the Foxglove WebSocket
protocol, checked with a WebSocket client of our own on the `websockets` package (not the SDK
that serves it, `multibot_launch.view_client`): the server's info and time, every topic of the
run advertised with its ROS 2 message definition, and the team map, a robot's scan and the
latched world decoded with rclpy from the CDR the server sends, at the run's simulated time.
The team layout in the repository is what the code generates, and names only topics that the
running main scenario advertises."""
import json
import re
import sys
import time

import pytest

from conftest import ROOT
from test_launch import Launcher

sys.path.insert(0, str(ROOT / "launch_scripts"))

from multibot_launch.view_client import Client  # noqa: E402


def view_url(launcher):
    launcher.wait_for("live view on ws://", 120)
    m = re.search(r"live view on (ws://127\.0\.0\.1:\d+)", launcher.output)
    assert m, launcher.output
    return m.group(1)


@pytest.mark.serial
def test_the_live_view_serves_the_run_to_a_foxglove_websocket_client(tmp_path):
    from nav_msgs.msg import OccupancyGrid
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import LaserScan

    from multibot_launch import view

    la = Launcher("explore", "--duration", "30", "--no-record", "--view", "--view-port", "0", run_dir=tmp_path / "run")
    clients = []
    try:
        c = Client(view_url(la))
        clients.append(c)
        c.wait(lambda: c.info is not None, 10, "serverInfo")
        assert "time" in c.info["capabilities"] and "cdr" in c.info.get("supportedEncodings", []), c.info
        want = ["/map", "/robot1/scan", "/sim/world"]
        c.wait(lambda: all(t in c.channels for t in want), 60, f"channels {want}")
        for t in want:
            ch = c.channels[t]
            assert ch["encoding"] == "cdr" and ch["schemaEncoding"] == "ros2msg", ch
        assert c.channels["/robot1/scan"]["schemaName"] == "sensor_msgs/msg/LaserScan"
        assert c.channels["/map"]["schemaName"] == "nav_msgs/msg/OccupancyGrid"
        assert c.channels["/map"]["schema"].startswith("std_msgs/Header header\n")
        assert "MSG: nav_msgs/MapMetaData" in c.channels["/map"]["schema"]
        c.subscribe(*want)
        c.wait(lambda: len(c.messages.get("/robot1/scan", [])) >= 5 and "/map" in c.messages
               and "/sim/world" in c.messages and len(c.times) >= 5, 60, "scans, the map, the world and time")

        for stamp, data in c.messages["/robot1/scan"]:
            scan = deserialize_message(data, LaserScan)
            assert scan.header.frame_id.endswith("laser") or scan.header.frame_id.startswith("robot1"), scan.header
            # Logged at the simulated time of its header.
            assert stamp == scan.header.stamp.sec * 1_000_000_000 + scan.header.stamp.nanosec
            n = round((scan.angle_max - scan.angle_min) / scan.angle_increment) + 1
            assert len(scan.ranges) == n and n >= 90, (len(scan.ranges), n)
            finite = [r for r in scan.ranges if r == r and r != float("inf")]
            assert finite and all(scan.range_min <= r <= scan.range_max for r in finite)
        stamps = [s for s, _ in c.messages["/robot1/scan"]]
        assert stamps == sorted(stamps) and stamps[-1] > stamps[0]
        for topic in ("/map", "/sim/world"):
            g = deserialize_message(c.messages[topic][-1][1], OccupancyGrid)
            assert g.header.frame_id == "map" and g.info.resolution > 0, (topic, g.header, g.info)
            assert g.info.width * g.info.height == len(g.data) > 1000, (topic, g.info)
            assert set(g.data) <= set(range(-1, 101)) and 100 in set(g.data), topic
        world = deserialize_message(c.messages["/sim/world"][-1][1], OccupancyGrid)
        assert -1 not in set(world.data)       # the ground truth knows every cell
        # The server's time is the run's simulated time (30 s run), not the wall clock.
        assert 0 < c.times[-1] < 40e9 and c.times == sorted(c.times), c.times[-5:]
        assert abs(c.times[-1] - stamps[-1]) < 5e9

        # A client that comes later still gets the latched world (published once, at the start).
        late = Client(view_url(la))
        clients.append(late)
        late.wait(lambda: "/sim/world" in late.channels, 20, "the world's channel")
        late.subscribe("/sim/world")
        late.wait(lambda: "/sim/world" in late.messages, 10, "the latched world")

        # The team layout names only topics the main scenario advertises, and is what the code makes.
        layout = json.loads(view.LAYOUT.read_text())
        assert view.LAYOUT.read_text() == view.layout_json(), \
            "launch_scripts/foxglove/team.json is stale: python -m multibot_launch.view --write-layout"
        named = set(re.findall(r'"(/[a-z0-9_/]+)"', json.dumps(layout)))
        missing = {t.split(".")[0] for t in named} - set(c.channels)
        assert not missing, f"the layout names topics the run does not advertise: {sorted(missing)}"
        assert la.wait(120) == 0, la.output
    finally:
        for cl in clients:
            cl.close()
        if la.p.poll() is None:
            la.p.kill()


def test_a_taken_view_port_is_a_warning_not_a_failed_run(tmp_path):
    """The view is an extra: a port already in use gets a clear warning and the run goes on."""
    import socket
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen()
    port = s.getsockname()[1]
    try:
        la = Launcher("rtls", "--duration", "3", "--no-record", "--view", "--view-port", port, run_dir=tmp_path / "run")
        assert la.wait(180) == 0, la.output
        assert "WARNING: no live view" in la.output, la.output
    finally:
        s.close()
