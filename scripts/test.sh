#!/usr/bin/env bash
# The test suite: sets up .venv on first use, lints, then runs pytest. Extra args go to pytest.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup_venv.sh"
cd "$ROOT"
ruff check src tests scripts bench
exec python -m pytest -q "$@" tests
