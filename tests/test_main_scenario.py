"""The README's first command keeps working: the main scenario (without the set-up step,
which the test command has just done; shortened to 20 s of simulated time) runs the three
robots with every node, ends by itself with exit 0, prints its summary and leaves a complete
run folder."""
import json
import os
import subprocess

from conftest import ROOT, next_domain


def test_main_scenario_runs(tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID_RUN=str(next_domain()))
    run = tmp_path / "run"
    r = subprocess.run([str(ROOT / "launch_scripts" / "run.sh"), "--no-setup", "--duration", "20",
                        "--run-dir", str(run)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "explore: completed (20 s simulated)" in r.stdout
    assert "team map (/map)" in r.stdout
    m = json.loads((run / "metrics.json").read_text())
    assert set(m["exploration"]["per_robot"]) == {"robot1", "robot2", "robot3"}
    assert m["exploration"]["explored_share"] > 0.1
    assert all(n["exit_code"] == 0 for n in m["nodes"]), m["nodes"]
    for f in ("map.png", "errors.png", "maps/team.yaml", "maps/robot1.yaml", "bag/metadata.yaml"):
        assert (run / f).exists(), f
