#!/usr/bin/env python3
"""`launch_scripts/bench.sh team`: the main scenario (explore) end to end over DDS, per world
and seed: a team of three, and one robot alone on the same world and seed as the baseline,
measured in the same run (its first 60 s: the target compares the two at 60 s).

Worlds (`--worlds`, comma-separated):
- `office`: the embedded office, the scenario's three corridor starts;
- `cave`: the embedded cave, three robots set down together (random free poses within 2 m
  of each other, 0.8 m apart at least: the issue's hardest case);
- `random`: the office with three robots at random free poses;
- `generated`: a map_server building the project has never seen, made for each seed
  (rooms of random sizes off a corridor, 0.9-1.1 m doors at random places, furniture),
  random starts.
Per run it prints the explored share at 30, 60, 90, 120 s, contacts by kind, recoveries,
yields, the longest stall while frontiers remained, the closest two robots came, the time to
95 %, the redundant coverage, and the single robot's share at 60 s with the team's ratio to
it; then totals per world against the targets. Every figure comes from the run's
metrics.json (kept in target/bench_team/)."""
import argparse
import json
import os
import random
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_launch import domains  # noqa: E402
TOOL = ROOT / "target" / "release" / "world_tool"
OFFICE_STARTS = [(1.5, 8.0, 0.0), (3.0, 8.0, 0.0), (4.5, 8.0, 0.0)]
TARGETS = {"office": 0.90, "cave": 0.85, "random": 0.85, "generated": 0.85}


