#!/usr/bin/env bash
# The paper's study: SMC vs FSMC on the paper's scenario; prints both laws' metrics.
# Usage: scripts/run_study.sh [--config FILE]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup_venv.sh"
exec auv-offline --compare "$@"
