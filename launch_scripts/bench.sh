#!/usr/bin/env bash
# The one entry point for benchmarks: `bench.sh` lists them, `bench.sh NAME [ARGS]` runs one
# (after an idempotent setup). Figures are reported as ratios against a baseline measured in
# the same run.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
declare -A BENCHES=(
  [dds]="message delivery and latency, Rust<->rclpy, Rust->Rust, beside rclpy->rclpy (bench/dds.py)"
  [raycast]="ray casting on the embedded worlds or --map FILE.yaml: fast caster beside plain DDA (raycast_worlds)"
  [sim]="whole simulation: 8 robots with lasers in-process (sim_bench) and the node over DDS (bench/sim_dds.py)"
  [rtls]="the RTLS paper's three experiments (KF vs RTLS, six error groups) and ULV updating vs SVD cost for p = 3..64 (rtls_bench)"
  [coop_pf]="the PDPSO-PF paper's lab experiment: PF, PSO-PF, PDPSO-PF at equal particles and equal time (coop_pf_bench)"
  [learning]="GraWoLF: 4000 self-play trials x 20 repeats, L/R evaluations, challengers for WoLF/Slow/Fast, learning curves, winning shares, stochasticity, throughput, with intervals (learning_bench)"
  [slam]="graph SLAM: trajectory error with/without loop closure vs odometry on office and cave, scans/s, Manhattan g2o graphs 1k-10k, --g2o FILE (slam_bench)"
  [explore]="the exploration paper's experiment in-process: SH, A/D/E-opt Renyi, nearest frontier on office and cave, uncertainty percentiles, map accuracy, planning-cycle time (explore_bench)"
  [controller]="the paper's tracking tasks on the dynamic model: SFSMNN, SMC, PID side by side, PNG plots (controller_bench)"
  [load]="16 robots in real time (simulator + a localizer each) over DDS: real-time factor, rates, message latency P50/P90/P99 (bench/load.py)"
  [discovery]="DDS discovery among N Rust and M rclpy participants started together: missing pairs, first-delivery times (bench/discovery.py)"
  [graphs]="public 2D pose-graph sets (W10000, W20000, Victoria Park from the GTSAM wheel, or --file PATH FORMAT): our solver beside GTSAM on the same numbers, cost, time, incremental update (bench/graphs.py)"
  [junction]="team navigation in process: three robots meeting at a plus of 1.2 m corridors from 100 start positions, how many get through (junction_bench)"
  [team]="team navigation: the main scenario over DDS on office, cave, random starts and generated map_server buildings, 5 seeds each, beside one robot alone (bench/team.py)"
  [system]="the main scenario end to end through launch.py (explore, 60 s simulated): wall time per simulated second, peak memory (multibot_launch/bench.py)"
)
if [ $# -eq 0 ]; then
  echo "usage: launch_scripts/bench.sh NAME [ARGS]"
  for b in "${!BENCHES[@]}"; do printf '  %-10s %s\n' "$b" "${BENCHES[$b]}"; done
  exit 0
fi
name=$1; shift
[ -n "${BENCHES[$name]:-}" ] || { echo "bench.sh: unknown benchmark '$name' (run bench.sh for the list)" >&2; exit 2; }
launch_scripts/setup.sh >/dev/null
# shellcheck disable=SC1091
. launch_scripts/env.sh
case "$name" in
  dds) exec python launch_scripts/bench/dds.py "$@" ;;
  raycast) exec target/release/raycast_worlds "$@" ;;
  sim) target/release/sim_bench "$@"; exec python launch_scripts/bench/sim_dds.py ;;
  rtls) exec target/release/rtls_bench "$@" ;;
  coop_pf) exec target/release/coop_pf_bench "$@" ;;
  learning) exec target/release/learning_bench "$@" ;;
  slam) exec target/release/slam_bench "$@" ;;
  explore) exec target/release/explore_bench "$@" ;;
  controller) exec target/release/controller_bench "$@" ;;
  load) exec python launch_scripts/bench/load.py "$@" ;;
  discovery) exec python launch_scripts/bench/discovery.py "$@" ;;
  system) exec python launch_scripts/multibot_launch/bench.py "$@" ;;
  team) exec python launch_scripts/bench/team.py "$@" ;;
  graphs) exec python launch_scripts/bench/graphs.py "$@" ;;
  junction) exec target/release/junction_bench "$@" ;;
esac
