#!/usr/bin/env python3
"""GTSAM (the pip wheel: single-threaded C++, no TBB) on the same pose-graph problems as
`slam_bench`: the reference for issue 22's targets (final cost, batch time, incremental
update time per pose).

Input: g2o files as `slam_bench --convert-to DIR` writes them (VERTEX_SE2, EDGE_SE2 with the
information's upper triangle, VERTEX_XY, EDGE_SE2_XY, FIX), so both solvers read the same
numbers. Each FIX is a NonlinearEquality (a hard constraint, as our fixed nodes); a landmark
edge is the point in the pose's frame (`pose.transformTo(point)`, a CustomFactor with
analytic Jacobians), as ours.

Per file, one JSON object on stdout's last line (and a readable line before it):
- LM from the file's poses (GTSAM's defaults: 100 iterations, relative and absolute
  tolerance 1e-5), and Powell's dogleg, and LM from GTSAM's LAGO start (pose graphs only):
  iterations, seconds, final cost as the sum of squared Mahalanobis errors (2 x GTSAM's
  `error`);
- ISAM2 (defaults: relinearise threshold 0.1, skip 10) fed the poses in order, each with the
  edges into it: per-pose update seconds (median, p95, max) and the final cost.
"""
import argparse
import json
import math
import statistics
import sys
import time

import gtsam
from importlib.metadata import version
import numpy as np


def read_g2o(path):
    poses, points, edges, marks, fixed = {}, {}, [], [], set()
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "VERTEX_SE2":
                poses[int(t[1])] = tuple(map(float, t[2:5]))
            elif t[0] == "VERTEX_XY":
                points[int(t[1])] = tuple(map(float, t[2:4]))
            elif t[0] == "EDGE_SE2":
                a, b = int(t[1]), int(t[2])
                v = list(map(float, t[3:]))
                i = np.array([[v[3], v[4], v[5]], [v[4], v[6], v[7]], [v[5], v[7], v[8]]])
                edges.append((a, b, v[0:3], i))
            elif t[0] == "EDGE_SE2_XY":
                a, b = int(t[1]), int(t[2])
                v = list(map(float, t[3:]))
                i = np.array([[v[2], v[3]], [v[3], v[4]]])
                marks.append((a, b, v[0:2], i))
            elif t[0] == "FIX":
                fixed.update(int(x) for x in t[1:])
            else:
                raise SystemExit(f"{path}: unexpected record {t[0]}")
    return poses, points, edges, marks, fixed


def landmark_factor(pose_key, point_key, z, info):
    z = np.array(z)

    def err(this, values, jac):
        p = values.atPose2(this.keys()[0])
        q = values.atPoint2(this.keys()[1])
        c, s = math.cos(p.theta()), math.sin(p.theta())
        d = np.array([q[0] - p.x(), q[1] - p.y()])
        local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
        if jac is not None:
            # Right perturbation of the pose (GTSAM's Pose2 retract): d local / d (v, w).
            jac[0] = np.array([[-1.0, 0.0, local[1]], [0.0, -1.0, -local[0]]])
            jac[1] = np.array([[c, s], [-s, c]])
        return local - z

    model = gtsam.noiseModel.Gaussian.Information(info)
    return gtsam.CustomFactor(model, [pose_key, point_key], err)


def pkey(k):
    """Poses keep their ids as keys (LAGO's odometric path wants consecutive keys)."""
    return k


def lkey(k):
    """The landmarks' ids follow the poses' in slam_bench's g2o."""
    return k


def build(poses, points, edges, marks, fixed, upto=None):
    g = gtsam.NonlinearFactorGraph()
    for k in sorted(fixed):
        x, y, th = poses[k]
        g.add(gtsam.NonlinearEqualityPose2(pkey(k), gtsam.Pose2(x, y, th)))
    for a, b, z, i in edges:
        g.add(gtsam.BetweenFactorPose2(pkey(a), pkey(b), gtsam.Pose2(*z),
                                       gtsam.noiseModel.Gaussian.Information(i)))
    for a, b, z, i in marks:
        g.add(landmark_factor(pkey(a), lkey(b), z, i))
    v = gtsam.Values()
    for k, (x, y, th) in poses.items():
        v.insert(pkey(k), gtsam.Pose2(x, y, th))
    for k, (x, y) in points.items():
        v.insert(lkey(k), np.array([x, y]))
    return g, v


