"""Back-to-back runs on one ROS domain: how long the sim waits for its subscribers.

usage: .venv/bin/python devtools/back_to_back.py [--runs N] [--domain D] [--rotate]
           [--profile [LABEL=]FILE ...] [--pattern abb] [--env NAME=VALUE ...]
           [--out DIR] [--timeout S] [--json FILE]

Runs ``scripts/run_nodes.sh --duration 1 --record DIR`` N times, each right after the last
ended, all on one ROS_DOMAIN_ID (``--rotate``: D, D+1, ... 160 in turn, the control), and
prints per run, from the wall stamps of the ROS console log lines:

- sim: the sim's wait from its ``ready`` line to ``subscribers matched`` (issue 24 item 7's
  measure; it includes the sim's own 0.5 s settle and the start-up of the nodes started after
  it: the recorder, slowest to import, is its last subscriber);
- last: the same ``subscribers matched`` counted from the ``ready`` of the run's last node, i.e.
  what is left once every process is up: discovery and the 0.5 s settle;
- recorder / scene: each one's wait from its own ``ready`` to having matched the writers it
  waits for before it subscribes to the state;

then per variant the median, the maximum and how many runs waited over 2 s.

``--profile FILE`` runs the nodes with that Fast DDS profile (FASTRTPS_DEFAULT_PROFILES_FILE,
which takes precedence over the suite's own), e.g. the suite's ``fastdds_profile.xml`` of an
older commit; ``suite`` is the suite's own (the default). Given more than once (``--profile
before=OLD.xml --profile after=suite``), the runs take them in turn (``--pattern abb``: one run
of the first to two of the second), so that load or code that changes during the measurement
falls on every variant alike. The domains are ``flock``-ed like the test suite's
(devtools/processes.py), so a second measurement cannot share one; 150-160 only (the test
suite takes 10-100, run_nodes.sh's default is 42). docs/reliability.md #37.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from devtools.processes import DomainPool, first_time, log_lines  # noqa: E402

DOMAINS = (150, 160)
SLOW = 2.0  # s: a run whose sim waited longer than this is a slow start
# (node, the line its discovery wait ends with), each measured from the node's own "ready"
WAITS = (("sim_node", "subscribers matched"),
         ("recorder", "writers matched on every --wait-for topic"),
         ("scene_node", "writer matched; subscribing"))
NODES = ("sim_node", "recorder", "scene_node", "los_guidance_node", "fsmc_controller_node")


def one_run(k: int, domain: int, out: Path, env: dict[str, str], timeout: float) -> dict:
    run_dir = out / f"run{k:03d}"
    run_dir.mkdir(parents=True, exist_ok=True)
    log = run_dir / "run_nodes.log"
    argv = [str(ROOT / "scripts" / "run_nodes.sh"), "--duration", "1",
            "--record", str(run_dir / "bag")]
    t0 = time.time()
    with open(log, "wb") as fh:
        proc = subprocess.Popen(argv, stdout=fh, stderr=subprocess.STDOUT, start_new_session=True,
                                env={**env, "ROS_DOMAIN_ID": str(domain)})
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                rc = proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                rc = proc.wait()
    t1 = time.time()
    text = log.read_text(errors="replace")
    lines = [(node, t, m) for node in NODES for t, m in log_lines(text, node)]
    row: dict = {"run": k, "domain": domain, "rc": rc, "start": t0, "end": t1}
    for node, needle in WAITS:
        mine = lines_of(lines, node)
        ready, done = first_time(mine, "ready ("), first_time(mine, needle)
        row[node] = None if ready is None or done is None else done - ready
    # the same wait counted from the moment the run's last node was up: what is left is
    # discovery (and the sim's 0.5 s settle), not the start-up of a slow process
    readies = [first_time(lines_of(lines, node), "ready (") for node in NODES]
    matched = first_time(lines_of(lines, "sim_node"), WAITS[0][1])
    row["after_last_ready"] = (None if matched is None or None in readies
                               else matched - max(readies))
    return row


def lines_of(lines: list[tuple[str, float, str]], node: str) -> list[tuple[float, str]]:
    return [(t, m) for n, t, m in lines if n == node]


def fmt(x: float | None) -> str:
    return "   -  " if x is None else f"{x:6.2f}"


def stats(values: list[float]) -> str:
    q = sorted(values)
    if not q:
        return "none measured"
    return (f"median {statistics.median(q):.2f} s, max {q[-1]:.2f} s, "
            f"over {SLOW:g} s: {sum(v > SLOW for v in q)} of {len(q)}")


def summary(rows: list[dict], label: str) -> str:
    waits = [r["sim_node"] for r in rows if r["sim_node"] is not None]
    late = [r["after_last_ready"] for r in rows if r["after_last_ready"] is not None]
    if not waits:
        return f"{label}: {len(rows)} runs, no sim wait measured"
    missing = len(rows) - len(waits)
    return (f"{label}: {len(rows)} runs; sim 'ready' -> 'subscribers matched': {stats(waits)}; "
            f"from the last node's 'ready': {stats(late)}"
            + (f"; {missing} runs without the line" if missing else "")
            + f"; rc != 0: {sum(r['rc'] != 0 for r in rows)}")


def parse_variants(items: list[str]) -> list[tuple[str, Path | None]]:
    """``[LABEL=]FILE`` or ``[LABEL=]suite`` -> (label, profile file or None: the suite's)."""
    out = []
    for i, item in enumerate(items or ["suite"]):
        label, _, path = item.rpartition("=")
        label = label or (path if path == "suite" else f"profile{i}")
        out.append((label, None if path == "suite" else Path(path).resolve()))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=100, help="runs in all (every variant together)")
    ap.add_argument("--domain", type=int, default=DOMAINS[0])
    ap.add_argument("--rotate", action="store_true",
                    help="change the domain between runs (D, D+1, ... up to 160), the control")
    ap.add_argument("--out", type=Path, default=None, help="folder for the runs' logs and bags")
    ap.add_argument("--profile", action="append", default=[], metavar="[LABEL=]FILE",
                    help="Fast DDS profile for the nodes (FASTRTPS_DEFAULT_PROFILES_FILE); "
                         "'suite': the suite's own (the default); more than once: in turn")
    ap.add_argument("--pattern", default=None,
                    help="order of the variants, repeated: 'ab' (default), 'abb', ...")
    ap.add_argument("--env", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--timeout", type=float, default=60.0, help="s per run before it is stopped")
    ap.add_argument("--json", type=Path, default=None, help="write the rows to this file")
    args = ap.parse_args()
    lo, hi = DOMAINS
    if not lo <= args.domain <= hi:
        ap.error(f"--domain must be in {lo}..{hi}")
    variants = parse_variants(args.profile)
    pattern = [ord(c) - ord("a") for c in (args.pattern or "abcdefgh"[:len(variants)])]
    if not pattern or any(not 0 <= i < len(variants) for i in pattern):
        ap.error(f"--pattern must use the letters a..{chr(ord('a') + len(variants) - 1)}")
    domains = list(range(args.domain, hi + 1)) if args.rotate else [args.domain]
    held = []
    for d in domains:  # lock each domain of the measurement, as the test suite's pool does
        pool = DomainPool(d, d)
        try:
            pool.acquire()
        except RuntimeError:
            print(f"domain {d} is locked by another measurement or test", file=sys.stderr)
            return 2
        held.append(pool)
    out = args.out or Path(f"/tmp/auv_back_to_back.{os.getpid()}")
    if (out / "run000").exists():  # the recorder would refuse every bag folder that exists
        ap.error(f"{out} holds runs of an earlier measurement already")
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)  # the suite's profile unless a variant says
    for item in args.env:
        name, _, value = item.partition("=")
        env[name] = value
    setting = {k: env[k] for k in ("FASTDDS_BUILTIN_TRANSPORTS", "ROS_AUTOMATIC_DISCOVERY_RANGE",
                                   "ROS_STATIC_PEERS", "ROS_LOCALHOST_ONLY") if env.get(k)}
    where = f"rotating {domains[0]}..{domains[-1]}" if args.rotate else str(domains[0])
    print(f"{args.runs} runs of run_nodes.sh --duration 1 --record, one after the other, domain "
          f"{where}; {setting or 'default transports and discovery'}; logs in {out}")
    for label, path in variants:
        print(f"  {label}: {path or 'the suite profile'}")
    print(" run  variant      dom  rc  gap[s]  sim[s]  last[s]  recorder[s]  scene[s]"
          "   (sim, recorder, scene: from the node's own 'ready'; last: sim from the last"
          " node's 'ready')", flush=True)
    rows: list[dict] = []
    for k in range(args.runs):
        label, path = variants[pattern[k % len(pattern)]]
        run_env = dict(env)
        if path is not None:
            run_env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(path)
        row = one_run(k, domains[k % len(domains)], out, run_env, args.timeout)
        row["variant"] = label
        row["gap"] = row["start"] - rows[-1]["end"] if rows else None
        rows.append(row)
        flag = "  SLOW" if row["sim_node"] is not None and row["sim_node"] > SLOW else ""
        print(f"{k:4d}  {label:11s} {row['domain']:4d} {row['rc']:3d}  {fmt(row['gap'])}  "
              f"{fmt(row['sim_node'])}  {fmt(row['after_last_ready'])}      {fmt(row['recorder'])}"
              f"    {fmt(row['scene_node'])}{flag}", flush=True)
    for label, _ in variants:
        print(summary([r for r in rows if r["variant"] == label], label), flush=True)
    if args.json:
        args.json.write_text(json.dumps({"setting": setting, "rows": rows,
                                         "variants": {lb: str(p) for lb, p in variants}}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
