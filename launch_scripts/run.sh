#!/usr/bin/env bash
# The main scenario on the embedded default world. Until the simulator node lands this runs
# the smoke scenario: a Rust node in /robot1 (the message probe), inspected from rclpy the
# way a user would with `ros2 node/topic/param` (launch_scripts/ros2.py), then stopped
# cleanly with SIGINT.
# Usage: launch_scripts/run.sh [--no-setup]
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
[ "${1:-}" = "--no-setup" ] || launch_scripts/setup.sh
# shellcheck disable=SC1091
. launch_scripts/env.sh
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID_SMOKE:-$(( 100 + RANDOM % 100 ))}
echo "[run] smoke scenario on ROS domain $ROS_DOMAIN_ID (loopback only)"
multibot_msg_probe --ros-args -r __ns:=/robot1 -p sample_period:=0.2 &
PID=$!
trap 'kill -INT $PID 2>/dev/null || true' EXIT
python launch_scripts/smoke_check.py
kill -INT $PID
wait $PID
trap - EXIT
echo "[run] smoke scenario passed; node stopped cleanly"
