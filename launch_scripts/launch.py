#!/usr/bin/env python3
"""Scripted bringup: `launch_scripts/launch.py [SCENARIO] [--params FILE.yaml] [--run-dir DIR]
[--duration S] [--rtf X] [--no-record] [--domain N]`.

Starts a scenario's nodes with ROS arguments, waits until they are up, supervises them,
records the run, stops everything cleanly (Ctrl-C, the scenario's end, or a node dying) and
writes the run folder: logs/, maps/, metrics.json, PNG plots, bag/ (rosbag2, mcap).
Scenarios are launch_scripts/scenarios/NAME.py + NAME.yaml (see multibot_launch/scenario.py).

Needs the venv and the DDS settings of `. launch_scripts/env.sh`; run from a plain shell it
re-runs itself through env.sh (sourcing nothing into the caller's shell)."""
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

if __name__ == "__main__":
    if "MULTIBOT_ROOT" not in os.environ:
        env_sh = HERE / "env.sh"
        if not (HERE.parent / ".venv" / "bin" / "python").exists():
            print("launch.py: error: no .venv here: run launch_scripts/setup.sh first", file=sys.stderr)
            sys.exit(2)
        os.execvp("bash", ["bash", "-c", '. "$0" && exec python "$@"', str(env_sh), str(Path(__file__).resolve()),
                           *sys.argv[1:]])
    sys.path.insert(0, str(HERE))
    from multibot_launch.run import main
    sys.exit(main())
