#!/usr/bin/env bash
# The main scenario on the embedded default world (README's first command): sets up what it
# needs, then three robots explore the office world with cooperative localization, graph
# SLAM, the team map, the Shannon-Renyi planner and the SFSMNN controller, faster than real
# time, with progress lines; it ends with a run folder (maps, metrics.json, PNG plots, a
# rosbag2 recording, node logs) and a printed summary. Exit status: 0 done, 1 a node died,
# 2 bad usage, 130 Ctrl-C (after a clean stop and the report).
# Usage: launch_scripts/run.sh [--no-setup] [launch.py options: --duration S, --rtf X,
#        --run-dir DIR, --no-record, --domain N, --params FILE.yaml]
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
if [ "${1:-}" = "--no-setup" ]; then shift; else launch_scripts/setup.sh; fi
# shellcheck disable=SC1091
. launch_scripts/env.sh
# A domain id clear of the kernel's ephemeral ports and of other runs and tests on this
# machine (multibot_launch/domains.py), unless ROS_DOMAIN_ID_RUN names one.
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID_RUN:-$(cd "$ROOT/launch_scripts" && python -m multibot_launch.domains)}
exec python launch_scripts/launch.py explore "$@"