def g2o_cost(values, edges, marks):
    """The sum of squared Mahalanobis errors in g2o's (and slam_bench's) terms: an edge's
    error is (x, y, theta) of z^-1 a^-1 b, where GTSAM's BetweenFactor takes the SE(2)
    logarithm of it (the same at the optimum to first order, not far from it)."""
    total = 0.0
    for a, b, z, i in edges:
        pa, pb = values.atPose2(pkey(a)), values.atPose2(pkey(b))
        ca, sa = math.cos(pa.theta()), math.sin(pa.theta())
        dx, dy = pb.x() - pa.x(), pb.y() - pa.y()
        lx, ly = ca * dx + sa * dy - z[0], -sa * dx + ca * dy - z[1]
        cz, sz = math.cos(z[2]), math.sin(z[2])
        e = np.array([cz * lx + sz * ly, -sz * lx + cz * ly,
                      math.remainder(pb.theta() - pa.theta() - z[2], 2 * math.pi)])
        total += e @ i @ e
    for a, b, z, i in marks:
        p, q = values.atPose2(pkey(a)), values.atPoint2(lkey(b))
        c, s = math.cos(p.theta()), math.sin(p.theta())
        dx, dy = q[0] - p.x(), q[1] - p.y()
        e = np.array([c * dx + s * dy - z[0], -s * dx + c * dy - z[1]])
        total += e @ i @ e
    return total


def run_batch(g, v, kind):
    if kind == "lm":
        p = gtsam.LevenbergMarquardtParams()
        opt = gtsam.LevenbergMarquardtOptimizer(g, v, p)
    else:
        p = gtsam.DoglegParams()
        opt = gtsam.DoglegOptimizer(g, v, p)
    t = time.perf_counter()
    r = opt.optimize()
    took = time.perf_counter() - t
    return {"iterations": opt.iterations(), "seconds": took, "cost": 2.0 * g.error(r),
            "stop": "converged" if opt.iterations() < p.getMaxIterations() else "iteration limit"}, r


