#!/usr/bin/env bash
# The test suite: sets up .venv on first use, lints, then runs pytest. Extra args go to pytest.
# Runs in an environment cleaned of a sourced ROS (as the run scripts' venv mode does).
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup_venv.sh" || exit 1
source "$ROOT/scripts/ros_env.sh" || { echo "test.sh: cannot read scripts/ros_env.sh" >&2; exit 1; }
auv_clean_env
[ "$AUV_CLEANED" = nothing ] || echo "test.sh: removed from the environment: $AUV_CLEANED" >&2
cd "$ROOT" || exit 1
rc=0
"$ROOT/.venv/bin/ruff" check src tests scripts bench devtools || rc=$?
[ "$rc" = 0 ] || { echo "test.sh: lint failed (ruff check: exit $rc), see above" >&2; exit "$rc"; }
# tests/: what spans packages or starts processes; src/*/test: each package's unit tests (what
# `colcon test` runs; their test_ruff.py is the lint above)
exec "$ROOT/.venv/bin/python" -m pytest -q "$@" tests src --ignore-glob='src/*/test/test_ruff.py'
