#!/usr/bin/env python3
"""The rclpy end of the DDS benchmark, with the same protocol as `multibot_dds_bench`:
`pub` publishes stamped OccupancyGrids (stamp = wall-clock send time, info.width = sequence
number); `sub` receives them and prints one JSON line with sequence numbers and latencies."""
import argparse
import json
import time

import rclpy
from nav_msgs.msg import OccupancyGrid
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

OVERHEAD = 104  # serialized size of an empty OccupancyGrid, with the CDR encapsulation


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["pub", "sub"])
    ap.add_argument("--topic", default="/bench")
    ap.add_argument("--size", type=int, default=100)
    ap.add_argument("--rate", type=float, default=10.0)
    ap.add_argument("--count", type=int, default=60)
    ap.add_argument("--depth", type=int, default=10)
    ap.add_argument("--linger", type=float, default=3.0)
    ap.add_argument("--match-timeout", type=float, default=20.0)
    a = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node(f"dds_bench_py_{a.mode}")
    qos = QoSProfile(depth=a.depth, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
    if a.mode == "pub":
        pub = node.create_publisher(OccupancyGrid, a.topic, qos)
        end = time.monotonic() + a.match_timeout
        while pub.get_subscription_count() == 0:
            if time.monotonic() > end:
                raise SystemExit(f"no subscriber on {a.topic}")
            rclpy.spin_once(node, timeout_sec=0.02)
        time.sleep(0.5)
        grid = OccupancyGrid()
        grid.data = bytes(max(0, a.size - OVERHEAD))  # int8[] accepts bytes-like: no per-element copy
        period = 1.0 / a.rate
        t_next = time.monotonic()
        for seq in range(a.count):
            t_next += period
            delay = t_next - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            grid.info.width = seq
            ns = time.time_ns()
            grid.header.stamp.sec, grid.header.stamp.nanosec = divmod(ns, 1_000_000_000)
            pub.publish(grid)
        print(json.dumps({"sent": a.count, "write_errors": 0}), flush=True)
        end = time.monotonic() + a.linger
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    else:
        lat = {}
        dup = [0]

        def cb(m):
            now = time.time_ns()
            seq = m.info.width
            if seq in lat:
                dup[0] += 1
            lat[seq] = (now - (m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec)) * 1e-6

        node.create_subscription(OccupancyGrid, a.topic, cb, qos)
        deadline = time.monotonic() + a.match_timeout + a.count / a.rate + a.linger
        last = len(lat)
        while len(lat) < a.count and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
            if len(lat) != last:
                last = len(lat)
                deadline = time.monotonic() + a.linger
        seqs = sorted(lat)
        print(json.dumps({"received": len(lat), "duplicates": dup[0], "seqs": seqs,
                          "latency_ms": [lat[s] for s in seqs]}), flush=True)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
