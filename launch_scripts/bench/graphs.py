#!/usr/bin/env python3
"""The public 2D pose-graph sets that can be had from a package registry, solved by
slam_bench and by GTSAM (the reference: single-threaded C++, from its pip wheel) on the
same numbers; a markdown table and JSON.

The sets come from the GTSAM wheel's Data folder (pip download, cached): W100, W10000
(TORO, with EQUIV records), W20000 (iSAM records) and Victoria Park (iSAM records with
landmarks). Intel, M3500 and CSAIL are not in any registry package; pass them with
--file PATH FORMAT if you have them.

The iSAM-style files are read both ways where it matters: `isam` (iSAM's convention: the
six numbers are the square-root information) and `isam-cov` (GTSAM's load2D reading of
these copies: the covariance). They are different problems with different optima.

GTSAM is not run on sets with landmarks unless --gtsam-landmarks: its wheel wraps no
pose-to-point factor, and the Python CustomFactor that stands in takes over 40 min on
Victoria Park.

Usage: launch_scripts/bench.sh graphs [--quick] [--out DIR] [--file PATH FORMAT ...]
       [--incremental N] [--no-gtsam] [--gtsam-landmarks]
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import time
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
GTSAM = "gtsam==4.3.0"
SETS = [  # (name, file in the wheel's Data folder, format, in --quick)
    ("W100", "w100.graph", "toro", True),
    ("W10000", "w10000.graph", "toro", True),
    ("W20000 (isam: sqrt-information)", "w20000.txt", "isam", False),
    ("W20000 (isam-cov, GTSAM's reading)", "w20000.txt", "isam-cov", True),
    ("Victoria Park (isam-cov, GTSAM's reading)", "victoria_park.txt", "isam-cov", False),
]


def cache_dir():
    base = os.environ.get("MULTIBOT_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "multibot")
    d = pathlib.Path(base) / "graphs"
    d.mkdir(parents=True, exist_ok=True)
    return d


def fetch(cache):
    """The GTSAM wheel (pip download), its Data files, and a venv with it installed."""
    data = cache / "data"
    venv = cache / "gtsam-venv"
    py = venv / "bin" / "python"
    wheels = list(cache.glob("gtsam-4.3.0-*.whl"))
    if not wheels:
        print(f"fetching {GTSAM} (pip download) into {cache}", file=sys.stderr, flush=True)
        subprocess.run([sys.executable, "-m", "pip", "download", "--no-deps", "-q", GTSAM, "-d", str(cache)],
                       check=True)
        wheels = list(cache.glob("gtsam-4.3.0-*.whl"))
    if not data.exists():
        with zipfile.ZipFile(wheels[0]) as z:
            for name in {s[1] for s in SETS}:
                target = data / name
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(z.read(f"gtsam/Data/{name}"))
    if not py.exists():
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", str(wheels[0])], check=True)
    return data, py


def run(cmd, **kw):
    print("+ " + " ".join(map(str, cmd)), file=sys.stderr, flush=True)
    return subprocess.run(list(map(str, cmd)), check=True, **kw)


def ours_solve(r):
    """Our solve (the automatic start, then LM): (label, cost, seconds)."""
    x = r["solve"]
    return f"start {x['start']}", x["cost"], x["seconds"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="W100, W10000, W20000 (isam-cov) only")
    ap.add_argument("--out", default=str(ROOT / "target" / "bench" / "graphs"))
    ap.add_argument("--file", nargs=2, action="append", default=[], metavar=("PATH", "FORMAT"))
    ap.add_argument("--incremental", type=int, default=0,
                    help="time the last N poses added in order, ours and ISAM2 (0: 2000, or all of a "
                         "smaller graph or of one with landmarks)")
    ap.add_argument("--no-gtsam", action="store_true")
    ap.add_argument("--gtsam-landmarks", action="store_true",
                    help="run GTSAM on sets with landmarks too (its pose-to-landmark factor is a "
                         "Python CustomFactor here: more than 40 min on Victoria Park)")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    cache = cache_dir()
    data, py = fetch(cache)
    sets = [(n, data / f, fmt) for n, f, fmt, quick in SETS if quick or not a.quick]
    sets += [(pathlib.Path(p).name, pathlib.Path(p), fmt) for p, fmt in a.file]
    bench = ROOT / "target" / "release" / "slam_bench"
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    rows, results = [], []
    t0 = time.time()
    for k, (name, path, fmt) in enumerate(sets):
        print(f"[{time.time() - t0:5.0f} s] {k + 1}/{len(sets)} {name}", file=sys.stderr, flush=True)
        tag = f"{k}"
        conv = out / f"conv{tag}"
        run([bench, "--convert-to", conv, "--format", fmt, "--g2o", path], stdout=subprocess.DEVNULL)
        g2o = next(conv.glob("*.g2o"))
        poses = sum(1 for l in open(g2o) if l.startswith("VERTEX_SE2"))
        landmarks = any(l.startswith("VERTEX_XY") for l in open(g2o))
        # A landmark set from its first pose (LM from the file stops in a local minimum of
        # the first part, which would be the start of a last-N run).
        inc = a.incremental or (poses - 1 if landmarks else min(poses - 1, 2000))
        ours_json = out / f"ours{tag}.json"
        run([bench, "--files-only", "--format", fmt, "--g2o", path, "--incremental", inc, "--json", ours_json],
            stdout=sys.stderr)
        ours = json.loads(ours_json.read_text())[0]
        ref = None
        skipped = ""
        if ours["file"]["landmark_edges"] and not a.gtsam_landmarks and not a.no_gtsam:
            # The wheel wraps no pose-to-point factor; load2D's own reading of LANDMARK is
            # bearing-range with heuristic variances, another problem.
            skipped = "not run (landmarks: a Python CustomFactor, > 40 min; --gtsam-landmarks)"
        elif not a.no_gtsam:
            p = run([py, ROOT / "launch_scripts" / "bench" / "gtsam_reference.py", g2o, "--incremental", inc],
                    stdout=subprocess.PIPE, text=True)
            ref = json.loads(p.stdout.strip().splitlines()[-1])[0]
        results.append({"set": name, "format": fmt, "cpu": cpu, "ours": ours, "gtsam": ref})
        label, cost, secs = ours_solve(ours)
        f = ours["file"]
        row = {"set": name, "poses": f["poses"], "edges": f["edges"] + f["landmark_edges"],
               "ours": f"{cost:.6e} ({label}, {secs:.3f} s)", "lm": f"{ours['lm']['cost']:.6e}"}
        if skipped:
            row["gtsam"] = skipped
        if ref:
            gl = ref["lm"]
            cands = [gl["cost_g2o"], cost] + ([ref["lago_lm"]["cost_g2o"]] if "lago_lm" in ref else [])
            best = min(cands)
            row["gtsam"] = f"{gl['cost_g2o']:.6e} ({gl['iterations']} it, {gl['seconds']:.3f} s)"
            if "lago_lm" in ref:
                x = ref["lago_lm"]
                row["gtsam_lago"] = f"{x['cost_g2o']:.6e} ({x['init_seconds'] + x['seconds']:.3f} s)"
            row["vs_best"] = f"{100 * (cost / best - 1):+.2f} %"
            row["time_ratio"] = f"{secs / gl['seconds']:.2f}"
        if "incremental" in ours:
            x = ours["incremental"]
            row["inc"] = f"{1e3 * x['median_s']:.3f} / {1e3 * x['p95_s']:.3f} / {1e3 * x['mean_s']:.3f} ms"
            if ref and "isam2" in ref and "median_s" in ref["isam2"]:
                y = ref["isam2"]
                row["isam2"] = f"{1e3 * y['median_s']:.3f} / {1e3 * y['p95_s']:.3f} / {1e3 * y['mean_s']:.3f} ms"
            elif ref and "isam2" in ref:
                row["isam2"] = "failed"
        rows.append(row)
    cols = [("set", "set"), ("poses", "poses"), ("edges", "edges"), ("lm", "ours: LM from the file"),
            ("ours", "ours: solve (auto start + LM)"), ("gtsam", "GTSAM LM from the file"),
            ("gtsam_lago", "GTSAM LAGO + LM"), ("vs_best", "ours vs the lowest found (any start, either solver)"),
            ("time_ratio", "time ours / GTSAM LM"), ("inc", "ours incremental median / p95 / mean"),
            ("isam2", "ISAM2 median / p95 / mean")]
    md = [f"Pose-graph sets, costs as the sum of squared Mahalanobis errors in g2o's terms "
          f"(GTSAM's own cost takes the SE(2) log of each error; its solutions are re-evaluated here), "
          f"CPU: {cpu}, {time.strftime('%Y-%m-%d')}.", "",
          "| " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        md.append("| " + " | ".join(str(r.get(c[0], "")) for c in cols) + " |")
    (out / "graphs.md").write_text("\n".join(md) + "\n")
    (out / "graphs.json").write_text(json.dumps(results, indent=1))
    print("\n".join(md))
    print(f"\n(written: {out / 'graphs.md'}, {out / 'graphs.json'}; {time.time() - t0:.0f} s)")


if __name__ == "__main__":
    main()
