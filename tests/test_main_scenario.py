"""The README's first command keeps working: the main scenario (without the set-up step,
which the test command has just done) passes and stops cleanly."""
import os
import subprocess

from conftest import ROOT, next_domain


def test_main_scenario_runs():
    env = dict(os.environ, ROS_DOMAIN_ID_RUN=str(next_domain()))
    r = subprocess.run([str(ROOT / "launch_scripts" / "run.sh"), "--no-setup"], env=env, capture_output=True,
                       text=True, timeout=180)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "main scenario passed; simulator and localizers stopped cleanly" in r.stdout
    assert "refused (parameter 'real_time_factor'" in r.stdout
