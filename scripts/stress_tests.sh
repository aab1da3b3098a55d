#!/usr/bin/env bash
# Flake finder: run the DDS and fault tests N times, optionally with every core kept busy,
# and print the failures per test. Each run's pytest tmp folders (bags, node logs) are kept
# under the log folder, so a failure can be read afterwards.
#
# usage: scripts/stress_tests.sh [-n N] [--load] [--out FILE.md] [-- PYTEST_ARGS...]
#   -n N        runs (default 20)
#   --load      a busy loop per core for the whole time (the suite must pass under load)
#   --out FILE  also write the summary (markdown) to FILE
#   after --, arguments go to pytest (default: tests/test_dds.py tests/test_faults.py
#             tests/test_bags.py tests/test_live.py tests/test_missions.py tests/test_scripts.py)
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
N=20
LOAD=0
OUT=""
TESTS=()
while [ $# -gt 0 ]; do
  case "$1" in
    -n) N="$2"; shift 2 ;;
    --load) LOAD=1; shift ;;
    --out) OUT="$2"; shift 2 ;;
    --) shift; TESTS=("$@"); break ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "stress_tests.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if [ ${#TESTS[@]} -eq 0 ]; then
  for f in test_dds test_faults test_bags test_live test_missions test_scripts; do
    [ -f "$ROOT/tests/$f.py" ] && TESTS+=("tests/$f.py")
  done
fi
( source "$ROOT/scripts/setup_venv.sh" ) || { echo "stress_tests.sh: venv setup failed" >&2; exit 1; }
PY="$ROOT/.venv/bin/python"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/auv_stress_tests.XXXXXX")"
HOGS=()
cleanup() { for h in "${HOGS[@]}"; do kill "$h" 2>/dev/null; done; }
trap cleanup EXIT
trap 'cleanup; exit 130' INT TERM
if [ $LOAD = 1 ]; then
  for _ in $(seq "$(nproc)"); do "$PY" -c "while True: pass" & HOGS+=($!); done
fi
echo "stress_tests: $N runs of ${TESTS[*]} ($([ $LOAD = 1 ] && echo "$(nproc) busy loops" || echo "no extra load")); logs in $WORK" >&2
cd "$ROOT" || exit 1
t0=$SECONDS
for i in $(seq "$N"); do
  s=$SECONDS
  AUV_EXIT_LOG="$WORK/run$i.exits.jsonl" "$PY" -m pytest -q -p no:cacheprovider \
      -o junit_family=xunit2 --junitxml "$WORK/run$i.xml" --basetemp "$WORK/tmp$i" \
      "${TESTS[@]}" >"$WORK/run$i.log" 2>&1
  rc=$?
  echo "run $i/$N: exit $rc in $((SECONDS - s)) s; $(tail -n 1 "$WORK/run$i.log")" >&2
done
SUMMARY="$("$PY" - "$WORK" "$N" "$LOAD" "$((SECONDS - t0))" <<'EOF'
import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

work, n, load, wall = Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3] == "1", int(sys.argv[4])
fails, counts, total = {}, {}, 0
for i in range(1, n + 1):
    f = work / f"run{i}.xml"
    if not f.exists():
        fails.setdefault("(no junit report: pytest crashed)", []).append(i)
        continue
    for case in ET.parse(f).iter("testcase"):
        name = f"{case.get('classname')}::{case.get('name')}"
        counts[name] = counts.get(name, 0) + 1
        total += 1
        if case.find("failure") is not None or case.find("error") is not None:
            fails.setdefault(name, []).append(i)
runs_failed = len({r for rs in fails.values() for r in rs})
exits = []  # every process the tests' runners started (devtools/processes.py, AUV_EXIT_LOG)
for i in range(1, n + 1):
    f = work / f"run{i}.exits.jsonl"
    if f.exists():
        exits += [{**json.loads(line), "run": i} for line in f.read_text().splitlines()]
timed = [e for e in exits if e["exit_s"] is not None and not e["killed"]]
print(f"{n} runs ({'every core busy' if load else 'no extra load'}), {wall} s, "
      f"{total} test executions of {len(counts)} tests; runs with a failure: {runs_failed}")
if timed:
    worst = max(timed, key=lambda e: e["exit_s"])
    how = "its signal" if worst["signalled"] else f"its last log line ({worst['last_log']!r})"
    print(f"Process exits: {len(exits)}; killed by a runner: "
          f"{sum(e['killed'] for e in exits)}; over 1 s: "
          f"{sum(e['exit_s'] > 1.0 for e in timed)}; worst {worst['exit_s']:.3f} s "
          f"({worst['name']}, run {worst['run']}, from {how}; {worst['workdir']})")
print()
if fails:
    print("| test | failed in runs |")
    print("|:--|:--|")
    for name, rs in sorted(fails.items()):
        print(f"| {name} | {len(rs)} of {n}: {rs} |")
else:
    print("No test failed.")
EOF
)"
echo "$SUMMARY"
[ -n "$OUT" ] && printf '%s\n' "$SUMMARY" > "$OUT"
echo "logs: $WORK" >&2
case "$SUMMARY" in *"No test failed."*) exit 0 ;; *) exit 1 ;; esac
