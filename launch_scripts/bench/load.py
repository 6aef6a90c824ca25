#!/usr/bin/env python3
"""Load: N robots in real time (multibot_sim, real_time_factor 1, office world, the robots
in a row along the corridor, standing) with a localizer per robot,
all on this machine. Measures, over a window, from one rclpy subscriber:

- how fast simulated time runs against wall time (/clock),
- every robot's odometry rate and every localizer's rtls/pose rate (the simulator publishes
  odometry at 50 Hz; a localizer answers every camera frame, 10 Hz, plus its publish_rate
  between frames),
- latency percentiles (P50/P90/P99) of odom and rtls/pose: receive time minus header stamp,
  against WALL time. The stamps are simulated time, so they are first put on the wall clock
  with the simulator's real-time schedule, estimated as the smallest (receive wall time -
  clock value) over every /clock message (the fastest /clock delivery, ~0.1 ms); a
  simulator that falls behind its schedule therefore shows up as latency, which is what a
  consumer sees. rtls/pose carries the stamp of the odometry it follows, so its latency
  includes the simulator -> localizer -> rclpy path;
- the CPU share of the simulator and of the localizers (from /proc).

Usage: . launch_scripts/env.sh; python launch_scripts/bench/load.py [--robots 16]
[--seconds 20] [--laser-beams 1080] [--no-localizers]. The rclpy subscriber shares the
machine's cores with the nodes it measures. tests/test_reliability.py uses `Recorder`,
`sim_args` and `localizer_args` for its load test (which asserts rates, not latencies)."""
import argparse
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_launch import domains  # noqa: E402


def robot_names(n):
    return [f"robot{i + 1}" for i in range(n)]


def sim_args(n, laser_beams=1080):
    """The simulator's command line: n robots 1.15 m apart along the office corridor (y = 8)."""
    xs = [1.2 + 1.15 * i for i in range(n)]
    if n > 16:
        raise SystemExit("at most 16 robots fit the corridor")
    return ["--ros-args", "-p", "world:=office", "-p", f"robots:=[{', '.join(robot_names(n))}]",
            "-p", f"robot_x:=[{', '.join(f'{x:.2f}' for x in xs)}]", "-p", f"robot_y:=[{', '.join(['8.0'] * n)}]",
            "-p", f"robot_yaw:=[{', '.join(['0.0'] * n)}]", "-p", "real_time_factor:=1.0",
            "-p", f"laser_beams:={laser_beams}"]


def localizer_args(name):
    return ["--ros-args", "-r", f"__ns:=/{name}", "-p", "use_sim_time:=true", "-p", "initial_yaw:=0.0"]


