"""The run's report: final maps (PGM + YAML, map_server format), metrics.json, PNG plots and
the printed summary.

Definitions (all against the simulator's ground truth):
- explored share: ground-truth free cells of /sim/world that a robot's SLAM map knows
  (free or occupied, any robot for the team figure), over all ground-truth free cells;
- map accuracy (per SLAM map, over the ground-truth cells the map classifies: free < 25,
  occupied > 65): free = correct free / classified ground-truth free, occupied likewise,
  balanced = their mean (BAC, the exploration paper's measure);
- pose errors: each estimate's position against ground truth interpolated at its stamp
  (m): count, mean, RMS, max, final; `odom` is dead reckoning (the odometry placed at the
  known start pose), the baseline;
- navigation (per robot): contacts (onsets on /sim/collisions, by walls and robots),
  recoveries, yields and safety stops (its nav/status), distance driven (ground truth),
  stalls: intervals of at least STALL_MIN_S in which the robot's true position stayed
  within STALL_RADIUS_M while its explorer still had frontiers (state exploring), the
  longest and their total; team: the smallest gap between two robots' footprints (ground
  truth at 10 Hz), the time to 95 % of the free space, and the redundant coverage (of the
  ground-truth free cells known to the team, the share that two or more robots' maps know)."""
import bisect
import json
import math
from pathlib import Path

import numpy as np

from .files import save_figure, write_atomic

ROBOT_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive"]


# --- grids ---------------------------------------------------------------------------------
def grid(msg):
    """(values[h, w] int8 with row 0 at the bottom, resolution, origin x, origin y)."""
    info = msg.info
    v = np.frombuffer(bytes(np.asarray(msg.data, dtype=np.int8)), dtype=np.int8).reshape(info.height, info.width)
    return v, info.resolution, info.origin.position.x, info.origin.position.y


def lookup(g, xs, ys):
    """Values of grid `g` at points (xs, ys); -1 outside it."""
    v, r, ox, oy = g
    i = np.floor((xs - ox) / r).astype(np.int64)
    j = np.floor((ys - oy) / r).astype(np.int64)
    inside = (i >= 0) & (i < v.shape[1]) & (j >= 0) & (j < v.shape[0])
    out = np.full(xs.shape, -1, dtype=np.int16)
    out[inside] = v[j[inside], i[inside]]
    return out


def centres(g, mask):
    v, r, ox, oy = g
    j, i = np.nonzero(mask)
    return ox + (i + 0.5) * r, oy + (j + 0.5) * r


def write_map(msg, stem):
    """`stem`.pgm + `stem`.yaml in map_server's trinary format."""
    v, r, ox, oy = grid(msg)
    img = np.full(v.shape, 205, dtype=np.uint8)
    img[(v >= 0) & (v <= 25)] = 254
    img[v >= 65] = 0
    img = img[::-1]   # PGM rows go top down
    stem = Path(stem)
    write_atomic(stem.with_suffix(".pgm"),
                 f"P5\n# multibot_launch\n{img.shape[1]} {img.shape[0]}\n255\n".encode() + img.tobytes())
    write_atomic(stem.with_suffix(".yaml"),
        f"image: {stem.name}.pgm\nmode: trinary\nresolution: {r}\norigin: [{ox}, {oy}, 0.0]\n"
        f"negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")


def explored_shares(world_msg, maps, cache=None):
    """(team share, {robot: share}) of the ground-truth free cells the SLAM maps know.
    `cache` (a dict the caller keeps) spares the work for the world and for maps that are
    the same message objects as at the last call (the launcher samples every second, and a
    SLAM map changes every few)."""
    if world_msg is None or not maps:
        return None, {}
    cache = {} if cache is None else cache
    if cache.get("world") is not world_msg:
        w = grid(world_msg)
        cache.clear()
        cache["world"], cache["free"] = world_msg, centres(w, w[0] == 0)
    xs, ys = cache["free"]
    if xs.size == 0:
        return None, {}
    team = np.zeros(xs.shape, dtype=bool)
    per = {}
    for r, m in sorted(maps.items()):
        hit = cache.get(("map", r))
        if hit is None or hit[0] is not m:
            hit = cache[("map", r)] = (m, lookup(grid(m), xs, ys) >= 0)
        known = hit[1]
        per[r] = float(known.mean())
        team |= known
    return float(team.mean()), per


