#!/usr/bin/env bash
# The paper's study over DDS: for smc, fsmc and robust, start the nodes (plus the recorder) on
# a fresh ROS_DOMAIN_ID in lockstep, record runs/<timestamp>/<law>/, evaluate the bags and
# print the metrics and the path of runs/<timestamp>/report.md. A 3-D mission's --config
# (path3d.*: examples/remus/lawnmower.yaml) runs its 3-D laws, robust and pid_los.
# The first line says how the nodes run (workspace or venv mode, see run_nodes.sh); a failed
# step prints its exit code and the log lines that say why.
# usage: scripts/run_study.sh [--config FILE] [--duration S] [--out DIR] [--venv | --workspace]
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
RUNMODE=auto
CONFIG="$ROOT/src/auv_bringup/config/paper_scenario.yaml"
OUT="$ROOT/runs/$(date +%Y%m%d-%H%M%S)"
ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --config) CONFIG="$2"; shift 2 ;;
    --duration) ARGS+=(--duration "$2"); shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --venv) RUNMODE=venv; shift ;;
    --workspace) RUNMODE=workspace; shift ;;
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { print }' "$0"; exit 0 ;;
    *) echo "run_study.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
source "$ROOT/scripts/ros_env.sh" || { echo "run_study.sh: cannot read scripts/ros_env.sh" >&2; exit 1; }
auv_enter_mode "$RUNMODE" study || exit 2
source "$ROOT/scripts/setup_venv.sh" || exit 1  # auv-evaluate runs from .venv in both modes
[ -e "$OUT" ] && { echo "run_study.sh: $OUT exists already" >&2; exit 2; }
mkdir -p "$OUT" || { echo "run_study.sh: cannot create $OUT (mkdir: exit $?)" >&2; exit 1; }
CHILD=""
trap 'echo "run_study.sh: interrupted" >&2; [ -n "$CHILD" ] && kill -TERM "$CHILD" 2>/dev/null; wait; exit 130' INT TERM
# One ROS_DOMAIN_ID for the study (the runs are sequential): the caller's, when set, else a
# free one of 10..100 locked for the study's lifetime with the same per-domain lock files as
# the tests and benchmarks, so a study never shares a domain with another run on this machine.
if [ -n "${ROS_DOMAIN_ID:-}" ]; then
  domain=$ROS_DOMAIN_ID
else
  LOCKS="${TMPDIR:-/tmp}/auv_dds_test_domains"
  mkdir -p "$LOCKS" 2>/dev/null
  domain=""
  for k in $(seq 0 90); do
    d=$(( 10 + ($$ + k) % 91 ))
    [ "$d" = 42 ] && continue  # run_nodes.sh's default: somebody's manual run may be on it
    exec {LOCKFD}>>"$LOCKS/$d.lock" || continue
    if flock -n "$LOCKFD"; then domain=$d; break; fi
    exec {LOCKFD}>&-
  done
  [ -n "$domain" ] || { echo "run_study.sh: no free ROS_DOMAIN_ID in 10..100" >&2; exit 1; }
fi
# A 3-D mission (path3d.* in the file, docs/guidance3d.md) compares its 3-D laws instead.
LAWS=(smc fsmc robust); LAWOPT=(--law)
if (auv_clean_env; "$ROOT/.venv/bin/python" -c "import sys
from auv_common.config import read_params_file
from auv_common.params3d import is_3d
sys.exit(0 if is_3d(read_params_file(sys.argv[1])) else 1)" "$CONFIG") 2>/dev/null; then
  LAWS=(robust pid_los); LAWOPT=(-p control3d.law:=)
fi
for law in "${LAWS[@]}"; do
  echo "study: $law over DDS (ROS_DOMAIN_ID=$domain), recording $OUT/$law" >&2
  start=$EPOCHREALTIME
  lawarg=("${LAWOPT[0]}" "${LAWOPT[1]:-}$law")
  ROS_DOMAIN_ID=$domain "$ROOT/scripts/run_nodes.sh" --config "$CONFIG" "${lawarg[@]}" \
      --record "$OUT/$law" --log-dir "$OUT/log/$law" "--$AUV_RUN_MODE" "${ARGS[@]}" \
      >"$OUT/$law.log" 2>&1 &
  CHILD=$!
  said=""
  while kill -0 "$CHILD" 2>/dev/null; do  # the sim's line when discovery seems not to happen
    if [ -z "$said" ] && grep -q "discovery depends on" "$OUT/$law.log" 2>/dev/null; then
      said=1
      echo "study: $law: $(grep -m1 -o 'after [0-9]* s /auv/state has.*' "$OUT/$law.log")" >&2
    fi
    sleep 0.2
  done
  rc=0; wait "$CHILD" || rc=$?
  CHILD=""
  awk -v l="$law" -v r="$rc" -v a="$start" -v b="$EPOCHREALTIME" \
      'BEGIN { printf "study: %s finished (exit %d) in %.1f s wall\n", l, r, b - a }' >&2
  if [ "$rc" != 0 ]; then
    echo "study: $law run failed (exit $rc); what $OUT/$law.log says:" >&2
    grep -E '\[(ERROR|FATAL)\]|Traceback|Error|not found|bad configuration|run_nodes.sh:' \
      "$OUT/$law.log" | head -n 20 >&2
    echo "study: last lines of $OUT/$law.log:" >&2
    tail -n 8 "$OUT/$law.log" >&2
    exit 1
  fi
done
echo "study: evaluating bags" >&2
rc=0
# another config than the paper's: its path gives the true path errors of a vehicle with
# sensors (remus100) and the nearest-point errors
EVAL_ARGS=()
[ "$CONFIG" = "$ROOT/src/auv_bringup/config/paper_scenario.yaml" ] || EVAL_ARGS=(--config "$CONFIG")
BAGS=(); for law in "${LAWS[@]}"; do BAGS+=("$OUT/$law"); done
(auv_clean_env; exec "$ROOT/.venv/bin/auv-evaluate" "${BAGS[@]}" --out "$OUT" \
   "${EVAL_ARGS[@]}") \
  > "$OUT/metrics_stdout.json" || rc=$?
[ "$rc" = 0 ] || { echo "study: auv-evaluate failed (exit $rc); its messages are above" >&2; exit 1; }
grep -v '^report:' "$OUT/metrics_stdout.json"
echo "report: $OUT/report.md"