def percentile(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    k = (len(v) - 1) * q / 100.0
    lo, hi = math.floor(k), math.ceil(k)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def cpu_seconds(pid):
    """User + system CPU seconds of a process (and its threads)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return float("nan")


class Recorder:
    """Subscribes /clock, every robot's odom and rtls/pose on `node`; records receive wall
    times (time.time()) and stamps while `on` is set."""

    def __init__(self, node, names, poses=True):
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.on = False
        self.clock = []  # (wall, sim)
        self.odom = {n: [] for n in names}  # name -> [(wall, stamp)]
        self.pose = {n: [] for n in names} if poses else {}
        self.subs = [node.create_subscription(Clock, "/clock", self._clock,
                                              QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))]
        for n in names:
            self.subs.append(node.create_subscription(Odometry, f"/{n}/odom", lambda m, n=n: self._add(self.odom[n], m),
                                                      reliable))
            if poses:
                self.subs.append(node.create_subscription(PoseWithCovarianceStamped, f"/{n}/rtls/pose",
                                                          lambda m, n=n: self._add(self.pose[n], m), reliable))

    def _clock(self, m):
        if self.on:
            self.clock.append((time.time(), m.clock.sec + m.clock.nanosec * 1e-9))

    def _add(self, into, m):
        if self.on:
            into.append((time.time(), m.header.stamp.sec + m.header.stamp.nanosec * 1e-9))

    def everyone_heard(self):
        return self.clock and all(self.odom.values()) and all(self.pose.values())

    def start(self):
        for v in [self.clock, *self.odom.values(), *self.pose.values()]:
            v.clear()
        self.on = True
        self.t0 = time.time()

    def stop(self):
        self.on = False
        self.t1 = time.time()

    def report(self):
        """Figures over the recording window (rates in Hz, latencies in ms)."""
        wall = self.t1 - self.t0
        (w0, s0), (w1, s1) = self.clock[0], self.clock[-1]
        offset = min(w - s for w, s in self.clock)  # the schedule: wall = sim + offset
        lat = lambda recs: [1e3 * (w - (s + offset)) for w, s in recs]
        # Rates in simulated time: odometry stamps per simulated second.
        rate = lambda recs: (len(recs) - 1) / max(recs[-1][1] - recs[0][1], 1e-9) if len(recs) > 1 else 0.0
        wall_rate = lambda recs: len(recs) / wall
        odom_lat = [x for r in self.odom.values() for x in lat(r)]
        pose_lat = [x for r in self.pose.values() for x in lat(r)] or [float("nan")]
        poses = list(self.pose.values()) or [[]]
        return {
            "wall_s": wall,
            "real_time_factor": (s1 - s0) / (w1 - w0),
            "clock_msgs": len(self.clock),
            "odom_rate_min": min(wall_rate(r) for r in self.odom.values()),
            "odom_rate_max": max(wall_rate(r) for r in self.odom.values()),
            "odom_stamp_rate_min": min(rate(r) for r in self.odom.values()),
            "pose_rate_min": min(wall_rate(r) for r in poses),
            "pose_rate_max": max(wall_rate(r) for r in poses),
            "odom_latency_ms": [percentile(odom_lat, q) for q in (50, 90, 99)] + [max(odom_lat)],
            "pose_latency_ms": [percentile(pose_lat, q) for q in (50, 90, 99)] + [max(pose_lat)],
            "odom_msgs": len(odom_lat),
            "pose_msgs": sum(len(r) for r in self.pose.values()),
        }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", type=int, default=16)
    ap.add_argument("--seconds", type=float, default=20.0, help="measuring window (wall clock)")
    ap.add_argument("--laser-beams", type=int, default=1080, help="beams per scan (the simulator's default 1080)")
    ap.add_argument("--no-localizers", action="store_true", help="the simulator alone")
    a = ap.parse_args()
    import rclpy
    domain = domains.claim()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    bin_dir = ROOT / "target" / "release"
    names = robot_names(a.robots)
    logs = Path(os.environ.get("TMPDIR", "/tmp")) / f"multibot_load_{os.getpid()}"
    logs.mkdir(exist_ok=True)
    procs = {}
    ok = False
    try:
        procs["sim"] = subprocess.Popen([str(bin_dir / "multibot_sim"), *sim_args(a.robots, a.laser_beams)], env=env,
                                        stdout=open(logs / "sim.log", "w"), stderr=subprocess.STDOUT)
        if not a.no_localizers:
            for n in names:
                procs[n] = subprocess.Popen([str(bin_dir / "multibot_localizer"), *localizer_args(n)], env=env,
                                            stdout=open(logs / f"localizer_{n}.log", "w"), stderr=subprocess.STDOUT)
        rclpy.init(domain_id=domain)
        node = rclpy.create_node("load_bench")
        rec = Recorder(node, names, poses=not a.no_localizers)
        rec.on = True
        end = time.monotonic() + 60
        while not rec.everyone_heard():
            if time.monotonic() > end:
                raise SystemExit(f"not everyone heard within 60 s; logs in {logs}")
            rclpy.spin_once(node, timeout_sec=0.05)
        rclpy.spin_once(node, timeout_sec=2.0)
        cpu0 = {k: cpu_seconds(p.pid) for k, p in procs.items()}
        rec.start()
        end = time.monotonic() + a.seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        rec.stop()
        cpu = {k: (cpu_seconds(p.pid) - cpu0[k]) / (rec.t1 - rec.t0) for k, p in procs.items()}
        r = rec.report()
        dead = [k for k, p in procs.items() if p.poll() is not None]
        print(f"load: {a.robots} robots in the office, real_time_factor 1, {a.laser_beams} laser beams, "
              f"{0 if a.no_localizers else a.robots} localizers; {r['wall_s']:.1f} s window; {os.cpu_count()} cores")
        print(f"  simulated time per wall second (/clock): {r['real_time_factor']:.3f}")
        print(f"  odom per robot: {r['odom_rate_min']:.1f}-{r['odom_rate_max']:.1f} Hz (wall), "
              f">= {r['odom_stamp_rate_min']:.1f} per simulated second (50 published)")
        if not a.no_localizers:
            print(f"  rtls/pose per localizer: {r['pose_rate_min']:.1f}-{r['pose_rate_max']:.1f} Hz")
        print("  latency (receive wall time - stamp on the simulator's wall schedule), ms:")
        print(f"    odom      ({r['odom_msgs']:6d} msgs): P50 {r['odom_latency_ms'][0]:7.2f}  "
              f"P90 {r['odom_latency_ms'][1]:7.2f}  P99 {r['odom_latency_ms'][2]:7.2f}  max {r['odom_latency_ms'][3]:7.2f}")
        if not a.no_localizers:
            print(f"    rtls/pose ({r['pose_msgs']:6d} msgs): P50 {r['pose_latency_ms'][0]:7.2f}  "
                  f"P90 {r['pose_latency_ms'][1]:7.2f}  P99 {r['pose_latency_ms'][2]:7.2f}  max {r['pose_latency_ms'][3]:7.2f}")
        loc = [v for k, v in cpu.items() if k != "sim"]
        print(f"  CPU: simulator {100 * cpu['sim']:.0f} % of a core"
              + (f", localizers {100 * sum(loc):.0f} % in all ({100 * max(loc):.1f} % the busiest)" if loc else ""))
        if dead:
            print(f"  DEAD: {dead} (logs in {logs})")
            sys.exit(1)
        ok = True
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.terminate()
        for p in procs.values():
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
        if ok:
            shutil.rmtree(logs, ignore_errors=True)  # kept when something went wrong


if __name__ == "__main__":
    main()