def map_accuracy(map_msg, world_msg):
    """Free / occupied / balanced accuracy of a SLAM map over the cells it classifies."""
    g, w = grid(map_msg), grid(world_msg)
    classified = (g[0] >= 0) & ((g[0] < 25) | (g[0] > 65))
    xs, ys = centres(g, classified)
    est_free = g[0][classified] < 25
    truth = lookup(w, xs, ys)
    out = {}
    for name, sel, correct in (("free", truth == 0, est_free), ("occupied", truth > 50, ~est_free)):
        n = int(sel.sum())
        out[name] = int(correct[sel].sum()) / n if n else None
        out[f"{name}_cells"] = n
    out["balanced"] = 0.5 * (out["free"] + out["occupied"]) \
        if out["free"] is not None and out["occupied"] is not None else None
    return out


# --- navigation ------------------------------------------------------------------------------
STALL_RADIUS_M = 0.25
STALL_MIN_S = 5.0
ROBOT_RADIUS_M = 0.18      # the simulator's robots (nav/status says it per robot)
EXPLORING = 1              # multibot_msgs/ExplorationStatus.STATE_EXPLORING


def stalls(gt, states):
    """(longest, total) s of stalls in ground truth `gt` (t, x, y, yaw rows) while `states`
    [(t, state)] says exploring (no explorer: always)."""
    if len(gt) < 2:
        return 0.0, 0.0
    t, x, y = gt[:, 0], gt[:, 1], gt[:, 2]
    keep = np.searchsorted(t, np.arange(t[0], t[-1], 0.5))   # 2 Hz is plenty
    t, x, y = t[keep], x[keep], y[keep]

    starts = [s for s, _ in states]

    def exploring(at):
        if not states:
            return True
        k = max(bisect.bisect_right(starts, at) - 1, 0)
        return states[k][1] == EXPLORING

    longest = total = 0.0
    i = 0
    n = len(t)
    while i < n:
        j = i
        while j + 1 < n and math.hypot(x[j + 1] - x[i], y[j + 1] - y[i]) <= STALL_RADIUS_M:
            j += 1
        span = t[j] - t[i]
        if span >= STALL_MIN_S and exploring(t[i]) and exploring(t[j]):
            longest = max(longest, span)
            total += span
            i = j + 1
        else:
            i += 1
    return float(longest), float(total)


def min_separation(data):
    """Smallest gap (m) between two robots' footprints, ground truth at 10 Hz; None with
    fewer than two robots."""
    names = sorted(data.robots)
    tracks = {r: truth_arrays(data, r) for r in names}
    tracks = {r: a for r, a in tracks.items() if len(a) > 1}
    if len(tracks) < 2:
        return None
    t0 = max(a[0, 0] for a in tracks.values())
    t1 = min(a[-1, 0] for a in tracks.values())
    if t1 <= t0:
        return None
    ts = np.arange(t0, t1, 0.1)
    pos = {r: (np.interp(ts, a[:, 0], a[:, 1]), np.interp(ts, a[:, 0], a[:, 2])) for r, a in tracks.items()}
    radius = {r: float(data.nav[r].radius) if r in data.nav else ROBOT_RADIUS_M for r in tracks}
    best = math.inf
    keys = list(tracks)
    for i, a in enumerate(keys):
        for b in keys[i + 1:]:
            d = np.hypot(pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]) - radius[a] - radius[b]
            best = min(best, float(d.min()))
    return best


def redundant_coverage(world_msg, maps):
    """Of the ground-truth free cells the team knows, the share known to two or more maps."""
    if world_msg is None or len(maps) < 2:
        return None
    w = grid(world_msg)
    xs, ys = centres(w, w[0] == 0)
    counts = np.zeros(xs.shape, dtype=np.int32)
    for m in maps.values():
        counts += lookup(grid(m), xs, ys) >= 0
    known = counts >= 1
    return float((counts >= 2).sum() / known.sum()) if known.any() else None


