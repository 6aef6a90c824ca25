#!/usr/bin/env python3
"""Discovery reproduction: many DDS participants started at once on loopback, one ROS domain.

Each run starts `--rust` `multibot_discovery_probe` processes and `--rclpy` rclpy peers (this
script in `peer` mode) within a fraction of a second, all in one fresh ROS domain. Probe i
publishes a latched `geometry_msgs/Point` on `/disc/p<i>` every 0.5 s and subscribes to every
other probe's topic; after `--duration` s each reports from whom it received anything. A
(reader, writer) pair that never delivered is a missing pair. While the probes run, `ss -uapn`
maps each process to its UDP ports, hence its DDS participant id
(metatraffic unicast port = 7400 + 250 * domain + 10 + 2 * id), printed beside each missing pair.

    . launch_scripts/env.sh
    python launch_scripts/bench/discovery.py --rust 20 --rclpy 2 --runs 5

Prints one line per run and a summary; `--json FILE` writes every run's figures. The default
domains are claimed like the tests' (`multibot_launch.domains`: ids clear of the kernel's
ephemeral ports, locked against other runs); `--domain N` uses N, N+1, ... instead.
`--probe` runs another build of the probe (e.g. one from before a change) for comparisons.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_launch import domains  # noqa: E402
RUST = str(ROOT / "target" / "release" / "multibot_discovery_probe")


def peer_main(argv):
    """rclpy peer: the same behaviour as the Rust probe."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--id", type=int, required=True)
    ap.add_argument("--count", type=int, required=True)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--prefix", default="/disc")
    a = ap.parse_args(argv)
    import rclpy
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from geometry_msgs.msg import Point

    start = time.monotonic()
    rclpy.init()
    node = rclpy.create_node(f"discovery_peer_{a.id}")
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = node.create_publisher(Point, f"{a.prefix}/p{a.id}", qos)
    first = {}

    def got(m):
        first.setdefault(int(m.x), round(time.monotonic() - start, 3))

    subs = [node.create_subscription(Point, f"{a.prefix}/p{j}", got, qos) for j in range(a.count) if j != a.id]
    seq = [0]

    def tick():
        pub.publish(Point(x=float(a.id), y=float(seq[0])))
        seq[0] += 1

    node.create_timer(0.5, tick)
    tick()
    while time.monotonic() - start < a.duration:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps({"id": a.id, "os_pid": os.getpid(), "first_s": {str(k): v for k, v in sorted(first.items())},
                      "missing": [j for j in range(a.count) if j != a.id and j not in first]}), flush=True)
    del subs
    node.destroy_node()
    rclpy.shutdown()


def udp_ports_by_pid():
    """{os pid: set of bound UDP ports} from `ss -uapn`."""
    out = subprocess.run(["ss", "-uapn"], capture_output=True, text=True).stdout
    ports = {}
    for line in out.splitlines():
        m = re.search(r"\s(\S+):(\d+)\s+\S+\s+users:\(\((.*)\)\)", line)
        if not m:
            continue
        for pid in re.findall(r"pid=(\d+)", m.group(3)):
            ports.setdefault(int(pid), set()).add(int(m.group(2)))
    return ports


