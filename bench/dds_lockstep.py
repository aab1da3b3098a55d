"""The real suite over DDS in lockstep (sim_node, los_guidance_node, fsmc_controller_node).

Each run starts the three console scripts on a private domain with the paper config and
``scenario.duration`` overridden, waits for sim_node to end the run, then stops the other
two with SIGINT. Timing: the lockstep loop is timed from sim_node's own log lines
("subscribers matched; starting" .. "scenario done"), i.e. without process start-up,
discovery and the 0.5 s settle delay; the process wall time is reported as well. Peak RSS
of every node comes from ``wait4`` (``ru_maxrss``); VmRSS is sampled once a second.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from bench.common import DdsSession, first_time, log_times

DT = 0.01  # s, sim.dt of the paper config
START_TEXT = ("subscribers matched; starting",)
DONE_TEXT = ("scenario done",)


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
    error: str = ""

    @property
    def step_ms(self) -> float | None:
        return None if self.loop_wall is None else self.loop_wall / self.steps * 1e3

    @property
    def rtf(self) -> float | None:
        return None if not self.loop_wall else self.duration / self.loop_wall


def run_suite(workdir: Path, duration: float, law: str = "fsmc", record: Path | None = None,
              name: str = "suite", timeout: float | None = None,
              before_sim: Callable[[DdsSession, dict], int] | None = None) -> SuiteRun:
    """One lockstep run of ``duration`` simulated seconds (optionally recorded).

    ``before_sim(session, params)`` starts more processes (bench/live.py) and returns how
    many more /auv/state readers the sim must wait for."""
    steps = int(round(duration / DT))
    timeout = timeout if timeout is not None else 60.0 + duration * 1.5
    params = {"scenario.duration": float(duration), "controller.law": law}
    with DdsSession(workdir, name) as ses:
        nodes = {}
        if record is not None:
            nodes["recorder"] = ses.node("recorder", params, pre_args=["--out", str(record)])
        extra = before_sim(ses, params) if before_sim is not None else 0
        nodes["guidance"] = ses.node("los_guidance_node", params)
        nodes["controller"] = ses.node("fsmc_controller_node", params)
        nodes["sim"] = ses.node("sim_node", {**params,
                                             "sim.wait_subscribers":
                                                 (3 if record else 2) + extra})
        sim = nodes["sim"]
        finished = ses.wait(sim, timeout)
        if record is not None and finished:
            ses.wait(nodes["recorder"], 15.0)  # ends itself after the final status
        time.sleep(0.2)  # let the last samples settle before SIGINT
        ses.stop()
        lines = log_times(sim.stderr() + sim.stdout(), "sim_node")
        t0, t1 = first_time(lines, *START_TEXT), first_time(lines, *DONE_TEXT)
        ok = finished and sim.rc == 0 and t0 is not None and t1 is not None
        run = SuiteRun(duration, steps, ok, sim.wall,
                       (t1 - t0) if (t0 is not None and t1 is not None) else None)
        for key, p in nodes.items():
            run.rss_mb[key] = p.peak_rss_mb
            run.rss_series[key] = p.rss_samples
            run.cpu_s[key] = p.cpu_s if p.cpu_s is not None else float("nan")
        if not ok:
            run.error = ("sim did not finish in time" if not finished else
                         f"sim rc={sim.rc}") + "\n" + ses.logs()
        return run
