#!/usr/bin/env bash
# Start sim_node, los_guidance_node and fsmc_controller_node (and the recorder with --record;
# scene_node with --record or --live; live_bridge, the Foxglove WebSocket server, with --live).
# Uses `ros2 run` when a ros2 command exists, else the console scripts of .venv.
# Returns when the sim ends the run (or on Ctrl-C / SIGTERM); stops every process it started.
#
# usage: scripts/run_nodes.sh [--config FILE] [--law smc|fsmc|smc_bl] [--mode lockstep|realtime]
#                             [--duration S] [--record BAG_DIR] [--log-dir DIR] [-p name:=value ...]
#                             [--live]   (realtime at 1x unless --mode / -p say otherwise)
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CONFIG="$ROOT/src/auv_bringup/config/paper_scenario.yaml"
RECORD=""
LOGDIR=""
LIVE=()
EXTRA=()
while [ $# -gt 0 ]; do
  case "$1" in
    --config) CONFIG="$2"; shift 2 ;;
    --law) EXTRA+=(-p "controller.law:=$2"); shift 2 ;;
    --mode) EXTRA+=(-p "sim.mode:=$2"); shift 2 ;;
    --duration) EXTRA+=(-p "scenario.duration:=$2"); shift 2 ;;
    --record) RECORD="$2"; shift 2 ;;
    --log-dir) LOGDIR="$2"; shift 2 ;;
    --live) LIVE=(-p sim.mode:=realtime -p sim.real_time_factor:=1.0); shift ;;
    -p) EXTRA+=(-p "$2"); shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "run_nodes.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -f "$CONFIG" ] || { echo "run_nodes.sh: config file '$CONFIG' not found" >&2; exit 2; }
if ! command -v ros2 >/dev/null 2>&1; then
  [ -x "$ROOT/.venv/bin/sim_node" ] || source "$ROOT/scripts/setup_venv.sh"
  export PATH="$ROOT/.venv/bin:$PATH"
fi
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
if [ -n "$LOGDIR" ]; then mkdir -p "$LOGDIR"; export ROS_LOG_DIR="$LOGDIR"; fi

start() {  # start PKG EXE [args...]: print the pid
  local pkg="$1" exe="$2"; shift 2
  if command -v ros2 >/dev/null 2>&1; then
    ros2 run "$pkg" "$exe" "$@" &
  else
    "$exe" "$@" &
  fi
  PIDS+=($!)
}

PIDS=()
stop_all() {
  local pid
  for pid in "${PIDS[@]}"; do kill -INT "$pid" 2>/dev/null; done
  for _ in $(seq 30); do
    local alive=0
    for pid in "${PIDS[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && return 0
    sleep 0.1
  done
  for pid in "${PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null; done
}
on_signal() { echo "run_nodes.sh: stopping" >&2; stop_all; exit 130; }
trap on_signal INT TERM

ROSARGS=(--ros-args --params-file "$CONFIG" "${LIVE[@]}" "${EXTRA[@]}")
WAIT=2
if [ -n "$RECORD" ]; then
  start auv_bag_tools recorder --out "$RECORD" "${ROSARGS[@]}"
  REC_PID="${PIDS[-1]}"
  WAIT=3
fi
if [ -n "$RECORD" ] || [ ${#LIVE[@]} -gt 0 ]; then
  start auv_live scene_node "${ROSARGS[@]}"; WAIT=$((WAIT + 1))
fi
[ ${#LIVE[@]} -gt 0 ] && start auv_live live_bridge "${ROSARGS[@]}"
start auv_los_guidance los_guidance_node "${ROSARGS[@]}"
start auv_fsmc_controller fsmc_controller_node "${ROSARGS[@]}"
start auv_sim_node sim_node "${ROSARGS[@]}" -p "sim.wait_subscribers:=$WAIT"
SIM_PID="${PIDS[-1]}"
wait "$SIM_PID"
SIM_RC=$?
if [ -n "$RECORD" ]; then  # the recorder ends itself shortly after the sim's final status
  for _ in $(seq 50); do kill -0 "$REC_PID" 2>/dev/null || break; sleep 0.1; done
fi
stop_all
wait 2>/dev/null
exit $SIM_RC
