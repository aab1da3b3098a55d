"""Exit-path stress: start and stop every suite executable many times; report exit times.

usage: .venv/bin/python scripts/stress_exits.py [--trials N] [--load] [--out DIR] [--md FILE]

Three exit paths per executable, each timed from what the process itself showed:
- final status: from the node's own log line (sim "scenario done", recorder "bag closed",
  auv-replay "replay done") to the moment the runner reaped it;
- SIGINT and SIGTERM: from the signal to the reap.

One trial is one lockstep run (recorder, guidance, controller, sim on a private domain):
even trials run to their end (sim and recorder exit by themselves; guidance and controller
get SIGINT or SIGTERM), odd trials are signalled mid-run (every process gets SIGINT or
SIGTERM once the sim has logged that it started). Each trial is followed by one auv-replay of
the first trial's bag, run to its end or signalled mid-replay. ``--load`` keeps every core busy
with spinning processes for the whole run. A process not gone ``HANG_AFTER`` s after it
should have exited is a hang: its Python and native stacks are saved, then it is killed.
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

from devtools.processes import PYTHON, Proc, ProcessRunner  # noqa: E402

HANG_AFTER = 5.0  # s past the expected exit: a hang (stacks saved, then killed)
EXIT_BOUND = 1.0  # s: the requirement each exit is checked against
NODES = ("sim_node", "los_guidance_node", "fsmc_controller_node", "recorder")
FINAL_LINE = {"sim_node": "scenario done", "recorder": "bag closed", "auv-replay": "replay done"}
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Results:
    def __init__(self) -> None:
        self.exits: dict[tuple[str, str], list[float]] = {}
        self.hangs: list[dict] = []
        self.failures: list[str] = []
        self.starts: dict[str, int] = {}

    def add(self, exe: str, path: str, seconds: float | None) -> None:
        if seconds is not None:
            self.exits.setdefault((exe, path), []).append(seconds)


def _busy_load(n: int) -> list[subprocess.Popen]:
    code = "while True: pass"
    return [subprocess.Popen([sys.executable, "-c", code]) for _ in range(n)]


def _settle(runner: ProcessRunner, procs: list[Proc], expect: float, res: Results,
            trial: str) -> None:
    """Wait for procs to exit; a proc still alive HANG_AFTER s later is a hang."""
    if runner.wait(procs, expect + HANG_AFTER):
        return
    for p in procs:
        if p.running:
            stacks = runner.dump_stacks(p)
            res.hangs.append({"trial": trial, "exe": p.name, "pid": p.pid,
                              "log": p.stderr()[-3000:], "stacks": stacks})
            print(f"  HANG: {trial} {p.name} (pid {p.pid})", flush=True)
    runner.stop(procs, grace=1.0)


def _abandon(runner: ProcessRunner, procs: list[Proc], res: Results, trial: str) -> None:
    """A trial that went wrong before its exits: SIGINT everything, hangs still count."""
    for p in procs:
        if p.running:
            runner.signal(p, signal.SIGINT, group=False)
    _settle(runner, procs, EXIT_BOUND, res, trial)


def _record(res: Results, p: Proc, path: str, trial: str) -> None:
    res.starts[p.name] = res.starts.get(p.name, 0) + 1
    if path == "final status":
        took = p.exit_after_log(FINAL_LINE[p.name])
    else:
        took = p.exit_after_signal
    if p.killed:
        return  # counted as a hang already
    if p.returncode not in (0, 130) or took is None:
        res.failures.append(f"{trial} {p.name} ({path}): rc={p.returncode}, exit time {took}; "
                            + p.stderr()[-600:].replace("\n", " | "))
        return
    res.add(p.name, path, took)


def node_trial(workdir: Path, i: int, res: Results, duration: float) -> Path | None:
    """One lockstep run; returns the bag when the run ended by itself."""
    complete = i % 2 == 0
    sig = SIGNALS[(i // 2) % 2]
    bag = workdir / f"bag{i}"
    params = {"scenario.duration": duration if complete else 1000.0}
    with ProcessRunner(workdir / f"t{i}") as runner:
        (runner.workdir / "domain").write_text(f"{runner.domain}\n")
        rec = runner.node("recorder", params, pre_args=["--out", str(bag)])
        gui = runner.node("los_guidance_node", params)
        ctl = runner.node("fsmc_controller_node", params)
        sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
        procs = [sim, gui, ctl, rec]
        name = f"trial {i} ({'to the end' if complete else signal.Signals(sig).name})"
        if complete:
            if not runner.wait(sim, 120.0):
                res.failures.append(f"{name}: sim did not finish in 120 s\n{runner.logs()}")
                _abandon(runner, procs, res, name)
                return None
            _settle(runner, [rec], 1.0, res, name)
            for p in (gui, ctl):
                runner.signal(p, sig, group=False)
            _settle(runner, [gui, ctl], EXIT_BOUND, res, name)
            for p in (sim, rec):
                _record(res, p, "final status", name)
            t_done = sim.log_time("scenario done")
            if t_done is not None and rec.t_end_wall is not None and not rec.killed:
                res.add("recorder", "run end (sim's final status)", rec.t_end_wall - t_done)
            for p in (gui, ctl):
                _record(res, p, signal.Signals(sig).name, name)
        else:
            if not runner.wait_for_text(sim, "subscribers matched; starting", 120.0):
                res.failures.append(f"{name}: the run did not start\n{runner.logs()}")
                _abandon(runner, procs, res, name)
                return None
            time.sleep(0.3)  # mid-run: some steps done (any moment is a valid stop)
            for p in procs:
                runner.signal(p, sig, group=False)
            _settle(runner, procs, EXIT_BOUND, res, name)
            for p in procs:
                _record(res, p, signal.Signals(sig).name, name)
        left = runner.close()
        if left:
            res.failures.append(f"{name}: leftovers {left}")
    return bag if complete else None


def replay_trial(workdir: Path, i: int, bag: Path, res: Results) -> None:
    mode = ("final status", "SIGINT", "SIGTERM")[i % 3]
    with ProcessRunner(workdir / f"r{i}") as runner:
        exe = str(ROOT / ".venv" / "bin" / "auv-replay")
        rate = "4.0" if mode == "final status" else "0.5"  # signals land mid-replay
        p = runner.start("auv-replay", [exe, str(bag), "--rate", rate])
        name = f"replay {i} ({mode})"
        if mode == "final status":
            _settle(runner, [p], 60.0, res, name)
        else:
            if not runner.wait_for_text(p, "replaying", 60.0):
                res.failures.append(f"{name}: did not start\n{runner.logs()}")
            time.sleep(0.2)
            runner.signal(p, SIGNALS[i % 3 - 1], group=False)
            _settle(runner, [p], EXIT_BOUND, res, name)
        _record(res, p, mode, name)
        runner.close()


def summary(res: Results, meta: dict) -> str:
    lines = [f"Exit-path stress: {meta['trials']} lockstep trials + {meta['trials']} replays, "
             f"{'both cores loaded' if meta['load'] else 'idle cores'}, {meta['wall']:.0f} s; "
             f"load average at the end {meta['loadavg']}.", "",
             "| executable | exit path | n | median [s] | p99 [s] | max [s] | > 1 s |",
             "|:--|:--|--:|--:|--:|--:|--:|"]
    for (exe, path), xs in sorted(res.exits.items()):
        xs_sorted = sorted(xs)
        p99 = xs_sorted[min(len(xs) - 1, int(0.99 * len(xs)))]
        over = sum(1 for x in xs if x > EXIT_BOUND)
        lines.append(f"| {exe} | {path} | {len(xs)} | {statistics.median(xs):.3f} | "
                     f"{p99:.3f} | {max(xs):.3f} | {over} |")
    lines += ["", "Starts per executable: " + ", ".join(
        f"{k} {v}" for k, v in sorted(res.starts.items())),
        f"Hangs: {len(res.hangs)}; other failures: {len(res.failures)}."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200, help="lockstep trials (and replays)")
    ap.add_argument("--duration", type=float, default=0.5, help="sim time of a full run [s]")
    ap.add_argument("--load", action="store_true", help="keep every core busy meanwhile")
    ap.add_argument("--out", type=Path, default=None, help="work folder (default: a temp one)")
    ap.add_argument("--md", type=Path, default=None, help="write the summary table here too")
    args = ap.parse_args(argv)
    workdir = args.out or Path(subprocess.check_output(["mktemp", "-d"], text=True).strip())
    workdir.mkdir(parents=True, exist_ok=True)
    if not PYTHON.exists():
        print("stress_exits: .venv missing; run ./scripts/test.sh once first", file=sys.stderr)
        return 2
    hogs = _busy_load(os.cpu_count() or 2) if args.load else []
    res = Results()
    t0 = time.monotonic()
    try:
        replay_bag = node_trial(workdir, -2, Results(), 10.0)  # a source bag, not counted
        if replay_bag is None:
            print("stress_exits: could not record the replay source bag", file=sys.stderr)
            return 2
        for i in range(args.trials):
            node_trial(workdir, i, res, args.duration)
            replay_trial(workdir, i, replay_bag, res)
            if (i + 1) % 10 == 0:
                worst = max((max(v) for v in res.exits.values()), default=float("nan"))
                print(f"{i + 1}/{args.trials} trials, {time.monotonic() - t0:.0f} s, "
                      f"hangs {len(res.hangs)}, failures {len(res.failures)}, "
                      f"worst exit {worst:.3f} s", flush=True)
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    meta = {"trials": args.trials, "load": args.load, "wall": time.monotonic() - t0,
            "loadavg": " ".join(f"{x:.2f}" for x in os.getloadavg())}
    text = summary(res, meta)
    print(text)
    for f in res.failures:
        print(f"FAILURE: {f}")
    for h in res.hangs:
        print(f"HANG {h['trial']} {h['exe']}:\n{h['stacks']}")
    data = {"meta": meta, "exits": {f"{e} | {p}": v for (e, p), v in res.exits.items()},
            "hangs": res.hangs, "failures": res.failures, "starts": res.starts}
    (workdir / "stress_exits.json").write_text(json.dumps(data, indent=1))
    if args.md:
        args.md.write_text(text + "\n")
    print(f"raw data: {workdir / 'stress_exits.json'}")
    slow = sum(1 for v in res.exits.values() for x in v if x > EXIT_BOUND)
    return 1 if res.hangs or res.failures or slow else 0


if __name__ == "__main__":
    sys.exit(main())
