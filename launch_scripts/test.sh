#!/usr/bin/env bash
# Sets up what the tests need (idempotent: launch_scripts/setup.sh) and runs every test:
# the Rust unit and integration tests, then the rclpy system tests in tests/ driving the real
# node binaries over DDS (each test in its own ROS domain, loopback only).
# Usage: launch_scripts/test.sh [pytest args...]
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
T0=$SECONDS
launch_scripts/setup.sh
echo "[test] set-up took $((SECONDS - T0)) s"
echo "[test] cargo test (release profile, sharing the setup build)"
cargo test --workspace --release --quiet
echo "[test] system tests (pytest + rclpy over DDS), $((SECONDS - T0)) s in"
# shellcheck disable=SC1091
. launch_scripts/env.sh
# Two workers: the system tests mostly wait on DDS with the CPU idle; the ones that load
# both cores run one at a time (marker `serial`, tests/conftest.py). MULTIBOT_TEST_WORKERS=0
# runs everything in this process, one test at a time.
# Tests marked `exclusive` (a latency or a real-time rate bounded against the wall clock)
# then run alone, with nothing beside them: on two cores, a team test on the other worker
# starved a 4 MB receiver into 286 ms where it takes 32 ms alone.
WORKERS=${MULTIBOT_TEST_WORKERS:-2}
if [ "$WORKERS" -gt 0 ]; then
  python -m pytest -q --durations=15 -n "$WORKERS" --dist loadgroup -m "not exclusive" "$@"
  echo "[test] exclusive tests, one at a time with nothing beside them, $((SECONDS - T0)) s in"
  rc=0
  python -m pytest -q --durations=5 -m exclusive "$@" || rc=$?
  # 5: none of the selected tests is exclusive.
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 5 ]; then exit "$rc"; fi
else
  python -m pytest -q --durations=15 "$@"
fi
