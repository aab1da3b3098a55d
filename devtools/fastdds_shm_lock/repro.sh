#!/usr/bin/env bash
# A SIGKILLed node's shared-memory port lock and the slow exits of its peers (docs/reliability.md #18).
# Starts recorder, guidance, controller and sim on a private domain, SIGKILLs the recorder 3 s into
# the run, then SIGINTs the others at once (or after --after S) and prints each one's exit time.
# With --gdb, a process still alive 0.8 s after its SIGINT gets its native stacks and the owner of
# every pthread mutex it waits on written to OUT/gdb_PID.txt (TIDs to compare with OUT/killed.txt).
# usage: devtools/fastdds_shm_lock/repro.sh [--trials N] [--after S] [--gdb] [--out DIR]
#        FASTDDS_BUILTIN_TRANSPORTS=UDPv4 devtools/fastdds_shm_lock/repro.sh ...  (no SHM: the control)
set -uo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
B="$ROOT/.venv/bin"
CFG="$ROOT/src/auv_bringup/config/paper_scenario.yaml"
TRIALS=1; AFTER=0; GDB=0; OUT="$(mktemp -d /tmp/auv_shm_lock.XXXXXX)"
while [ $# -gt 0 ]; do
  case "$1" in
    --trials) TRIALS="$2"; shift 2 ;;
    --after) AFTER="$2"; shift 2 ;;
    --gdb) GDB=1; shift ;;
    --out) OUT="$2"; shift 2 ;;
    *) echo "repro.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -x "$B/sim_node" ] || { echo "repro.sh: run scripts/setup_venv.sh first" >&2; exit 2; }
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-199}" AUV_TEARDOWN_WATCHDOG=0
RA=(--ros-args --params-file "$CFG" -p scenario.duration:=1000.0)
for trial in $(seq "$TRIALS"); do
  D="$OUT/trial$trial"; mkdir -p "$D"
  "$B/recorder" --out "$D/bag" --wait-for /clock /cmd/wrench /controller/gains /guidance/los \
      /guidance/reference /guidance/feedforward /guidance/frenet_error /guidance/virtual_target \
      "${RA[@]}" >"$D/recorder.log" 2>&1 & REC=$!
  "$B/los_guidance_node" "${RA[@]}" >"$D/guidance.log" 2>&1 & GUI=$!
  "$B/fsmc_controller_node" "${RA[@]}" >"$D/controller.log" 2>&1 & CTL=$!
  "$B/sim_node" "${RA[@]}" -p sim.wait_subscribers:=3 >"$D/sim.log" 2>&1 & SIM=$!
  for _ in $(seq 600); do grep -q "subscribers matched; starting" "$D/sim.log" && break; sleep 0.1; done
  sleep 3
  for t in /proc/$REC/task/*; do echo "${t##*/} $(cat "$t/comm")"; done > "$D/killed.txt"
  kill -KILL $REC; wait $REC 2>/dev/null
  sleep "$AFTER"
  t0=$(date +%s.%N)
  kill -INT $GUI $CTL $SIM
  if [ $GDB = 1 ]; then
    sleep 0.8
    for p in $GUI $CTL $SIM; do
      kill -0 $p 2>/dev/null || continue
      cp /proc/$p/maps "$D/maps_$p.txt"
      gdb -p $p -batch -ex "source $HERE/mutex_owners.py" -ex "thread apply all bt 30" \
          > "$D/gdb_$p.txt" 2>&1
    done
  fi
  worst=0
  for p in $GUI $CTL $SIM; do
    while kill -0 $p 2>/dev/null; do sleep 0.02; done
    worst=$(echo "$(date +%s.%N) - $t0" | bc)
  done
  "$B/fastdds" shm clean >/dev/null 2>&1
  printf 'trial %s: the last of guidance, controller, sim exited %.2f s after SIGINT%s\n' \
      "$trial" "$worst" "$([ $GDB = 1 ] && echo ' (gdb pauses included)')"
done
echo "logs: $OUT"
