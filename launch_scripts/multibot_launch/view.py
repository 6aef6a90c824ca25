"""The live view: the running system served over the Foxglove WebSocket protocol
(foxglove-sdk's server, subprotocol `foxglove.sdk.v1`), as foxglove_bridge serves a ROS 2 graph, so that
Foxglove (app or browser) shows maps, scans, poses, paths, markers and tf while the team runs.

Every topic of the graph whose type the type store knows (Jazzy's and our multibot_msgs) is
advertised as a channel with its ROS 2 message definition (`ros2msg` schema) and CDR
encoding; messages go over unchanged, as the launcher's raw subscriptions take them. A topic
is subscribed in the run's domain only once a client subscribes to its channel (or when the
launcher's recorder or collector already takes it), so an idle view costs nothing; bytes go
out only to subscribed clients. Messages are logged at the simulated time of the run (header
stamp, else the last `/clock`: `record.SimStamps`) and the server broadcasts `/clock` as its
time (the `time` capability), so Foxglove's time line is the nodes' one. A latched topic
(`/sim/world`, `/tf_static`, the maps) gives a client that subscribes later its last message.

The server binds 127.0.0.1 by default, as DDS stays on loopback; `host` opens it to other
machines. `launch_scripts/foxglove/team.json` is the layout of the team view
(`python -m multibot_launch.view --write-layout` regenerates it)."""
import argparse
import sys
import threading
import time
from pathlib import Path

from .record import SimStamps, is_stamped, typestore
from .scenario import ROOT, matches_any

LAYOUT = ROOT / "launch_scripts" / "foxglove" / "team.json"
DEFAULT_PORT = 8765


class LiveView:
    def __init__(self, host="127.0.0.1", port=DEFAULT_PORT, exclude=(), name="multibot"):
        import foxglove
        from foxglove.websocket import Capability

        self._foxglove = foxglove
        self.ts = typestore()
        self.exclude = list(exclude)
        self.stamps = SimStamps()
        self.channels = {}        # topic -> [channel, stamped, hooked]
        self.skipped = {}         # topic -> reason
        self.wanted = set()       # topics a client subscribed to (set from the server's thread)
        self.resend = set()       # latched topics whose last message a new subscriber needs
        self.lock = threading.Lock()
        self.forwarded = 0
        self.closed = False
        self.server = foxglove.start_server(name=name, host=host, port=port, capabilities=[Capability.Time],
                                            supported_encodings=["cdr"], server_listener=_Listener(self))
        self.host = host
        self.port = self.server.port
        self.stamps.listeners.append(self.server.broadcast_time)

    @property
    def url(self):
        return f"ws://{self.host}:{self.port}"

    def app_url(self):
        """The Foxglove web app's address that opens this server as its data source."""
        try:
            return self.server.app_url()
        except Exception:  # noqa: BLE001 (an SDK without it, or a stopped server)
            return None

    def describe(self):
        """One line for the user: where to connect, and the layout."""
        app = self.app_url()
        return (f"live view on {self.url} (Foxglove: Open connection > Foxglove WebSocket > {self.url}"
                + (f", or open {app}" if app else "") + f"; team layout: {LAYOUT.relative_to(ROOT)})")

    def discover(self, obs):
        """Advertises the graph's new topics and subscribes those a client wants."""
        if self.closed:
            return
        types = obs.topic_types()
        self.stamps.follow(obs, types)
        for topic, type_name in types.items():
            if topic in self.channels or topic in self.skipped:
                continue
            if matches_any(topic, self.exclude):
                self.skipped[topic] = "excluded"
                continue
            if type_name not in self.ts.types:
                self.skipped[topic] = f"type {type_name} unknown to the type store"
                continue
            definition, _ = self.ts.generate_msgdef(type_name, ros_version=2)
            schema = self._foxglove.Schema(name=type_name, encoding="ros2msg", data=definition.encode())
            ch = self._foxglove.Channel(topic, schema=schema, message_encoding="cdr")
            self.channels[topic] = [ch, is_stamped(self.ts, type_name), False]
        with self.lock:
            wanted, self.wanted = self.wanted, set()
            resend, self.resend = self.resend, set()
        for topic, entry in self.channels.items():
            if entry[2] or not (topic in wanted or topic in obs.topics):
                continue
            t = obs.topics.get(topic)
            if t is None:
                qos = obs.qos_for(topic)
                if qos is None:   # its publisher left meanwhile: when it comes back
                    with self.lock:
                        self.wanted.add(topic)
                    continue
                t = obs.topic(topic, types.get(topic, ""), qos)
                if t is None:
                    self.skipped[topic] = "type not importable"
                    continue
            t.raw.append(self._forward)
            entry[2] = True
            resend.add(topic)
        for topic in resend:
            t = obs.topics.get(topic)
            if t is not None and t.latched and t.last is not None:
                self._forward(t, t.last)

    def _forward(self, topic, data):
        entry = self.channels.get(topic.name)
        if self.closed or entry is None or not entry[0].has_sinks():
            return
        data = bytes(data)
        entry[0].log(data, log_time=self.stamps.stamp(data, entry[1]))
        self.forwarded += 1

    def _subscribed(self, topic):
        with self.lock:
            self.wanted.add(topic)
            self.resend.add(topic)

    def close(self):
        if not self.closed:
            self.closed = True
            for entry in self.channels.values():
                entry[0].close()
            self.server.stop()