def contact_events(data):
    """Each contact's onset: when, who, with what, and where the robot was (ground truth
    at that time), so that a contact in a run can be found in its recording and logs."""
    out = []
    for t, who, kind, other in data.collisions:
        e = {"t": float(t), "robot": who, "with": "wall" if kind == 0 else (other or "robot")}
        gt = truth_arrays(data, who) if who in data.robots else np.zeros((0, 4))
        if len(gt):
            e["x"] = float(np.interp(t, gt[:, 0], gt[:, 1]))
            e["y"] = float(np.interp(t, gt[:, 0], gt[:, 2]))
        out.append(e)
    return out


def navigation(data):
    """Per-robot and team navigation figures (see the module docs); None when no robot
    moved under a navigation layer and no contact happened."""
    if not data.nav and not data.collisions:
        return None
    per = {}
    for r in sorted(data.robots):
        gt = truth_arrays(data, r)
        walls = sum(1 for _, who, kind, _ in data.collisions if who == r and kind == 0)
        robots = sum(1 for _, who, kind, _ in data.collisions if who == r and kind == 1)
        longest, total = stalls(gt, data.explorer_states.get(r, []))
        dist = float(np.hypot(np.diff(gt[:, 1]), np.diff(gt[:, 2])).sum()) if len(gt) > 1 else 0.0
        n = data.nav.get(r)
        per[r] = {"contacts_wall": walls, "contacts_robot": robots,
                  "recoveries": int(n.recoveries) if n else None, "yields": int(n.yields) if n else None,
                  "safety_stops": int(n.safety_stops) if n else None,
                  "distance_m": dist, "longest_stall_s": longest, "stalled_s": total}
    t95 = next((t for t, s in data.explored if s >= 0.95), None)
    return {"robots": per,
            "contacts": len(data.collisions),
            "contact_events": contact_events(data),
            "contacts_wall": sum(p["contacts_wall"] for p in per.values()),
            "contacts_robot": sum(p["contacts_robot"] for p in per.values()),
            "min_separation_m": min_separation(data),
            "time_to_95_s": t95,
            "redundant_coverage": redundant_coverage(data.world, data.maps),
            "longest_stall_s": max((p["longest_stall_s"] for p in per.values()), default=0.0),
            "stall_limit_s": 30.0}


# --- poses -----------------------------------------------------------------------------------
def truth_arrays(data, r):
    a = np.array(sorted(data.gt[r]), dtype=float).reshape(-1, 4)
    if len(a):
        _, keep = np.unique(a[:, 0], return_index=True)
        a = a[keep]
    return a


def errors_against_truth(gt, est):
    """(t, error) of each estimate with ground truth within 0.1 s on both sides."""
    if len(gt) < 2 or not len(est):
        return np.zeros(0), np.zeros(0)
    e = np.array(sorted(est), dtype=float)
    t = e[:, 0]
    k = np.searchsorted(gt[:, 0], t)
    ok = (k > 0) & (k < len(gt))
    k = np.clip(k, 1, len(gt) - 1)
    ok &= (gt[k, 0] - gt[k - 1, 0]) < 0.2
    gx = np.interp(t, gt[:, 0], gt[:, 1])
    gy = np.interp(t, gt[:, 0], gt[:, 2])
    err = np.hypot(e[:, 1] - gx, e[:, 2] - gy)
    return t[ok], err[ok]


def dead_reckoning(data, r):
    """The odometry placed at the robot's known start pose, as (t, x, y) in the map frame."""
    rb = data.robots[r]
    o = np.array(sorted(data.odom[r]), dtype=float).reshape(-1, 4)
    if not len(o):
        return []
    c, s = math.cos(rb.yaw), math.sin(rb.yaw)
    return list(zip(o[:, 0], rb.x + c * o[:, 1] - s * o[:, 2], rb.y + s * o[:, 1] + c * o[:, 2]))


def error_series(data):
    """{robot: {estimator: (t, err)}} for every estimator that published."""
    out = {}
    for r in data.robots:
        gt = truth_arrays(data, r)
        series = {}
        for e, est in list(data.est[r].items()) + [("odom", dead_reckoning(data, r))]:
            t, err = errors_against_truth(gt, est)
            if len(t):
                series[e] = (t, err)
        if series:
            out[r] = series
    return out


def stats(err):
    return {"count": int(len(err)), "mean": float(err.mean()), "rms": float(np.sqrt((err ** 2).mean())),
            "max": float(err.max()), "final": float(err[-1])}


