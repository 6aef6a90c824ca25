"""A client of the live view (`view.py`) that speaks the Foxglove WebSocket protocol with the
`websockets` package (not the SDK that serves it): what Foxglove receives, for the tests and
for a headless look at a run: `python -m multibot_launch.view_client URL --snapshot FILE.png`
draws the team map, each robot's scan (placed at its SLAM pose) and poses as received."""
import argparse
import json
import math
import struct
import sys
import time

import websockets.sync.client as websockets

# The SDK's protocol name (foxglove_bridge's older one is foxglove.websocket.v1; the app speaks
# both): offered both, the server picks.
SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA, TIME = 1, 2


class Client:
    """A minimal Foxglove WebSocket client: channels as advertised, subscriptions by topic,
    and the binary frames it gets (message data and time)."""

    def __init__(self, url):
        self.ws = websockets.connect(url, subprotocols=SUBPROTOCOLS, open_timeout=10, max_size=None).__enter__()
        if self.ws.subprotocol not in SUBPROTOCOLS:
            self.ws.close()
            raise ConnectionError(f"{url}: the server speaks {self.ws.subprotocol!r}, not {SUBPROTOCOLS}")
        self.info = None
        self.channels = {}        # topic -> advertised channel
        self.subs = {}            # subscription id -> topic
        self.messages = {}        # topic -> [(log time ns, payload)]
        self.times = []           # ns, from the server's time frames

    def pump(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                frame = self.ws.recv(timeout=max(end - time.monotonic(), 0.01))
            except TimeoutError:
                return
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "serverInfo":
                    self.info = msg
                elif msg["op"] == "advertise":
                    for ch in msg["channels"]:
                        self.channels[ch["topic"]] = ch
                elif msg["op"] == "unadvertise":
                    gone = set(msg["channelIds"])
                    self.channels = {t: c for t, c in self.channels.items() if c["id"] not in gone}
            elif frame[0] == MESSAGE_DATA:
                sub, stamp = struct.unpack_from("<IQ", frame, 1)
                self.messages.setdefault(self.subs[sub], []).append((stamp, bytes(frame[13:])))
            elif frame[0] == TIME:
                self.times.append(struct.unpack_from("<Q", frame, 1)[0])

    def wait(self, predicate, timeout, what):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return
            self.pump(0.2)
        raise AssertionError(f"no {what} within {timeout} s; advertised: {sorted(self.channels)}; "
                             f"received: { {t: len(m) for t, m in self.messages.items()} }")

    def subscribe(self, *topics):
        subs = []
        for t in topics:
            sid = len(self.subs) + 1
            self.subs[sid] = t
            subs.append({"id": sid, "channelId": self.channels[t]["id"]})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def close(self):
        self.ws.close()




def _yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def snapshot(url, out, seconds=3.0):
    """Subscribes the team map, each robot's scan and SLAM pose for `seconds`, then draws the
    last of each: what a Foxglove 3D panel in the map frame shows."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from nav_msgs.msg import OccupancyGrid
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import LaserScan

    c = Client(url)
    try:
        c.wait(lambda: "/map" in c.channels, 20, "the team map's channel")
        c.pump(1.0)
        robots = sorted({t.split("/")[1] for t in c.channels if t.endswith("/scan") and t.count("/") == 2})
        topics = ["/map"] + [f"/{r}/{k}" for r in robots for k in ("scan", "slam/pose") if f"/{r}/{k}" in c.channels]
        c.subscribe(*topics)
        c.wait(lambda: "/map" in c.messages, 20, "the team map")
        c.pump(seconds)
    finally:
        c.close()
    g = deserialize_message(c.messages["/map"][-1][1], OccupancyGrid)
    w, h, res = g.info.width, g.info.height, g.info.resolution
    ox, oy = g.info.origin.position.x, g.info.origin.position.y
    cells = np.array(g.data, dtype=np.int16).reshape(h, w)
    img = np.where(cells < 0, 0.75, 1.0 - np.clip(cells, 0, 100) / 100.0)
    known = np.argwhere(cells >= 0)
    (r0, c0), (r1, c1) = (known.min(0), known.max(0)) if len(known) else ((0, 0), (h - 1, w - 1))
    pad = int(1.0 / res)   # the known part and a metre round it
    r0, c0, r1, c1 = max(r0 - pad, 0), max(c0 - pad, 0), min(r1 + pad, h - 1), min(c1 + pad, w - 1)
    img = img[r0:r1 + 1, c0:c1 + 1]
    ext = (ox + c0 * res, ox + (c1 + 1) * res, oy + r0 * res, oy + (r1 + 1) * res)
    fig, ax = plt.subplots(figsize=(8, 8 * img.shape[0] / max(img.shape[1], 1) + 0.8), dpi=110)
    ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="lower", extent=ext)
    colours = ["#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#46f0f0"]
    for i, r in enumerate(robots):
        col = colours[i % len(colours)]
        poses = c.messages.get(f"/{r}/slam/pose")
        scans = c.messages.get(f"/{r}/scan")
        if not poses:
            continue
        p = deserialize_message(poses[-1][1], PoseWithCovarianceStamped).pose.pose
        x, y, yaw = p.position.x, p.position.y, _yaw(p.orientation)
        if scans:
            s = deserialize_message(scans[-1][1], LaserScan)
            a = s.angle_min + s.angle_increment * np.arange(len(s.ranges)) + yaw
            rng = np.array(s.ranges)
            ok = np.isfinite(rng) & (rng >= s.range_min) & (rng <= s.range_max)
            ax.scatter(x + rng[ok] * np.cos(a[ok]), y + rng[ok] * np.sin(a[ok]), s=1.5, color=col)
        ax.plot([x], [y], "o", color=col, markersize=7, label=f"{r} (SLAM pose, scan)")
        ax.arrow(x, y, 0.6 * math.cos(yaw), 0.6 * math.sin(yaw), width=0.05, color=col)
    t = (c.times[-1] if c.times else c.messages["/map"][-1][0]) * 1e-9
    ax.set_title(f"live view at {t:.1f} s simulated: /map, scans, SLAM poses (as received)", fontsize=10)
    ax.set_xlabel("x (m, map frame)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return robots


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m multibot_launch.view_client",
                                 description="Connect to a live view and draw what it serves.")
    ap.add_argument("url", help="ws://HOST:PORT, as launch.py --view prints it")
    ap.add_argument("--snapshot", required=True, metavar="FILE.png")
    ap.add_argument("--seconds", type=float, default=3.0, help="how long to listen (default 3)")
    a = ap.parse_args(argv)
    robots = snapshot(a.url, a.snapshot, a.seconds)
    print(f"wrote {a.snapshot} ({len(robots)} robots)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
