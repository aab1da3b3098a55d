#!/usr/bin/env bash
# The test suite: sets up .venv on first use, lints, then runs pytest. Extra args go to pytest.
#   ./scripts/test.sh          everything
#   ./scripts/test.sh --fast   every test that starts no process (nodes, scripts, colcon, pools)
# Runs in an environment cleaned of a sourced ROS (as the run scripts' venv mode does), on
# AUV_TEST_WORKERS pytest-xdist workers (0: in-process; default: one per core and one more, and
# one per core for --fast, whose tests are CPU-bound and never wait on a process).
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup_venv.sh" || exit 1
source "$ROOT/scripts/ros_env.sh" || { echo "test.sh: cannot read scripts/ros_env.sh" >&2; exit 1; }
auv_clean_env
# Each node, script and pytest process of the suite would otherwise compile the packages' sources
# anew where none is cached (a fresh clone): 0.2 s of CPU per node start (docs/reliability.md).
unset PYTHONDONTWRITEBYTECODE
[ "$AUV_CLEANED" = nothing ] || echo "test.sh: removed from the environment: $AUV_CLEANED" >&2
cd "$ROOT" || exit 1
TIER=()
WORKERS="${AUV_TEST_WORKERS:-$(( $(nproc) + 1 ))}"
if [ "${1:-}" = "--fast" ]; then
  shift
  TIER=(-m "not processes")
  WORKERS="${AUV_TEST_WORKERS:-$(nproc)}"
  export AUV_TEST_FAST=1  # conftest.py: an unmarked test that starts a process fails
fi
rc=0
"$ROOT/.venv/bin/ruff" check conftest.py src tests scripts bench devtools || rc=$?
[ "$rc" = 0 ] || { echo "test.sh: lint failed (ruff check: exit $rc), see above" >&2; exit "$rc"; }
# tests/: what spans packages or starts processes; src/*/test: each package's unit tests (what
# `colcon test` runs; their test_ruff.py is the lint above)
# Most of the suite is node processes waiting on each other: a worker more than there are cores.
# Tests that share a session fixture share a worker (conftest.py: --dist loadgroup).
exec "$ROOT/.venv/bin/python" -m pytest -q -n "$WORKERS" --dist loadgroup "${TIER[@]}" "$@" \
  tests src --ignore-glob='src/*/test/test_ruff.py'
