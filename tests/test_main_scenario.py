"""The README's first command keeps working: the main scenario (without the set-up step,
which the test command has just done; shortened to 60 s of simulated time) runs the three
robots with every node, ends by itself with exit 0, prints its summary and leaves a complete
run folder; and the team really explores: the explored share keeps growing over the whole
run, nobody touches a wall or a teammate, nobody stands still for long while frontiers
remain, the share at 60 s is within the measured spread (README, main scenario), and no
estimator runs off."""
import json
import os
import subprocess

import pytest

from conftest import ROOT, next_domain

# A team on both cores: one at a time (see tests/conftest.py).
pytestmark = pytest.mark.serial


DURATION = 60
# The share of the office's free space known at 60 s: 0.72-0.77 over bench.sh team's five
# office seeds with the division of the frontier (0.71-0.83 before it; nodes/controller/README.md),
# less a margin for a loaded CI machine.
MIN_SHARE = 0.60


def test_main_scenario_runs(tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID_RUN=str(next_domain()))
    run = tmp_path / "run"
    r = subprocess.run([str(ROOT / "launch_scripts" / "run.sh"), "--no-setup", "--duration", str(DURATION),
                        "--run-dir", str(run)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert f"explore: completed ({DURATION} s simulated)" in r.stdout
    assert "team map (/map)" in r.stdout
    assert "navigation:" in r.stdout and "contacts" in r.stdout
    m = json.loads((run / "metrics.json").read_text())
    assert set(m["exploration"]["per_robot"]) == {"robot1", "robot2", "robot3"}
    share = m["exploration"]["explored_share"]
    hist = [(h["t"], h["share"]) for h in m["exploration"]["history"]]
    print(f"[test_main_scenario] explored {share:.3f} at {DURATION} s; history {[(round(t), round(s, 3)) for t, s in hist]}")
    # Progress over the whole run: every 20 s window gains while the share is below 0.9.
    for t0 in range(10, DURATION - 19, 10):
        a = max((s for t, s in hist if t <= t0), default=0.0)
        b = max((s for t, s in hist if t <= t0 + 20), default=0.0)
        assert b > a + 0.005 or a >= 0.9, f"no progress from {t0} to {t0 + 20} s: {a:.3f} -> {b:.3f}; {hist}"
    # What to read when a bound fails: the simulator's pacing, SLAM restarts, per-robot shares.
    sim_log = (run / "logs" / "sim.log").read_text()
    pacing = [ln for ln in sim_log.splitlines() if "pacing" in ln]
    restarts = [ln for f in sorted((run / "logs").glob("*.slam.log")) for ln in f.read_text().splitlines()
                if "restarted" in ln or "went back" in ln]
    per_robot = [(round(h["t"]), {r: round(v, 3) for r, v in h["per_robot"].items()})
                 for h in m["exploration"]["history"]][-6:]
    assert share >= MIN_SHARE, (share, hist, per_robot, restarts)
    assert not restarts, restarts   # no SLAM restarted its graph: nothing of the map was lost
    nav = m["navigation"]
    assert nav["contacts"] == 0, (nav["contact_events"], nav["robots"], pacing, restarts)
    # Stalls measured 7-14 s (bench.sh team); the summary flags more than 30 s.
    assert nav["longest_stall_s"] <= 30.0, nav["robots"]
    assert all(p["distance_m"] > 5.0 for p in nav["robots"].values()), nav["robots"]
    assert all(n["exit_code"] == 0 for n in m["nodes"]), m["nodes"]
    # Pose errors (measured at 60 s, three runs): SLAM RMS 0.03-0.04 m; coop PF mean
    # 0.28-0.50 m (4 m drift for robot3 with a prior too wide for exact spawn poses); RTLS
    # and KF at most 0.25-4.7 m: bearing-only with one landmark in view at a time drifts, but
    # runs off by hundreds of metres only when near landmarks turn the heading (fixed).
    errors = m["pose_errors"]
    for robot, e in errors.items():
        assert e["slam"]["rms"] < 0.2, (robot, e["slam"])
        assert all(e[k]["max"] < 20.0 for k in ("rtls", "kf")), (robot, e)
        if "coop" in e:
            assert e["coop"]["mean"] < 1.5, (robot, e["coop"])
    for f in ("map.png", "errors.png", "maps/team.yaml", "maps/robot1.yaml", "bag/metadata.yaml"):
        assert (run / f).exists(), f