def world_tool(*args):
    out = subprocess.run([str(TOOL), *map(str, args)], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def generated_world(seed, out_dir):
    """A building of rooms off an east-west corridor (map_server PGM + YAML), seeded."""
    rng = random.Random(seed)
    res, w_m, h_m = 0.05, 18.0, 14.0
    w, h = int(w_m / res), int(h_m / res)
    occ = np.zeros((h, w), dtype=bool)        # row 0 at the bottom

    def rect(x0, y0, x1, y1, v=True):
        i0, i1 = int(round(x0 / res)), int(round(x1 / res))
        j0, j1 = int(round(y0 / res)), int(round(y1 / res))
        occ[max(j0, 0):min(j1, h), max(i0, 0):min(i1, w)] = v

    wall = 0.1
    rect(0, 0, w_m, 0.15)
    rect(0, h_m - 0.15, w_m, h_m)
    rect(0, 0, 0.15, h_m)
    rect(w_m - 0.15, 0, w_m, h_m)
    cy0 = rng.uniform(5.5, 7.0)
    cy1 = cy0 + rng.uniform(1.6, 2.0)
    for y in (cy0, cy1):
        rect(0, y - wall / 2, w_m, y + wall / 2)
    for lo, hi, side in ((0.15, cy0 - wall / 2, "south"), (cy1 + wall / 2, h_m - 0.15, "north")):
        x = 0.15
        while x < w_m - 0.15 - 2.5:
            width = rng.uniform(3.0, 5.0)
            x1 = min(x + width, w_m - 0.15)
            if w_m - 0.15 - x1 < 2.5:
                x1 = w_m - 0.15
            if x1 < w_m - 0.15:
                rect(x1 - wall / 2, lo, x1 + wall / 2, hi)
            door = rng.uniform(0.9, 1.1)
            dx = rng.uniform(x + 0.4, x1 - 0.4 - door)
            wall_y = cy0 if side == "south" else cy1
            rect(dx, wall_y - wall, dx + door, wall_y + wall, False)
            # Furniture: one or two blocks away from the door.
            for _ in range(rng.randint(1, 2)):
                bw, bh = rng.uniform(0.5, 1.2), rng.uniform(0.5, 1.0)
                bx = rng.uniform(x + 0.5, max(x + 0.6, x1 - 0.5 - bw))
                by = rng.uniform(lo + 0.5, max(lo + 0.6, hi - 0.5 - bh))
                if side == "south" and by + bh > hi - 1.0:
                    by = hi - 1.0 - bh
                if side == "north" and by < lo + 1.0:
                    by = lo + 1.0
                rect(bx, by, bx + bw, by + bh)
            x = x1
    img = np.where(occ, 0, 254).astype(np.uint8)[::-1]
    base = out_dir / f"generated_{seed}"
    with open(base.with_suffix(".pgm"), "wb") as f:
        f.write(f"P5\n{w} {h}\n255\n".encode())
        f.write(img.tobytes())
    base.with_suffix(".yaml").write_text(
        f"image: {base.name}.pgm\nmode: trinary\nresolution: {res}\norigin: [0.0, 0.0, 0.0]\n"
        f"negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return base.with_suffix(".yaml")


def starts_for(world, seed, out_dir):
    """(world option, three start poses) for a world kind and seed."""
    if world == "office":
        return "office", OFFICE_STARTS
    if world == "cave":
        return "cave", world_tool("starts", "cave", 3, seed, 0.35, 2.0)
    if world == "random":
        return "office", world_tool("starts", "office", 3, seed)
    if world == "generated":
        yaml_path = generated_world(seed, out_dir)
        return str(yaml_path), world_tool("starts", yaml_path, 3, seed)
    raise SystemExit(f"bench.sh team: unknown world '{world}' (office, cave, random, generated)")


def share_at(m, t):
    hist = m["exploration"]["history"] if m.get("exploration") else []
    before = [h["share"] for h in hist if h["t"] <= t + 1e-6]
    return before[-1] if before else 0.0


def time_to(m, share):
    """First time (s) the run's explored share reached `share`, None if it never did."""
    hist = m["exploration"]["history"] if m.get("exploration") else []
    return next((h["t"] for h in hist if h["share"] >= share - 1e-9), None)


def run_one(world_opt, poses, seed, n, a, out_dir, label, duration=None):
    robots = [{"name": f"robot{i + 1}", "x": p[0], "y": p[1], "yaw": p[2], "drive": "dynamic",
               "high_level": i == 0} for i, p in enumerate(poses[:n])]
    params = out_dir / f"{label}.yaml"
    doc = {"launch": {"world": world_opt, "seed": seed, "robots": robots}}
    for key, section in json.loads(a.node_params or "{}").items():   # node sections to try settings
        doc[key] = section
    params.write_text(json.dumps(doc))
    run_dir = out_dir / label
    domain = domains.claim()
    cmd = [sys.executable, str(ROOT / "launch_scripts" / "launch.py"), "explore", "--params", str(params),
           "--duration", str(duration or a.duration), "--rtf", str(a.rtf), "--run-dir", str(run_dir), "--no-record",
           "--domain", str(domain)]
    t0 = time.monotonic()
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    domains.release(domain)
    metrics = run_dir / "metrics.json"
    if r.returncode not in (0,) or not metrics.exists():
        print(f"  {label}: FAILED (exit {r.returncode}); see {run_dir}")
        return None
    m = json.loads(metrics.read_text())
    m["_wall"] = time.monotonic() - t0
    return m


def main():
    ap = argparse.ArgumentParser(prog="bench.sh team", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--worlds", default="office,cave,random,generated")
    ap.add_argument("--seeds", type=int, default=5, help="seeds per world (1..N; default 5)")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("--rtf", type=float, default=2.0, help="real-time factor (default 2, the scenario's)")
    ap.add_argument("--no-single", action="store_true", help="skip the single-robot baseline runs")
    ap.add_argument("--node-params", metavar="JSON", help="params-file node sections for every run, e.g. "
                    "'{\"/**/explorer\": {\"ros__parameters\": {\"switch_margin\": 0.0}}}'")
    a = ap.parse_args()
    if not TOOL.exists():
        sys.exit("bench.sh team: target/release/world_tool is missing (run launch_scripts/setup.sh)")
    out_dir = ROOT / "target" / "bench_team" / f"{datetime.now():%Y%m%d-%H%M%S}"
    out_dir.mkdir(parents=True, exist_ok=True)
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"team benchmark: {a.duration:g} s simulated at rtf {a.rtf:g}, seeds {a.first_seed}..{a.first_seed + a.seeds - 1}, "
          f"CPU {cpu} ({os.cpu_count()} cores); runs in {out_dir}")
    results = {}
    for world in a.worlds.split(","):
        rows = []
        print(f"\n{world}:")
        print("  seed  explored 30/60/90/120 s      contacts w/r  recov  yields  stall  sep m   t95   redund  single60  x1@60  speedup")
        for seed in range(a.first_seed, a.first_seed + a.seeds):
            world_opt, poses = starts_for(world, seed, out_dir)
            team = run_one(world_opt, poses, seed, 3, a, out_dir, f"{world}-{seed}-team")
            single = None if a.no_single else run_one(world_opt, poses, seed, 1, a, out_dir, f"{world}-{seed}-single",
                                                      duration=min(a.duration, 62.0))
            if team is None:
                rows.append(None)
                continue
            nv = team.get("navigation") or {}
            per = nv.get("robots", {})
            sh = [share_at(team, t) for t in (30, 60, 90, a.duration)]
            final = team["exploration"]["explored_share"] if team.get("exploration") else 0.0
            sh[-1] = final
            s60 = share_at(single, 60) if single else None
            ratio = (sh[1] / s60) if s60 else None
            # The same area in less time: what one robot had at 60 s, how much sooner the team
            # had it (a ratio of shares cannot reach 2 once one robot passes half the building).
            t_team = time_to(team, s60) if s60 else None
            speedup = (60.0 / t_team) if t_team else None
            row = {"seed": seed, "shares": sh, "contacts_wall": nv.get("contacts_wall", 0),
                   "contacts_robot": nv.get("contacts_robot", 0),
                   "recoveries": sum((p.get("recoveries") or 0) for p in per.values()),
                   "yields": sum((p.get("yields") or 0) for p in per.values()),
                   "longest_stall_s": nv.get("longest_stall_s", 0.0), "min_separation_m": nv.get("min_separation_m"),
                   "time_to_95_s": nv.get("time_to_95_s"), "redundant_coverage": nv.get("redundant_coverage"),
                   "single_60": s60, "ratio_60": ratio,
                   "team_time_to_single_60_s": t_team, "speedup_60": speedup, "run": str(out_dir / f"{world}-{seed}-team")}
            rows.append(row)
            f = lambda v, fmt: "   -  " if v is None else fmt.format(v)  # noqa: E731
            print(f"  {seed:4d}  " + " ".join(f"{100 * s:5.1f}" for s in sh) +
                  f"   {row['contacts_wall']:4d} {row['contacts_robot']:3d}  {row['recoveries']:5d}  {row['yields']:6d}"
                  f"  {row['longest_stall_s']:5.0f}  {f(row['min_separation_m'], '{:5.2f}')}  "
                  f"{f(row['time_to_95_s'], '{:5.0f}')}  {f(row['redundant_coverage'], '{:5.2f}')}   "
                  f"{f(s60 and 100 * s60, '{:6.1f}')}   {f(ratio, '{:4.2f}')}   {f(speedup, '{:4.2f}')}", flush=True)
        ok = [r for r in rows if r]
        results[world] = rows
        if not ok:
            continue
        finals = [r["shares"][-1] for r in ok]
        ratios = [r["ratio_60"] for r in ok if r["ratio_60"] is not None]
        speedups = [r["speedup_60"] for r in ok if r.get("speedup_60") is not None]
        contacts = sum(r["contacts_wall"] + r["contacts_robot"] for r in ok)
        stall = max(r["longest_stall_s"] for r in ok)
        target = TARGETS.get(world, 0.85)
        print(f"  total: explored at {a.duration:g} s min {100 * min(finals):.1f} % median {100 * float(np.median(finals)):.1f} % "
              f"(target >= {100 * target:.0f} % every seed: {'met' if min(finals) >= target else 'NOT met'}); "
              f"contacts {contacts} (target 0: {'met' if contacts == 0 else 'NOT met'}); longest stall {stall:.0f} s "
              f"(target <= 15 s: {'met' if stall <= 15 else 'NOT met'})" +
              (f"; team / single at 60 s min {min(ratios):.2f} (target >= 2: {'met' if min(ratios) >= 2 else 'NOT met'})"
               if ratios else "") +
              (f"; the single robot's 60 s area {min(speedups):.2f}x sooner at least" if speedups else "") +
              f"; {len(rows) - len(ok)} failed runs")
    (out_dir / "results.json").write_text(json.dumps(results, indent=2))
    print(f"\nresults: {out_dir / 'results.json'}")


if __name__ == "__main__":
    main()