class _Listener:
    """The server's callbacks (its own thread): a subscription is noted for `discover`."""

    def __init__(self, view):
        self.view = view

    def on_subscribe(self, client, channel):
        self.view._subscribed(channel.topic)

    def on_unsubscribe(self, client, channel):
        pass


# --- the team view's layout -------------------------------------------------------------------
def team_layout(robots=("robot1", "robot2", "robot3")):
    """The Foxglove layout of the team view: a 3D panel in the map frame (team map, each
    robot's scan, SLAM pose, plan, local plan, frontiers), beside a plot of the explored share
    each explorer reports, and the nodes' log (`/rosout`)."""
    import foxglove.layouts as fl

    colours = ["#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#46f0f0"]
    topics = {"/map": fl.BaseRendererRosOccupancyGridTopicSettings(visible=True),
              "/sim/world": fl.BaseRendererRosOccupancyGridTopicSettings(visible=False)}
    for i, r in enumerate(robots):
        c = colours[i % len(colours)]
        topics[f"/{r}/scan"] = fl.BaseRendererLaserScanTopicSettings(visible=True, color_mode="flat", flat_color=c,
                                                                     point_size=3)
        topics[f"/{r}/slam/pose"] = fl.BaseRendererPoseTopicSettings(visible=True, color=c)
        topics[f"/{r}/ground_truth"] = fl.BaseRendererPoseTopicSettings(visible=False)
        topics[f"/{r}/plan"] = fl.BaseRendererPosesTopicSettings(visible=True, gradient=[c, c])
        topics[f"/{r}/local_plan"] = fl.BaseRendererPosesTopicSettings(visible=True, gradient=[c, "#ffffff"])
        topics[f"/{r}/frontiers"] = fl.BaseRendererRosMarkerTopicSettings(visible=True)
        topics[f"/{r}/local_costmap"] = fl.BaseRendererRosOccupancyGridTopicSettings(visible=False)
    three_d = fl.ThreeDeePanel(title="team (map frame)", config=fl.ThreeDeeConfig(
        follow_tf="map", follow_mode="follow-none", topics=topics,
        camera_state=fl.ThreeDeeCameraState(perspective=False, distance=30.0, phi=0.0, theta_offset=90.0,
                                            target=[10.0, 8.0, 0.0])))
    plot = fl.PlotPanel(title="explored share (each explorer's map)", config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=f"/{r}/exploration/status.explored_share", label=r, color=colours[i % len(colours)])
               for i, r in enumerate(robots)]))
    log = fl.LogPanel(title="log")
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=three_d),
        fl.SplitItem(proportion=1, content=fl.SplitContainer(direction="column", items=[
            fl.SplitItem(proportion=1, content=plot), fl.SplitItem(proportion=1, content=log)]))]))


def layout_json():
    import json
    return json.dumps(json.loads(team_layout().to_json()), indent=2, sort_keys=True) + "\n"


# --- standalone: a view of whatever runs in the domain (a launch, a bag being played) ------------
def main(argv=None):
    import os
    ap = argparse.ArgumentParser(prog="python -m multibot_launch.view",
                                 description="Serve the ROS graph of a domain over the Foxglove WebSocket protocol "
                                 "until Ctrl-C (launch.py --view does it for a run).")
    ap.add_argument("--domain", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0") or 0))
    ap.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1: this machine only)")
    ap.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port (default {DEFAULT_PORT}; 0: any free one)")
    ap.add_argument("--exclude", action="append", default=[], metavar="PATTERN", help="topics not to serve")
    ap.add_argument("--write-layout", action="store_true", help=f"write {LAYOUT.relative_to(ROOT)} and exit")
    a = ap.parse_args(argv)
    if a.write_layout:
        LAYOUT.parent.mkdir(parents=True, exist_ok=True)
        LAYOUT.write_text(layout_json())
        print(f"wrote {LAYOUT}")
        return 0
    from .observer import Observer
    obs = Observer(a.domain, name="multibot_view")
    view = LiveView(a.host, a.port, a.exclude)
    print(f"domain {a.domain}: {view.describe()}", flush=True)
    try:
        next_discover = 0.0
        while True:
            obs.spin(0.1)
            if time.monotonic() >= next_discover:
                view.discover(obs)
                next_discover = time.monotonic() + 1.0
    except KeyboardInterrupt:
        pass
    finally:
        view.close()
        obs.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
