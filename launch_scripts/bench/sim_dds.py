#!/usr/bin/env python3
"""The simulator node publishing everything over DDS as fast as it can (real_time_factor 0):
8 robots with full lasers in the office world. Measures simulated seconds per wall second
from /clock as seen by an rclpy subscriber, and how many scans of robot1 it received per
simulated second (10 expected), once with the simulator on one thread and once on all cores
(its `threads` parameter). Target: >= 40x real time."""
import argparse
import os
import sys
import subprocess
import time
from pathlib import Path

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_launch import domains  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--robots", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=10.0, help="wall-clock measuring time")
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 0],
                    help="simulator threads parameters to measure, in turn (0 = all cores)")
    a = ap.parse_args()
    for threads in a.threads:
        measure(a, threads)


def measure(a, threads):
    domain = domains.claim()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    names = ", ".join(f"robot{i + 1}" for i in range(a.robots))
    sim = subprocess.Popen([str(ROOT / "target/release/multibot_sim"), "--ros-args", "-p", "world:=office",
                            "-p", f"robots:=[{names}]", "-p", "real_time_factor:=0.0",
                            "-p", f"threads:={threads}"],
                           env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    node = None
    try:
        rclpy.init(domain_id=domain)
        node = rclpy.create_node("sim_dds_bench")
        clocks, scans = [], []
        be = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        node.create_subscription(Clock, "/clock", lambda m: clocks.append((time.monotonic(), m.clock.sec + m.clock.nanosec * 1e-9)), be)
        node.create_subscription(LaserScan, "/robot1/scan", lambda m: scans.append(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9), be)
        end = time.monotonic() + 20
        while not clocks and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        clocks.clear()
        scans.clear()
        end = time.monotonic() + a.seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        if len(clocks) < 2:
            raise SystemExit("no /clock received")
        (w0, s0), (w1, s1) = clocks[0], clocks[-1]
        factor = (s1 - s0) / (w1 - w0)
        in_window = [s for s in scans if s0 <= s <= s1]
        label = "all cores" if threads == 0 else f"{threads} thread{'s' if threads > 1 else ''}"
        print(f"simulator node over DDS, office world, {a.robots} robots with lasers, real_time_factor 0, "
              f"threads:={threads} ({label}, of {os.cpu_count()}):")
        print(f"  {factor:8.1f} x real time (target >= 40x)")
        print(f"  robot1 scans received by rclpy: {len(in_window) / max(s1 - s0, 1e-9):.2f} per simulated second "
              f"(10 published; best-effort subscriber, so fewer means rclpy fell behind)")
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
        sim.terminate()
        sim.wait(10)


if __name__ == "__main__":
    main()
