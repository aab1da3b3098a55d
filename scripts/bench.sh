#!/usr/bin/env bash
# The suite's benchmarks (issue 6): sets up .venv on first use, then runs bench/run.py.
#   ./scripts/bench.sh            full run (~8 min), updates docs/benchmarks.md
#   ./scripts/bench.sh --quick    tiny sizes, checks that every benchmark runs (~1 min)
# More: ./scripts/bench.sh --help
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup_venv.sh"
cd "$ROOT"
exec python -m bench.run "$@"
