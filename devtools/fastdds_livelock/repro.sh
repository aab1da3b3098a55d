#!/usr/bin/env bash
# Reproduce the Fast DDS 2.14 teardown livelock on demand (docs/reliability.md #9), with and
# without the suite's workaround (auv_common/fastdds.py). Needs gdb and the suite's .venv.
# usage: devtools/fastdds_livelock/repro.sh [plain|workaround]   (default: both)
set -u
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export PY="$HERE/../../.venv/bin/python" VICTIM="$HERE/victim.py"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-201}" ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
  ROS_LOG_DIR="$(mktemp -d)" PYTHONDONTWRITEBYTECODE=1 RMW_IMPLEMENTATION=rmw_fastrtps_cpp
command -v gdb >/dev/null || { echo "repro.sh: gdb not found" >&2; exit 2; }
for mode in ${1:-plain workaround}; do
  echo "== $mode"
  (sleep 25) | timeout 40 gdb -q -nx -x "$HERE/hold.gdb.py" --args "$PY" "$VICTIM" "$mode" 2>&1 \
    | grep -E "GDB\[|^#[0-9]|detach|destroy_node took" | grep -vE "^#0 .*DomainParticipant::set_listener"
done
"$PY" - <<'PY' 2>/dev/null || true
import subprocess; subprocess.run(["fastdds", "shm", "clean"], capture_output=True)
PY
