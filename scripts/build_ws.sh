#!/usr/bin/env bash
# colcon-build the suite's packages in a ROS 2 workspace (default ros2_ws/, whose src links to
# ../src) with whichever ROS 2 is available: yours when one is sourced and colcon is on PATH,
# else the venv's colcon and Jazzy wheels (in an environment cleaned of any other ROS). Prints
# the `source` line that puts the build on the ament index, after which run_nodes.sh and
# run_study.sh use workspace mode (`ros2 run`) wherever a ros2 command exists.
# usage: scripts/build_ws.sh [--venv] [WORKSPACE] [-- colcon build options ...]
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="$ROOT/ros2_ws"
USE=auto
COLCON_ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --venv) USE=venv; shift ;;
    --) shift; COLCON_ARGS=("$@"); break ;;
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { print }' "$0"; exit 0 ;;
    -*) echo "build_ws.sh: unknown option '$1'" >&2; exit 2 ;;
    *) WS="$1"; shift ;;
  esac
done
[ -d "$WS/src" ] || { echo "build_ws.sh: no src/ folder in workspace '$WS'" >&2; exit 2; }
WS="$(cd "$WS" && pwd)"
source "$ROOT/scripts/ros_env.sh" || { echo "build_ws.sh: cannot read scripts/ros_env.sh" >&2; exit 1; }
COLCON="$(command -v colcon 2>/dev/null)"
if [ "$USE" = auto ] && [ -n "${ROS_DISTRO:-}" ] && [ -n "$COLCON" ] \
   && [ "$COLCON" != "$ROOT/.venv/bin/colcon" ]; then
  echo "build_ws: colcon build in $WS with your ROS 2 $ROS_DISTRO ($COLCON)" >&2
else
  if [ "$USE" = auto ] && [ -n "${ROS_DISTRO:-}" ]; then
    echo "build_ws: ROS 2 $ROS_DISTRO is sourced but colcon is not on PATH; using the venv's" >&2
  fi
  source "$ROOT/scripts/setup_venv.sh" || exit 1
  auv_clean_env
  unset AMENT_PREFIX_PATH  # no underlay: the wheels are no colcon install (it would warn)
  COLCON="$ROOT/.venv/bin/colcon"
  echo "build_ws: colcon build in $WS with the venv's colcon and ROS 2 Jazzy wheels" \
       "(removed from the environment: $AUV_CLEANED)" >&2
fi
LOG="$WS/log/build_ws.log"
mkdir -p "$WS/log" || { echo "build_ws.sh: cannot create $WS/log" >&2; exit 1; }
show_log() {  # the lines of colcon's output that say why, then its last lines
  echo "build_ws: what $LOG says:" >&2
  grep -E 'Failed|ERROR|Error|error:' "$LOG" | cut -c1-300 | head -n 20 >&2
  echo "build_ws: last lines of $LOG:" >&2
  tail -n 10 "$LOG" | cut -c1-300 >&2
}
rc=0
(cd "$WS" && "$COLCON" build --base-paths src "${COLCON_ARGS[@]}") >"$LOG" 2>&1 || rc=$?
if [ "$rc" != 0 ]; then
  echo "build_ws: colcon build failed (exit $rc)" >&2
  show_log
  exit "$rc"
fi
AMENT_PREFIX_PATH="$(printf '%s:' "$WS"/install/*)"
for node in "${AUV_NODES[@]}"; do
  auv_ament_resolve "${node%/*}" "${node#*/}" >/dev/null || {
    echo "build_ws: colcon build returned 0 but built no ${node#*/} of ${node%/*} (with an ament" \
         "index entry) under $WS/install" >&2
    show_log
    exit 1
  }
done
echo "build_ws: built into $WS/install (log: $LOG); to use it (workspace mode) run:" >&2
echo "source $WS/install/setup.bash"
