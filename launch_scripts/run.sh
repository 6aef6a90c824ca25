#!/usr/bin/env bash
# The main scenario on the embedded default world: the simulator node with two robots in
# the office world and a localizer for each, inspected and driven from rclpy as a user would
# (launch_scripts/sim_check.py: topics, laser, landmarks, a cmd_vel drive checked against
# ground truth, both localizer estimates checked against it, an invalid parameter refused),
# then everything stopped cleanly with SIGINT. SLAM, explorer and controller join this
# scenario as they land (scripted bringup: issue 10).
# Usage: launch_scripts/run.sh [--no-setup]
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
[ "${1:-}" = "--no-setup" ] || launch_scripts/setup.sh
# shellcheck disable=SC1091
. launch_scripts/env.sh
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID_RUN:-$(( 100 + RANDOM % 100 ))}
echo "[run] main scenario: office world, robot1 + robot2, ROS domain $ROS_DOMAIN_ID (loopback only)"
multibot_sim --ros-args -p world:=office -p "robots:=[robot1, robot2]" -p "high_level:=[true, false]" &
PIDS=($!)
trap 'kill -INT "${PIDS[@]}" 2>/dev/null || true' EXIT
# The office world's spawn poses face +x: initial_yaw 0 is the robots' known start heading.
for r in robot1 robot2; do
  multibot_localizer --ros-args -r __ns:=/$r -p use_sim_time:=true -p initial_yaw:=0.0 &
  PIDS+=($!)
done
python launch_scripts/sim_check.py
kill -INT "${PIDS[@]}"
for p in "${PIDS[@]}"; do wait "$p"; done
trap - EXIT
echo "[run] main scenario passed; simulator and localizers stopped cleanly"
