#!/usr/bin/env bash
# Start sim_node, los_guidance_node and fsmc_controller_node (and the recorder with --record;
# scene_node with --record or --live; live_bridge, the Foxglove WebSocket server, with --live).
# Workspace mode (`ros2 run`, your ROS environment) when every node resolves through the ament
# index you sourced (scripts/build_ws.sh, then source ros2_ws/install/setup.bash), else venv mode
# (the .venv executables in an environment cleaned of a sourced ROS); the first line says which.
# Returns when the sim ends the run (or on Ctrl-C / SIGTERM); stops every process it started.
# A node that fails is named with its exit code; the exit code is the sim's (or the failed node's).
#
# usage: scripts/run_nodes.sh [--config FILE] [--law smc|fsmc|smc_bl] [--mode lockstep|realtime]
#                             [--duration S] [--record BAG_DIR] [--log-dir DIR] [-p name:=value ...]
#                             [--live]   (realtime at 1x unless --mode / -p say otherwise)
#                             [--venv | --workspace]   (force the mode; --workspace stops at once
#                                                       when the workspace is not built and sourced)
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CONFIG="$ROOT/src/auv_bringup/config/paper_scenario.yaml"
RECORD=""
LOGDIR=""
LIVE=()
EXTRA=()
RUNMODE=auto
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
    --venv) RUNMODE=venv; shift ;;
    --workspace) RUNMODE=workspace; shift ;;
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { print }' "$0"; exit 0 ;;
    *) echo "run_nodes.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -f "$CONFIG" ] || { echo "run_nodes.sh: config file '$CONFIG' not found" >&2; exit 2; }
source "$ROOT/scripts/ros_env.sh" || { echo "run_nodes.sh: cannot read scripts/ros_env.sh" >&2; exit 1; }
auv_enter_mode "$RUNMODE" run_nodes.sh || exit 2
if [ "$AUV_RUN_MODE" = venv ] && [ ! -x "$ROOT/.venv/bin/sim_node" ]; then
  source "$ROOT/scripts/setup_venv.sh" || exit 1
fi
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
if [ -n "$LOGDIR" ]; then mkdir -p "$LOGDIR"; export ROS_LOG_DIR="$LOGDIR"; fi

start() {  # start PKG EXE [args...]; its pid goes to PIDS, EXE to NAMES[pid]
  local pkg="$1" exe="$2"; shift 2
  if [ "$AUV_RUN_MODE" = workspace ]; then
    # own session: a terminal's Ctrl-C reaches only this script, which signals the node itself
    # (ros2 run answers SIGINT by killing its child 0.25 s later)
    setsid ros2 run "$pkg" "$exe" "$@" &
  else
    "$ROOT/.venv/bin/$exe" "$@" &
  fi
  PIDS+=($!)
  NAMES[$!]="$exe"
}

PIDS=()
declare -A NAMES=()
node_pids() {  # PID: the node's process (in workspace mode the child ros2 run started, if any)
  local kids=""
  [ "$AUV_RUN_MODE" = workspace ] && kids="$(pgrep -P "$1" 2>/dev/null)"
  echo "${kids:-$1}"
}
stop_all() {
  local pid targets=()
  for pid in "${PIDS[@]}"; do targets+=($(node_pids "$pid")); done
  for pid in "${targets[@]}"; do kill -INT "$pid" 2>/dev/null; done
  for _ in $(seq 30); do
    local alive=0
    for pid in "${PIDS[@]}" "${targets[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && return 0
    sleep 0.1
  done
  for pid in "${targets[@]}" "${PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null; done
}
describe_exit() {  # RC: "code N" or "code N (signal NAME)"
  if [ "$1" -gt 128 ] && [ "$1" -lt 160 ]; then echo "code $1 (signal $(kill -l "$1" 2>/dev/null))"
  else echo "code $1"; fi
}
on_signal() { echo "run_nodes.sh: stopping" >&2; stop_all; exit 130; }
trap on_signal INT TERM

ROSARGS=(--ros-args --params-file "$CONFIG" "${LIVE[@]}" "${EXTRA[@]}")
WAIT=2
if [ -n "$RECORD" ]; then
  # the recorder subscribes to the state (which lets the sim start) only once it has matched
  # the writers of every other node of the run: nothing of the run's start is lost to discovery
  start auv_bag_tools recorder --out "$RECORD" --wait-for /clock /sim/status /cmd/wrench \
      /controller/gains /guidance/los /guidance/reference /guidance/feedforward \
      /guidance/frenet_error /guidance/virtual_target /guidance/progress /scene/path \
      /scene/markers /scene/errors \
      "${ROSARGS[@]}"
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
# wait for the sim; any other node ending first with an error (or guidance / controller ending at
# all) fails the run at once instead of leaving the sim waiting for it
LIVE_PIDS=("${PIDS[@]}")
SIM_RC=""
FAILED=""
while [ -z "$SIM_RC" ] && [ -z "$FAILED" ]; do
  DONE=""; rc=0
  wait -n -p DONE "${LIVE_PIDS[@]}" || rc=$?
  [ -n "$DONE" ] || { echo "run_nodes.sh: lost track of the nodes (wait: exit $rc)" >&2; FAILED=1; break; }
  LIVE_PIDS=($(printf '%s\n' "${LIVE_PIDS[@]}" | grep -vx "$DONE"))
  if [ "$DONE" = "$SIM_PID" ]; then
    SIM_RC=$rc
  elif [ "$rc" = 0 ] && { [ "${NAMES[$DONE]}" = los_guidance_node ] \
       || [ "${NAMES[$DONE]}" = fsmc_controller_node ]; }; then
    # these end cleanly only on SIGINT / SIGTERM: a Ctrl-C to the whole process group can
    # reach them before this script's own trap runs. The run was stopped, not failed.
    echo "run_nodes.sh: ${NAMES[$DONE]} was stopped (exit 0) before the sim finished;" \
         "stopping the other nodes" >&2
    stop_all
    wait 2>/dev/null
    exit 130
  elif [ "$rc" != 0 ] || [ "${NAMES[$DONE]}" = los_guidance_node ] \
       || [ "${NAMES[$DONE]}" = fsmc_controller_node ]; then
    echo "run_nodes.sh: ${NAMES[$DONE]} exited with $(describe_exit "$rc") before the sim" \
         "finished; stopping the other nodes (its messages are above)" >&2
    FAILED=$rc
    [ "$FAILED" = 0 ] && FAILED=1
  fi
done
if [ -n "$FAILED" ]; then
  stop_all
  wait 2>/dev/null
  exit "$FAILED"
fi
[ "$SIM_RC" = 0 ] || echo "run_nodes.sh: sim_node exited with $(describe_exit "$SIM_RC")" \
                         "(its messages are above)" >&2
if [ -n "$RECORD" ]; then  # the recorder ends itself shortly after the sim's final status
  for _ in $(seq 50); do kill -0 "$REC_PID" 2>/dev/null || break; sleep 0.1; done
fi
stop_all
wait 2>/dev/null
exit $SIM_RC
