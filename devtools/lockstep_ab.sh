#!/usr/bin/env bash
# Paired lockstep runs: the nodes of REV (a git worktree on PYTHONPATH, its own Fast DDS profile)
# against this checkout's. guidance + controller + sim, no recorder, the paper's file, 20 s of sim
# time; prints each run's "x real time" (docs/benchmarks.md, "Lockstep cost of issue 24").
#   devtools/lockstep_ab.sh REV [PAIRS]      e.g. devtools/lockstep_ab.sh 4f7f387 7
set -uo pipefail
REV="${1:?usage: devtools/lockstep_ab.sh REV [PAIRS]}"; PAIRS="${2:-5}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OLD="$(mktemp -d)/old"
git -C "$ROOT" worktree add -q "$OLD" "$REV" || exit 1
trap 'git -C "$ROOT" worktree remove --force "$OLD"' EXIT
cd "$ROOT" || exit 1
source scripts/ros_env.sh; auv_clean_env
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-161}"
CFG="$ROOT/src/auv_bringup/config/paper_scenario.yaml"
LOG="$(mktemp -d)"
paths() { local out=""; for p in auv_common auv_sim_node auv_los_guidance auv_fsmc_controller \
  auv_vehicles auv_evaluation; do out="$out:$1/src/$p"; done; echo "${out#:}"; }
for i in $(seq "$PAIRS"); do
  for side in "$REV" HEAD; do
    root="$ROOT"; [ "$side" = HEAD ] || root="$OLD"
    export PYTHONPATH="$(paths "$root")"
    .venv/bin/los_guidance_node --ros-args --params-file "$CFG" >"$LOG/g.log" 2>&1 & g=$!
    .venv/bin/fsmc_controller_node --ros-args --params-file "$CFG" >"$LOG/c.log" 2>&1 & c=$!
    .venv/bin/sim_node --ros-args --params-file "$CFG" -p scenario.duration:=20.0 \
      -p sim.wait_subscribers:=2 >"$LOG/s.log" 2>&1
    kill -INT "$g" "$c"; wait "$g" "$c" 2>/dev/null
    echo "$i $side $(grep -o '[0-9.]*x real time' "$LOG/s.log")"
  done
done
