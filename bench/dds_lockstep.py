"""The real suite over DDS in lockstep (sim_node, los_guidance_node, fsmc_controller_node).

Each run starts the three console scripts on a private domain with the paper config and
``scenario.duration`` overridden, waits for sim_node to end the run, then stops the other
two with SIGINT. Timing: the lockstep loop is timed from sim_node's own log lines
("subscribers matched; starting" .. "scenario done"), i.e. without process start-up,
discovery and the 0.5 s settle delay; the process wall time is reported as well. Peak RSS
of every node comes from ``wait4`` (``ru_maxrss``); VmRSS is sampled once a second. CPU
inside the timed loop: every process's utime + stime from /proc/<pid>/stat, sampled every
50 ms (:class:`CpuSampler`), as cores (CPU s per wall s) between the two log lines.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from auv_common import ros_io
from bench.common import DdsSession, first_time, log, log_lines

DT = 0.01  # s, sim.dt of the paper config
START_TEXT = ("subscribers matched; starting",)
DONE_TEXT = ("scenario done",)
MACHINE = "(machine)"  # key of the whole machine's busy cores in SuiteRun.loop_cores


def _proc_cpu_s(pid: int) -> float | None:
    """utime + stime of a process [s] (None once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _machine_busy_s() -> float:
    """CPU seconds the whole machine spent not idle since boot (/proc/stat)."""
    ticks = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    return (sum(ticks) - ticks[3] - ticks[4]) / os.sysconf("SC_CLK_TCK")


class CpuSampler(threading.Thread):
    """Wall-stamped CPU seconds of every process of a session (and of the machine)."""

    def __init__(self, ses: DdsSession, every: float = 0.05) -> None:
        super().__init__(daemon=True)
        self.ses, self.every = ses, every
        self.samples: list[tuple[float, dict[str, float]]] = []
        self.done = threading.Event()

    def run(self) -> None:
        while not self.done.wait(self.every) and not self.ses.closed:
            cpu = {p.name: _proc_cpu_s(p.pid) for p in list(self.ses.procs)  # no poll():
                   if p.returncode is None}  # the main thread reaps
            cpu[MACHINE] = _machine_busy_s()
            self.samples.append((time.time(), {k: v for k, v in cpu.items() if v is not None}))

    def cores(self, t0: float, t1: float) -> dict[str, float]:
        """CPU s per wall s of each process between wall times t0 and t1."""
        inside = [s for s in self.samples if t0 <= s[0] <= t1]
        if len(inside) < 2:
            return {}
        (ta, a), (tb, b) = inside[0], inside[-1]
        return {k: (b[k] - a[k]) / (tb - ta) for k in b if k in a}


@dataclass
class SuiteRun:
    duration: float  # s simulated
    steps: int
    ok: bool
    process_wall: float  # s, sim_node start to exit
    loop_wall: float | None  # s, first state to "scenario done" (sim log)
    rss_mb: dict[str, float] = field(default_factory=dict)  # peak RSS per node
    rss_series: dict[str, list[tuple[float, int]]] = field(default_factory=dict)
    cpu_s: dict[str, float] = field(default_factory=dict)
    loop_cores: dict[str, float] = field(default_factory=dict)  # process -> CPU s / wall s
    error: str = ""

    @property
    def step_ms(self) -> float | None:
        return None if self.loop_wall is None else self.loop_wall / self.steps * 1e3

    @property
    def rtf(self) -> float | None:
        return None if not self.loop_wall else self.duration / self.loop_wall


def run_suite(workdir: Path, duration: float, law: str = "fsmc", record: Path | None = None,
              name: str = "suite", timeout: float | None = None,
              before_sim: Callable[[DdsSession, dict], int] | None = None,
              params_file: Path | None = None) -> SuiteRun:
    """One lockstep run of ``duration`` simulated seconds (optionally recorded).

    ``before_sim(session, params)`` starts more processes (bench/live.py) and returns how
    many more /auv/state readers the sim must wait for. ``params_file``: another config
    than the paper's (e.g. the REMUS 100 example)."""
    steps = int(round(duration / DT))
    timeout = timeout if timeout is not None else 60.0 + duration * 1.5
    params = {"scenario.duration": float(duration), "controller.law": law}
    with DdsSession(workdir, name) as ses:
        sampler = CpuSampler(ses)
        sampler.start()
        nodes = {}
        if record is not None:
            # it joins /auv/state (letting the sim start) once the loop's writers matched
            nodes["recorder"] = ses.node("recorder", params, pre_args=[
                "--out", str(record), "--wait-for", *ros_io.LOOP_TOPICS])
        extra = before_sim(ses, params) if before_sim is not None else 0
        files = {"params_file": params_file} if params_file is not None else {}
        nodes["guidance"] = ses.node("los_guidance_node", params, **files)
        nodes["controller"] = ses.node("fsmc_controller_node", params, **files)
        nodes["sim"] = ses.node("sim_node", {**params,
                                             "sim.wait_subscribers":
                                                 (3 if record else 2) + extra}, **files)
        sim = nodes["sim"]
        finished = ses.wait(sim, timeout)
        if record is not None and finished:
            ses.wait(nodes["recorder"], 15.0)  # ends itself after the final status
        time.sleep(0.2)  # let the last samples settle before SIGINT
        sampler.done.set()
        ses.stop()
        lines = log_lines(sim.stderr() + sim.stdout(), "sim_node")
        t0, t1 = first_time(lines, *START_TEXT), first_time(lines, *DONE_TEXT)
        ok = finished and sim.rc == 0 and t0 is not None and t1 is not None
        run = SuiteRun(duration, steps, ok, sim.wall,
                       (t1 - t0) if (t0 is not None and t1 is not None) else None)
        if ok:
            run.loop_cores = sampler.cores(t0, t1)
        for key, p in nodes.items():
            run.rss_mb[key] = p.peak_rss_mb
            run.rss_series[key] = p.rss_samples
            run.cpu_s[key] = p.cpu_s if p.cpu_s is not None else float("nan")
        if not ok:
            run.error = ("sim did not finish in time" if not finished else
                         f"sim rc={sim.rc}") + "\n" + ses.logs()
        return run


def interleaved_rtfs(work: Path, pairs: int, duration: float,
                     variants: Mapping[str, Mapping[str, str | None]],
                     detail: Callable[[SuiteRun], str] | None = None,
                     law: str = "fsmc", params_file: Path | None = None,
                     record: bool = True) -> dict[str, list[float]]:
    """Real-time factors of recorded lockstep runs, one of each variant per pair, interleaved.

    ``variants`` maps a name to the environment settings of its runs (None: unset); the
    caller's environment is restored afterwards. Each run is logged (plus ``detail(run)``);
    a failed run raises RuntimeError with its logs. ``law``, ``params_file``: as
    :func:`run_suite`; ``record``: with the recorder (a bag per run)."""
    keys = {k for env in variants.values() for k in env}
    saved = {k: os.environ.get(k) for k in keys}
    rtfs: dict[str, list[float]] = {name: [] for name in variants}
    try:
        for i in range(pairs):
            for name, env in variants.items():
                _set_env({**saved, **env})
                bag = work / f"bag_{name}{i}" if record else None
                run = run_suite(work / f"{name}{i}", duration, record=bag, law=law,
                                params_file=params_file)
                if not run.ok:
                    raise RuntimeError(f"{name} run {i} failed: {run.error[:2000]}")
                rtfs[name].append(run.rtf)
                extra = f", {detail(run)}" if detail is not None else ""
                log(f"{name:8s} run {i}: real-time factor {run.rtf:.2f}{extra}")
    finally:
        _set_env(saved)
    return rtfs


def _set_env(env: Mapping[str, str | None]) -> None:
    for k, v in env.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


def ab_benchmark(argv: list[str] | None, description: str, prefix: str,
                 variants_for: Callable[[Path], Mapping[str, Mapping[str, str | None]]],
                 labels: Mapping[str, str], ratio: tuple[str, str],
                 detail: Callable[[SuiteRun], str] | None = None) -> int:
    """The command line of an interleaved A/B lockstep benchmark (``--pairs``, ``--duration``):
    runs :func:`interleaved_rtfs` and prints each variant's median real-time factor (as
    ``labels`` names it) and the ratio of the medians ``ratio[0] / ratio[1]``. Exit code."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0, help="sim time per run [s]")
    ap.add_argument("--config", type=Path, default=None,
                    help="params file of the runs (default: the paper's)")
    ap.add_argument("--law", default="fsmc", help="controller.law of the runs")
    ap.add_argument("--no-record", action="store_true", help="runs without the recorder")
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix=prefix))
    try:
        rtfs = interleaved_rtfs(work, args.pairs, args.duration, variants_for(work), detail,
                                law=args.law, params_file=args.config,
                                record=not args.no_record)
    except RuntimeError as exc:
        log(str(exc))
        return 1
    med = {k: statistics.median(v) for k, v in rtfs.items()}
    medians = ", ".join(f"{labels[k]} {m:.2f}" for k, m in med.items())
    log(f"median real-time factor: {medians}; ratio {med[ratio[0]] / med[ratio[1]]:.2f}")
    return 0