def first_estimate_delay(data, r, e):
    """Seconds from the robot's first odometry to estimator `e`'s first estimate (raw
    stamps): an estimator that publishes nothing before its first solution is not charged
    errors for that time, and this says how long it was. Gaps later are not counted: the
    observer is best-effort and may itself miss messages under load."""
    odom = [t for t, *_ in data.odom.get(r, [])]
    est = [t for t, *_ in data.est[r].get(e, [])]
    if not odom or not est:
        return None
    return max(0.0, min(est) - min(odom))


# --- tracking and game -------------------------------------------------------------------------
def distance_to_path(xs, ys, path):
    p = np.array(path, dtype=float)
    a, b = p[:-1], p[1:]
    d = b - a
    best = np.full(xs.shape, np.inf)
    for (ax, ay), (dx, dy) in zip(a, d):
        t = np.clip(((xs - ax) * dx + (ys - ay) * dy) / max(dx * dx + dy * dy, 1e-12), 0.0, 1.0)
        best = np.minimum(best, np.hypot(xs - ax - t * dx, ys - ay - t * dy))
    return best


def tracking(data, path, robot):
    gt = truth_arrays(data, robot)
    if len(gt) == 0:
        return None
    d = distance_to_path(gt[:, 1], gt[:, 2], path)
    end = math.hypot(gt[-1, 1] - path[-1][0], gt[-1, 2] - path[-1][1])
    return {"robot": robot, "path_points": len(path), "cross_track": stats(d), "final_distance_to_end": end,
            "travelled": float(np.hypot(np.diff(gt[:, 1]), np.diff(gt[:, 2])).sum())}


def game(data):
    if not data.game_seen:
        return None
    trials = data.game_trial or 0
    done = {k: v for k, v in data.game_outcomes.items() if k < trials or v}
    scored = sum(v == 1 for v in done.values())
    timeout = sum(v == 2 for v in done.values())
    out = {"trials_started": trials + 1, "trials_with_outcome": len(done), "attacker_scored": scored,
           "timeouts": timeout, "attacker_score_share": scored / len(done) if done else None, "agents": {}}
    for role, s in sorted(data.game_stats.items()):
        out["agents"][role] = {"agent": s.agent, "learner": s.learner, "trials": int(s.trials),
                               "updates": int(s.updates), "winning_share": float(s.winning_share),
                               "mean_discounted_reward": float(s.mean_discounted_reward),
                               "most_probable_action_share": float(s.most_probable_action_share)}
    return out


# --- metrics.json ------------------------------------------------------------------------------
def metrics(data, sc, run):
    """The metrics dictionary (every number finite; absent figures are null)."""
    m = {"scenario": sc.name, "status": run["status"], "end_reason": run["end_reason"],
         "domain": run["domain"], "sim_time_s": data.sim_time, "wall_time_s": run["wall_s"],
         "sim_wall_s": run["sim_wall_s"], "sim_span_s": run["sim_span_s"], "startup_s": run["startup_s"],
         "stop_s": run["stop_s"],
         "rtf": (run["sim_span_s"] / run["sim_wall_s"]) if run["sim_wall_s"] and run["sim_span_s"] else None,
         "rtf_requested": sc.options["rtf"], "nodes": run["nodes"], "skipped": dict(sc.skipped),
         "peak_rss_mb_sum": round(sum(n["peak_rss_mb"] for n in run["nodes"]), 1)}
    team, per = explored_shares(data.world, data.maps)
    m["exploration"] = None if team is None else {
        "explored_share": team, "per_robot": per,
        "history": [{"t": t, "share": s, "per_robot": per}
                    for (t, s), per in zip(data.explored, data.explored_robots)],
        "explorers": {r: {"state": int(s), "explored_share": float(x), "utility": u}
                      for r, (s, x, u) in sorted(data.explorer.items())}}
    m["map_accuracy"] = {r: map_accuracy(msg, data.world) for r, msg in sorted(data.maps.items())} \
        if data.world is not None else {}
    if data.team_map is not None and data.world is not None:
        m["team_map"] = {"explored_share": explored_shares(data.world, {"team": data.team_map})[0],
                         "accuracy": map_accuracy(data.team_map, data.world)}
    else:
        m["team_map"] = None
    series = error_series(data)
    m["pose_errors"] = {r: {e: stats(err) for e, (_, err) in s.items()} for r, s in series.items()}
    for r, es in m["pose_errors"].items():
        for e, st in es.items():
            if e != "odom" and (d := first_estimate_delay(data, r, e)) is not None:
                st["first_after_s"] = d
    m["tracking"] = tracking(data, sc.path[1], sc.path[0]) if sc.path else None
    m["navigation"] = navigation(data)
    m["game"] = game(data)
    m["maps"] = run["maps"]
    m["recording"] = run["recording"]
    return m


