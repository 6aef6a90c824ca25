#!/usr/bin/env python3
"""`bench.sh dds`: reliable message delivery between a Rust node (ros2-client/RustDDS, our
configuration) and rclpy (Fast DDS), both directions, Rust to Rust, and rclpy to rclpy as the
baseline measured in the same run: delivered share and latency percentiles for each message
size and rate. Prints a table (and latency ratios against rclpy -> rclpy); writes
results/dds.json."""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_launch import domains  # noqa: E402
RUST = str(ROOT / "target" / "release" / "multibot_dds_bench")
PY = [sys.executable, str(ROOT / "launch_scripts" / "bench" / "dds_peer.py")]
SIZES = {"100B": 100, "8KB": 8 * 1024, "160KB": 160 * 1024, "1MB": 1024 * 1024, "4MB": 4 * 1024 * 1024}
# The target's range: every size at 10 Hz, up to 1 MB at 100 Hz (4 MB at 100 Hz is 400 MB/s of
# Python conversion, beyond what rclpy itself sustains).
MAX_BYTES_PER_SECOND = 100 * 1024 * 1024
LIMITS = ("rmem_max", "wmem_max")


def kernel_limits():
    out = {}
    for name in LIMITS:
        try:
            out[name] = int(Path(f"/proc/sys/net/core/{name}").read_text())
        except (OSError, ValueError):
            out[name] = None
    return out


def set_kernel_limits(value):
    """Sets net.core.rmem_max and wmem_max (root only); returns the previous values."""
    before = kernel_limits()
    for name in LIMITS:
        try:
            Path(f"/proc/sys/net/core/{name}").write_text(str(value))
        except OSError as e:
            sys.exit(f"--kernel-limits needs root to write net.core.{name} ({e}); run "
                     f"'sudo sysctl -w net.core.rmem_max={value} net.core.wmem_max={value}' instead")
    return before
PAIRS = ["rclpy->rclpy", "rust->rclpy", "rclpy->rust", "rust->rust"]


def command(side, mode, topic, size, rate, count, depth):
    if side == "rust":
        return [RUST, "--ros-args", "-r", f"__node:=dds_bench_{mode}", "-p", f"mode:={mode}", "-p", f"topic:={topic}",
                "-p", f"size:={size}", "-p", f"rate:={float(rate)}", "-p", f"count:={count}", "-p", f"depth:={depth}"]
    return PY + [mode, "--topic", topic, "--size", str(size), "--rate", str(rate), "--count", str(count),
                 "--depth", str(depth)]


