#!/usr/bin/env python3
"""`launch_scripts/bench.sh system [--duration S] [--rtf X] [--no-record] [--scenario NAME]`:
runs the main scenario (explore) end to end through launch.py for a fixed simulated
duration and prints its wall time as a multiple of simulated time (whole run, and while the
simulation ran) and its peak memory: the sum of the nodes' peak resident set sizes (VmHWM
from /proc/PID/status, read by the launcher just before it stops them) and the launcher's own.
The run folder stays in target/bench_system/ (metrics.json has every figure)."""
import argparse
import json
import os
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_launch import domains  # noqa: E402


def main():
    ap = argparse.ArgumentParser(prog="bench.sh system", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="explore")
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds (default 60)")
    ap.add_argument("--rtf", type=float, help="real-time factor (default: the scenario's)")
    ap.add_argument("--no-record", action="store_true")
    a = ap.parse_args()
    run_dir = ROOT / "target" / "bench_system" / f"{datetime.now():%Y%m%d-%H%M%S}-{a.scenario}"
    domain = domains.claim()
    cmd = [sys.executable, str(ROOT / "launch_scripts" / "launch.py"), a.scenario, "--duration", str(a.duration),
           "--run-dir", str(run_dir), "--domain", str(domain)]
    if a.rtf:
        cmd += ["--rtf", str(a.rtf)]
    if a.no_record:
        cmd.append("--no-record")
    t0 = time.monotonic()
    r = subprocess.run(cmd)
    wall = time.monotonic() - t0
    metrics = run_dir / "metrics.json"
    if r.returncode != 0 or not metrics.exists():
        sys.exit(f"bench.sh system: the run failed (exit status {r.returncode}); see {run_dir}")
    m = json.loads(metrics.read_text())
    sim = m["sim_time_s"]
    print(f"\nsystem benchmark: scenario {a.scenario}, {sim:.1f} s simulated, real_time_factor {m['rtf_requested']:g} "
          f"requested, {'not ' if a.no_record else ''}recording, {len(m['nodes'])} processes")
    print(f"  whole run (start, wait until up, simulate, save maps, stop, report): {wall:.1f} s wall = "
          f"{wall / sim:.2f} x simulated time")
    print(f"  while simulating: {m['sim_wall_s']:.1f} s wall for {m['sim_span_s']:.1f} s simulated = "
          f"{m['sim_wall_s'] / m['sim_span_s']:.2f} x simulated time (achieved rtf {m['rtf']:.2f}); "
          f"start-up {m['startup_s']:.1f} s, end to report {m['stop_s']:.1f} s")
    print(f"  peak memory: {m['peak_rss_mb_sum']:.0f} MB, the sum of the nodes' peak RSS (VmHWM); "
          f"launcher {m['launcher']['peak_rss_mb']:.0f} MB, {m['launcher']['cpu_s']:.1f} s CPU")
    by_binary = {}
    for n in m["nodes"]:
        b = by_binary.setdefault(n["binary"], [0, 0.0])
        b[0] += 1
        b[1] += n["peak_rss_mb"]
    print("  per binary: " + ", ".join(f"{k} {c} x {s / c:.0f} MB" for k, (c, s) in sorted(by_binary.items())))
    if m.get("exploration"):
        print(f"  explored {100 * m['exploration']['explored_share']:.1f} % of the free space")
    print(f"  run folder {run_dir}")


if __name__ == "__main__":
    main()