def write_metrics(m, path):
    write_atomic(path, json.dumps(m, indent=2, allow_nan=False) + "\n")


# --- plots -----------------------------------------------------------------------------------
def plots(data, sc, out_dir):
    """map.png (world, SLAM maps, trajectories) and errors.png (errors against time)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    written = []
    fig, ax = plt.subplots(figsize=(10, 7))
    if data.world is not None:
        v, r, ox, oy = grid(data.world)
        h, w = v.shape
        ext = (ox, ox + w * r, oy, oy + h * r)
        # Ground truth: walls dark; with SLAM maps, free space the team has not mapped grey,
        # mapped free space white, mapped obstacles mid-grey.
        img = np.where(v > 50, 0.25, 0.82 if data.maps else 1.0)
        xs, ys = np.meshgrid(ox + (np.arange(w) + 0.5) * r, oy + (np.arange(h) + 0.5) * r)
        for m in data.maps.values():
            known = lookup(grid(m), xs, ys)
            img = np.where((known >= 0) & (known < 25) & (v <= 50), 1.0, img)
            img = np.where(known > 65, np.minimum(img, 0.5), img)
        ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="lower", extent=ext, interpolation="nearest")
    for k, r in enumerate(data.robots):
        c = ROBOT_COLOURS[k % len(ROBOT_COLOURS)]
        gt = truth_arrays(data, r)
        if len(gt):
            ax.plot(gt[:, 1], gt[:, 2], "-", color=c, lw=1.8, label=f"{r} ground truth")
            ax.plot(gt[0, 1], gt[0, 2], "o", color=c)
        for e, style in (("slam", "--"), ("coop", ":"), ("rtls", "-."), ("kf", (0, (1, 3)))):
            est = data.est[r][e]
            if est:
                a = np.array(est)
                ax.plot(a[:, 1], a[:, 2], linestyle=style, color=c, lw=0.9, alpha=0.8, label=f"{r} {e}/pose")
    if sc.path:
        p = np.array(sc.path[1])
        ax.plot(p[:, 0], p[:, 1], "k--", lw=1, label="path")
    if data.world is not None:   # estimates that diverged must not shrink the world to a dot
        ax.set_xlim(ext[0] - 0.5, ext[1] + 0.5)
        ax.set_ylim(ext[2] - 0.5, ext[3] + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{sc.name}: map and trajectories ({data.sim_time or 0:.0f} s simulated)")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    save_figure(fig, out_dir / "map.png", dpi=110)
    plt.close(fig)
    written.append("map.png")
    series = error_series(data)
    extra = sc.path is not None
    rows = len(series) + extra
    if rows:
        fig, axes = plt.subplots(rows, 1, figsize=(8, 2.6 * rows), squeeze=False)
        for ax, (r, s) in zip(axes[:, 0], series.items()):
            for e, (t, err) in s.items():
                ax.plot(t, np.maximum(err, 1e-3), lw=0.9, label=e)
            ax.set_ylabel(f"{r} error (m)")
            ax.set_yscale("log")
            ax.legend(fontsize=7, ncol=5)
            ax.grid(alpha=0.3)
        if extra:
            gt = truth_arrays(data, sc.path[0])
            ax = axes[-1, 0]
            if len(gt):
                ax.plot(gt[:, 0], distance_to_path(gt[:, 1], gt[:, 2], sc.path[1]), lw=0.9)
            ax.set_ylabel(f"{sc.path[0]} cross-track (m)")
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("simulated time (s)")
        fig.tight_layout()
        save_figure(fig, out_dir / "errors.png", dpi=100)
        plt.close(fig)
        written.append("errors.png")
    if data.explored:
        fig, ax = plt.subplots(figsize=(6, 3))
        a = np.array(data.explored)
        ax.plot(a[:, 0], 100 * a[:, 1])
        ax.set_xlabel("simulated time (s)")
        ax.set_ylabel("explored (%)")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        save_figure(fig, out_dir / "explored.png", dpi=100)
        plt.close(fig)
        written.append("explored.png")
    return written


# --- summary ---------------------------------------------------------------------------------
def summary(m, run_dir):
    f = lambda v, fmt="{:.3f}": "-" if v is None else fmt.format(v)  # noqa: E731
    lines = [f"[launch] {m['scenario']}: {m['status']} ({m['end_reason']})",
             f"  simulated {f(m['sim_time_s'], '{:.1f}')} s, {m['wall_time_s']:.1f} s wall in all; "
             f"rtf {f(m['rtf'], '{:.2f}')} ({m['rtf_requested']:g} requested); "
             f"peak memory of the nodes {m['peak_rss_mb_sum']:.0f} MB"]
    respawned = [f"{n['node']} ({n['respawns']}: {', '.join(n['deaths'])})" for n in m["nodes"] if n.get("respawns")]
    if respawned:
        lines.append(f"  respawned: {'; '.join(respawned)}")
    if m["exploration"]:
        e = m["exploration"]
        lines.append(f"  explored {100 * e['explored_share']:.1f} % of the free space (" +
                     ", ".join(f"{r} {100 * s:.1f} %" for r, s in e["per_robot"].items()) + ")")
    if m.get("team_map"):
        t = m["team_map"]
        lines.append(f"  team map (/map): knows {100 * t['explored_share']:.1f} % of the free space, balanced "
                     f"accuracy {f(t['accuracy']['balanced'])}")
    for r, a in m["map_accuracy"].items():
        lines.append(f"  {r} map: free {f(a['free'])}, occupied {f(a['occupied'])}, balanced {f(a['balanced'])}")
    for r, es in m["pose_errors"].items():
        lines.append(f"  {r} pose error (m)  " + "  ".join(
            f"{e}: mean {s['mean']:.3f} rms {s['rms']:.3f} max {s['max']:.3f} final {s['final']:.3f}"
            + (f" (first after {s['first_after_s']:.1f} s)" if s.get("first_after_s", 0.0) >= 1.0 else "")
            for e, s in es.items()))
    nv = m.get("navigation")
    if nv:
        sep = nv["min_separation_m"]
        lines.append(f"  contacts {nv['contacts']} (walls {nv['contacts_wall']}, robots {nv['contacts_robot']}); "
                     f"closest robots {f(sep, '{:.2f}')} m apart; 95 % explored at "
                     f"{f(nv['time_to_95_s'], '{:.0f} s')}; redundant coverage {f(nv['redundant_coverage'], '{:.2f}')}")
        for r, p in nv["robots"].items():
            lines.append(f"  {r} navigation: {p['distance_m']:.1f} m driven, contacts {p['contacts_wall']} wall "
                         f"{p['contacts_robot']} robot, recoveries {p['recoveries']}, yields {p['yields']}, "
                         f"safety stops {p['safety_stops']}, longest stall {p['longest_stall_s']:.0f} s "
                         f"(stalled {p['stalled_s']:.0f} s)")
        stuck = [r for r, p in nv["robots"].items() if p["longest_stall_s"] > nv["stall_limit_s"]]
        if stuck:
            lines.append(f"  WARNING: {', '.join(stuck)} made no progress for more than {nv['stall_limit_s']:.0f} s "
                         "of simulated time while frontiers remained")
    if m["tracking"]:
        t = m["tracking"]
        lines.append(f"  tracking {t['robot']}: cross-track mean {t['cross_track']['mean']:.3f} m, max "
                     f"{t['cross_track']['max']:.3f} m; {t['final_distance_to_end']:.2f} m from the path's end")
    if m["game"]:
        g = m["game"]
        lines.append(f"  game: {g['trials_with_outcome']} trials, attacker scored {g['attacker_scored']}, "
                     f"timeouts {g['timeouts']}")
    rec = m["recording"]
    if rec:
        lines.append(f"  bag {rec['path']}: {rec['messages']} messages on {len(rec['topics'])} topics")
    lines.append(f"  run folder {run_dir}")
    return "\n".join(lines)