def run_isam2(poses, edges, fixed, count, factorization="CHOLESKY"):
    """The last `count` poses added in order to an ISAM2 that holds the rest (added as one
    batch update first, untimed)."""
    n = len(poses)
    start = max(1, n - count)
    into = {}
    for e in edges:
        into.setdefault(max(e[0], e[1]), []).append(e)
    params = gtsam.ISAM2Params()
    params.setFactorization(factorization)
    isam = gtsam.ISAM2(params)
    est = {}

    def factors_and_guess(k):
        g = gtsam.NonlinearFactorGraph()
        v = gtsam.Values()
        if k in fixed or k == 0:
            x, y, th = poses[k]
            g.add(gtsam.NonlinearEqualityPose2(pkey(k), gtsam.Pose2(x, y, th)))
            est[k] = gtsam.Pose2(x, y, th)
        guess = None
        for a, b, z, i in into.get(k, []):
            g.add(gtsam.BetweenFactorPose2(pkey(a), pkey(b), gtsam.Pose2(*z),
                                           gtsam.noiseModel.Gaussian.Information(i)))
            if guess is None and b == k and a == k - 1:
                guess = est[a].compose(gtsam.Pose2(*z))
        if k not in est:
            est[k] = guess if guess is not None else est[k - 1]
        v.insert(pkey(k), est[k])
        return g, v

    g0, v0 = gtsam.NonlinearFactorGraph(), gtsam.Values()
    for k in range(start):
        g, v = factors_and_guess(k)
        g0.push_back(g)
        v0.insert(v)
    isam.update(g0, v0)
    r = isam.calculateEstimate()
    for k in range(start):
        est[k] = r.atPose2(pkey(k))
    times = []
    for k in range(start, n):
        g, v = factors_and_guess(k)
        t = time.perf_counter()
        isam.update(g, v)
        est[k] = isam.calculateEstimatePose2(pkey(k))
        times.append(time.perf_counter() - t)
    full = isam.getFactorsUnsafe()
    cost = 2.0 * full.error(isam.calculateEstimate())
    times.sort()
    q = lambda f: times[round((len(times) - 1) * f)]
    return {"poses": len(times), "median_s": q(0.5), "p95_s": q(0.95), "max_s": q(1.0),
            "mean_s": statistics.fmean(times), "cost": cost}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+")
    ap.add_argument("--incremental", type=int, default=500,
                    help="poses added last, in order, to ISAM2 (0: skip)")
    ap.add_argument("--no-lago", action="store_true")
    a = ap.parse_args()
    out = []
    for path in a.files:
        poses, points, edges, marks, fixed = read_g2o(path)
        if sorted(poses) != list(range(len(poses))):
            raise SystemExit(f"{path}: pose ids are not 0..n-1 (write it with slam_bench --convert-to)")
        res = {"file": path, "gtsam": version("gtsam"), "poses": len(poses), "edges": len(edges),
               "landmarks": len(points), "landmark_edges": len(marks)}
        g, v = build(poses, points, edges, marks, fixed)
        res["initial_cost"] = 2.0 * g.error(v)
        res["initial_cost_g2o"] = g2o_cost(v, edges, marks)
        res["lm"], r = run_batch(g, v, "lm")
        res["lm"]["cost_g2o"] = g2o_cost(r, edges, marks)
        res["dogleg"], r = run_batch(g, v, "dogleg")
        res["dogleg"]["cost_g2o"] = g2o_cost(r, edges, marks)
        if not marks and not a.no_lago:
            # LAGO wants a pose graph with a prior; ours has the fixed first pose.
            lg = gtsam.NonlinearFactorGraph()
            x, y, th = poses[min(fixed) if fixed else 0]
            lg.add(gtsam.PriorFactorPose2(pkey(min(fixed) if fixed else 0), gtsam.Pose2(x, y, th),
                                          gtsam.noiseModel.Isotropic.Sigma(3, 1e-6)))
            for f in range(g.size()):
                fac = g.at(f)
                if isinstance(fac, gtsam.BetweenFactorPose2):
                    lg.add(fac)
            t = time.perf_counter()
            init = gtsam.lago.initialize(lg)
            took = time.perf_counter() - t
            for k in fixed:  # LAGO moves the anchor by rounding; the equality wants it exact
                init.update(pkey(k), gtsam.Pose2(*poses[k]))
            r, est = run_batch(g, init, "lm")
            r["cost_g2o"] = g2o_cost(est, edges, marks)
            r["init_seconds"] = took
            r["init_cost"] = 2.0 * g.error(init)
            res["lago_lm"] = r
        if a.incremental and not marks:
            try:
                res["isam2"] = run_isam2(poses, edges, fixed, a.incremental)
            except RuntimeError as e:  # e.g. an indeterminate system from a poor start
                try:  # QR is slower and survives worse conditioning
                    res["isam2"] = run_isam2(poses, edges, fixed, a.incremental, "QR")
                    res["isam2"]["factorization"] = "QR (Cholesky failed)"
                except RuntimeError as e2:
                    res["isam2"] = {"failed": str(e).strip().splitlines()[0] + "; QR: "
                                    + str(e2).strip().splitlines()[0]}
        line = f"{path}: {res['poses']} poses, {res['edges']} edges, {res['landmarks']} landmarks; " \
               f"cost {res['initial_cost']:.6e}; LM {res['lm']['cost']:.6e} (g2o terms {res['lm']['cost_g2o']:.6e}) " \
               f"({res['lm']['iterations']} it, {res['lm']['seconds']:.3f} s); " \
               f"dogleg {res['dogleg']['cost']:.6e} ({res['dogleg']['iterations']} it, {res['dogleg']['seconds']:.3f} s)"
        if "lago_lm" in res:
            r = res["lago_lm"]
            line += f"; LAGO+LM {r['cost']:.6e} (g2o terms {r['cost_g2o']:.6e}) ({r['init_seconds']:.3f} s + {r['iterations']} it, {r['seconds']:.3f} s)"
        if "failed" in res.get("isam2", {}):
            line += f"; ISAM2 failed: {res['isam2']['failed']}"
        elif "isam2" in res:
            r = res["isam2"]
            line += f"; ISAM2 last {r['poses']}: {1e3 * r['median_s']:.3f} ms median, " \
                    f"{1e3 * r['p95_s']:.3f} p95, {1e3 * r['max_s']:.3f} max, cost {r['cost']:.6e}"
        print(line, file=sys.stderr, flush=True)
        out.append(res)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
