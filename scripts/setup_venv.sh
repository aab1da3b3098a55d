#!/usr/bin/env bash
# Create .venv on first use and (re)install when requirements or package files change.
# Sourced by run_study.sh and test.sh; prints nothing when already up to date.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PY="${PYTHON:-python3}"
PKGS=(auv_common auv_sim_node auv_los_guidance auv_fsmc_controller auv_evaluation auv_bag_tools auv_bringup auv_campaign auv_live)
stamp_input() {
  cat "$ROOT/requirements.txt" "$ROOT/requirements-test.txt"
  for p in "${PKGS[@]}"; do cat "$ROOT/src/$p/setup.py" "$ROOT/src/$p/package.xml"; done
}
want="$(stamp_input | sha256sum | cut -d' ' -f1)"
if [ ! -x "$VENV/bin/python" ]; then
  echo "setup: creating $VENV" >&2
  "$PY" -m venv "$VENV"
fi
if [ "$(cat "$VENV/.auv_stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing dependencies and packages into $VENV (first run takes about a minute)" >&2
  "$VENV/bin/python" -m pip install -q --upgrade pip >/dev/null 2>&1 || true
  log="$VENV/install.log"
  args=()
  for p in "${PKGS[@]}"; do args+=(-e "$ROOT/src/$p"); done
  if ! { "$VENV/bin/python" -m pip install -r "$ROOT/requirements.txt" -r "$ROOT/requirements-test.txt" \
         && "$VENV/bin/python" -m pip install --no-deps "${args[@]}"; } >"$log" 2>&1; then
    tail -n 30 "$log" >&2
    echo "setup: pip install failed; full log in $log" >&2
    exit 1
  fi
  "$VENV/bin/python" -c "import rclpy, nav_msgs.msg, visualization_msgs.msg, rosbags, mcap, foxglove, auv_evaluation, auv_live" \
    || { echo "setup: installation incomplete" >&2; exit 1; }
  echo "$want" > "$VENV/.auv_stamp"
fi
export PATH="$VENV/bin:$PATH"