def percentile(xs, q):
    if not xs:
        return float("nan")
    xs = sorted(xs)
    k = (len(xs) - 1) * q
    lo, hi = int(k), min(int(k) + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def run_one(pair, size, rate, count, depth, domain, env_extra, sub_env_extra=None):
    """One case; `env_extra` goes to both processes, `sub_env_extra` to the subscriber only."""
    src, dst = pair.split("->")
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.update(env_extra)
    sub_env = dict(env, **(sub_env_extra or {}))
    topic = "/bench"
    sub = subprocess.Popen(command(dst, "sub", topic, size, rate, count, depth), env=sub_env,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)
    pub = subprocess.Popen(command(src, "pub", topic, size, rate, count, depth), env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        sub_out, sub_err = sub.communicate(timeout=90)
        pub_out, pub_err = pub.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        sub.kill()
        pub.kill()
        return {"error": "timeout"}
    try:
        r = json.loads(sub_out.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"error": f"subscriber output: {sub_out[-300:]} {sub_err[-500:]}"}
    lat = r["latency_ms"]
    return {"delivered": r["received"] / count, "received": r["received"], "sent": count,
            "p50": percentile(lat, 0.5), "p90": percentile(lat, 0.9), "p99": percentile(lat, 0.99),
            "max": max(lat) if lat else float("nan")}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer messages (for CI smoke runs)")
    ap.add_argument("--sizes", default=",".join(SIZES))
    ap.add_argument("--rates", default="10,100")
    ap.add_argument("--pairs", default=",".join(PAIRS))
    ap.add_argument("--depth", type=int, default=10)
    ap.add_argument("--seconds", type=float, default=6.0, help="publishing time per case")
    ap.add_argument("--env", action="append", default=[], help="extra VAR=VALUE for every process")
    ap.add_argument("--out", default=str(ROOT / "results" / "dds.json"))
    ap.add_argument("--kernel-limits", type=int, metavar="BYTES",
                    help="set net.core.rmem_max and wmem_max to BYTES for the run (root; restored "
                         "after), e.g. 212992, the stock value of most Linux installs")
    a = ap.parse_args()
    env_extra = dict(kv.split("=", 1) for kv in a.env)
    restore = set_kernel_limits(a.kernel_limits) if a.kernel_limits else None
    try:
        run_all(a, env_extra)
    finally:
        if restore:
            for name, value in restore.items():
                if value is not None:
                    Path(f"/proc/sys/net/core/{name}").write_text(str(value))


def run_all(a, env_extra):
    seconds = 1.0 if a.quick else a.seconds
    results = []
    domain = domains.claim()
    limits = kernel_limits()
    merged = dict(os.environ, **env_extra)
    profile = merged.get("FASTRTPS_DEFAULT_PROFILES_FILE", "")
    flow = {k: merged[k] for k in ("MULTIBOT_DDS_BULK_RATE", "MULTIBOT_DDS_BULK_BURST") if k in merged}
    print(f"kernel: net.core.rmem_max {limits['rmem_max']}, wmem_max {limits['wmem_max']}"
          f"{' (stock)' if limits['rmem_max'] == 212992 else ''}; rclpy's Fast DDS profile: "
          f"{profile or 'none (Fast DDS defaults)'}; RustDDS flow control: "
          f"{flow or 'default (256 MB/s, 128 KB bursts)'}")
    print(f"{'size':>6} {'rate':>5} {'pair':>13} {'delivered':>11} {'p50 ms':>8} {'p90 ms':>8} {'p99 ms':>8} {'max ms':>8}")
    for size_name in a.sizes.split(","):
        for rate in [int(r) for r in a.rates.split(",")]:
            if SIZES[size_name] * rate > MAX_BYTES_PER_SECOND:
                print(f"{size_name:>6} {rate:>5}  skipped (above {MAX_BYTES_PER_SECOND >> 20} MB/s)")
                continue
            count = max(10, int(rate * seconds))
            for pair in a.pairs.split(","):
                r = run_one(pair, SIZES[size_name], rate, count, a.depth, domain, env_extra)
                r.update(size=size_name, rate=rate, pair=pair)
                results.append(r)
                if "error" in r:
                    print(f"{size_name:>6} {rate:>5} {pair:>13} ERROR {r['error']}", flush=True)
                else:
                    print(f"{size_name:>6} {rate:>5} {pair:>13} {r['received']:>5}/{r['sent']:<5} "
                          f"{r['p50']:8.2f} {r['p90']:8.2f} {r['p99']:8.2f} {r['max']:8.2f}", flush=True)
    base = {(r["size"], r["rate"]): r for r in results if r["pair"] == "rclpy->rclpy" and "error" not in r}
    print("\np50 latency ratio against rclpy->rclpy at the same size and rate (target <= 2.0), "
          "and whether every message arrived:")
    ok = True
    for r in results:
        if r["pair"] == "rclpy->rclpy":
            continue
        b = base.get((r["size"], r["rate"]))
        if "error" in r or not b:
            print(f"{r['size']:>6} {r['rate']:>5} {r['pair']:>13}  n/a")
            ok = False
            continue
        ratio = r["p50"] / b["p50"] if b["p50"] > 0 else float("inf")
        all_in = r["received"] == r["sent"]
        ok &= all_in and ratio <= 2.0
        print(f"{r['size']:>6} {r['rate']:>5} {r['pair']:>13}  p50 x{ratio:5.2f}  p99 x{r['p99'] / b['p99']:5.2f}"
              f"  {'all delivered' if all_in else 'LOST %d' % (r['sent'] - r['received'])}")
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps({"env": env_extra, "depth": a.depth, "kernel": limits,
                                       "fastdds_profile": profile, "flow_control": flow,
                                       "results": results}, indent=1))
    print(f"\n{'target met' if ok else 'target NOT met'}; results in {a.out}")


if __name__ == "__main__":
    main()