def participant_id(ports, domain):
    """The DDS participant id from a process's metatraffic unicast port, or None."""
    base = 7400 + 250 * domain + 10
    ids = sorted((p - base) // 2 for p in ports if base <= p < base + 250 and (p - base) % 2 == 0)
    return ids[0] if ids else None


def run_once(domain, n_rust, n_rclpy, duration, log_dir, stagger=0.0, rclpy_first=0.0, probe=RUST,
             rust_first=0.0):
    count = n_rust + n_rclpy
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    procs = []

    def start_rclpy():
        for i in range(n_rust, count):
            cmd = [sys.executable, __file__, "peer", "--id", str(i), "--count", str(count), "--duration",
                   str(duration)]
            procs.append((i, "rclpy", subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE,
                                                       stderr=subprocess.PIPE, text=True)))

    def start_rust():
        for i in range(n_rust):
            cmd = [probe, "--ros-args", "-r", f"__node:=probe{i}", "-p", f"id:={i}", "-p", f"count:={count}",
                   "-p", f"duration:={float(duration)}"]
            procs.append((i, "rust", subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE,
                                                      stderr=subprocess.PIPE, text=True)))
            if stagger:
                time.sleep(stagger)

    if rust_first:
        start_rust()
        time.sleep(rust_first)  # the Rust probes already running when the rclpy peers start
        start_rclpy()
    else:
        # rclpy peers first: they take longer to start (Python import), so all join within ~1 s.
        start_rclpy()
        if rclpy_first:
            time.sleep(rclpy_first)  # the rclpy peers already running when the Rust probes start
        start_rust()
    time.sleep(min(5.0, duration / 2))
    ports = udp_ports_by_pid()
    reports, kinds, pids = {}, {}, {}
    for i, kind, p in procs:
        try:
            out, err = p.communicate(timeout=duration + 60)
        except subprocess.TimeoutExpired:
            if log_dir and shutil.which("gdb"):  # a hung probe: keep its threads' stacks
                bt = subprocess.run(["gdb", "-batch", "-ex", "thread apply all bt", "-p", str(p.pid)],
                                    capture_output=True, text=True, timeout=60).stdout
                (Path(log_dir) / f"d{domain}_{kind}{i}.hung.txt").write_text(bt)
            p.kill()
            out, err = p.communicate()
            err += f"\n[discovery.py] killed: still running {duration + 60} s after start\n"
        kinds[i] = kind
        pids[i] = participant_id(ports.get(p.pid, ()), domain)
        if log_dir:
            (Path(log_dir) / f"d{domain}_{kind}{i}.log").write_text(err)
        try:
            reports[i] = json.loads(out.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            reports[i] = None
    missing = []
    for r in range(count):
        if reports[r] is None:
            missing.extend((r, w) for w in range(count) if w != r)
            continue
        missing.extend((r, w) for w in reports[r]["missing"])
    firsts = [v for r in reports.values() if r for v in r["first_s"].values()]
    return {
        "domain": domain, "rust": n_rust, "rclpy": n_rclpy, "pairs": count * (count - 1),
        "missing": len(missing), "failed_probes": [i for i, r in reports.items() if r is None],
        "missing_pairs": [{"reader": r, "writer": w, "reader_kind": kinds[r], "writer_kind": kinds[w],
                           "reader_pid": pids[r], "writer_pid": pids[w]} for r, w in missing],
        "participant_ids": {str(i): pids[i] for i in range(count)},
        "latest_first_s": max(firsts) if firsts else None,
        "guid_prefixes": {str(i): (reports[i] or {}).get("guid_prefix") for i in range(count)},
    }


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "peer":
        return peer_main(sys.argv[2:])
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rust", type=int, default=20, help="Rust probes per run")
    ap.add_argument("--rclpy", type=int, default=0, help="rclpy peers per run")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0, help="seconds each probe runs")
    ap.add_argument("--domain", type=int, default=None,
                    help="first ROS domain (one per run; default: claimed safe ones)")
    ap.add_argument("--stagger", type=float, default=0.0, help="seconds between Rust probe starts")
    ap.add_argument("--rclpy-first", type=float, default=0.0,
                    help="start the rclpy peers this many seconds before the Rust probes")
    ap.add_argument("--rust-first", type=float, default=0.0,
                    help="start the Rust probes this many seconds before the rclpy peers")
    ap.add_argument("--probe", default=RUST, help="the probe binary (e.g. one built before a change)")
    ap.add_argument("--log-dir", help="keep each probe's stderr here")
    ap.add_argument("--json", help="write the runs' figures here")
    a = ap.parse_args()
    if not Path(a.probe).exists():
        sys.exit(f"{a.probe} is missing: cargo build --release -p multibot-dds-bench")
    if a.log_dir:
        Path(a.log_dir).mkdir(parents=True, exist_ok=True)
    runs = []
    for k in range(a.runs):
        domain = domains.claim() if a.domain is None else a.domain + k
        if a.rust_first and a.rclpy_first:
            sys.exit("--rust-first and --rclpy-first exclude each other")
        r = run_once(domain, a.rust, a.rclpy, a.duration, a.log_dir, a.stagger, a.rclpy_first, a.probe,
                     a.rust_first)
        runs.append(r)
        desc = ", ".join(f"{m['reader_kind']}{m['reader']}(pid {m['reader_pid']})<-{m['writer_kind']}{m['writer']}"
                         f"(pid {m['writer_pid']})" for m in r["missing_pairs"][:12])
        more = "" if len(r["missing_pairs"]) <= 12 else f" ... (+{len(r['missing_pairs']) - 12})"
        print(f"run {k + 1} domain {r['domain']}: {r['missing']}/{r['pairs']} pairs missing, latest first "
              f"delivery {r['latest_first_s']} s; {desc}{more}", flush=True)
    total = sum(r["missing"] for r in runs)
    bad = sum(1 for r in runs if r["missing"])
    order = (f"Rust first by {a.rust_first} s" if a.rust_first else
             f"rclpy first by {a.rclpy_first} s" if a.rclpy_first else "started together")
    print(f"summary: {a.rust} Rust + {a.rclpy} rclpy participants ({order}), {a.runs} runs: {total} missing pairs of "
          f"{sum(r['pairs'] for r in runs)}; {bad}/{a.runs} runs with a missing pair")
    if a.json:
        Path(a.json).write_text(json.dumps(runs, indent=1))
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
