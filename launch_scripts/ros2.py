#!/usr/bin/env python3
"""Kept for old scripts: the same as `ros2` (launch_scripts/bin/ros2, on PATH after
`. launch_scripts/env.sh`; the code is launch_scripts/multibot_ros2/cli.py)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from multibot_ros2.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
