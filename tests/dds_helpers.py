"""Helpers for the DDS integration tests: the suite's one process runner, suite runs, bags.

Processes are started, watched and stopped by :mod:`devtools.processes` (shared with the
benchmarks and the stress scripts; the lessons about hangs and timing live there).
:class:`DdsRunner` adds what only the tests need: a snapshot of a process's children, to
check that nothing a script started outlives it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

import psutil

from devtools.processes import (  # noqa: F401  (re-exported for the tests)
    CONFIG,
    PROBE_SRC,
    PYTHON,
    ROOT,
    VENV_BIN,
    Proc,
    ProcessRunner,
    ros_args,
)

RUN_NODES = ROOT / "scripts" / "run_nodes.sh"
STATE_TOPIC = "/auv/state"
WRENCH_TOPIC = "/cmd/wrench"
CLOCK_TOPIC = "/clock"
GAINS_TOPIC = "/controller/gains"
GUIDANCE_TOPICS = ("/guidance/los", "/guidance/reference", "/guidance/feedforward",
                   "/guidance/frenet_error", "/guidance/virtual_target")
STATE_COLUMNS = ("x", "z", "theta", "u", "w", "q")
SCENE_TOPICS = ("/scene/path", "/scene/markers", "/scene/errors")


def recorder_args(bag: Path, extra: Iterable[str] = ()) -> list[str]:
    """``--out BAG --wait-for ...``: the recorder joins the state last, after the writers of the
    sim, guidance and controller (and ``extra``) matched, so a lockstep sim that counts it among
    its subscribers cannot start before the recorder can see the whole run."""
    return ["--out", str(bag), "--wait-for", CLOCK_TOPIC, WRENCH_TOPIC, GAINS_TOPIC,
            *GUIDANCE_TOPICS, *extra]


class DdsRunner(ProcessRunner):
    """A :class:`ProcessRunner` that can also snapshot the children of its processes."""

    def __init__(self, workdir: Path, domain: int | None = None) -> None:
        super().__init__(workdir, domain)
        self.children: dict[int, list[psutil.Process]] = {}

    def snapshot_children(self, procs: Iterable[Proc]) -> None:
        for p in procs:
            try:
                self.children[p.pid] = psutil.Process(p.pid).children(recursive=True)
            except psutil.Error:
                self.children[p.pid] = []

    def children_alive(self, procs: Iterable[Proc] | None = None) -> list[int]:
        """Pids of snapshotted children still alive (zombies count as gone)."""
        alive = []
        for p in (self.procs if procs is None else procs):
            for c in self.children.get(p.pid, []):
                try:
                    if c.is_running() and c.status() != psutil.STATUS_ZOMBIE:
                        alive.append(c.pid)
                except psutil.Error:
                    continue
        return alive


# ------------------------------------------------------------------ suite runs


@dataclass
class LockstepRun:
    bag: Path
    procs: dict[str, Proc]
    sim_wall: float  # s, sim process start to exit
    logs: str = ""


def run_lockstep(runner: DdsRunner, bag: Path, params: Mapping[str, object],
                 timeout: float = 180.0) -> LockstepRun:
    """Recorder + guidance + controller + sim (waiting for 3 subscribers) to the duration.

    Asserts that the sim and recorder exit 0 by themselves; stops guidance and controller.
    """
    params = dict(params)
    rec = runner.node("recorder", params, pre_args=recorder_args(bag))
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    procs = {"recorder": rec, "guidance": gui, "controller": ctl, "sim": sim}
    try:
        assert runner.wait(sim, timeout), f"sim did not finish in {timeout} s\n{runner.logs()}"
        assert sim.rc == 0, f"sim exited {sim.rc}\n{runner.logs()}"
        assert runner.wait(rec, 10.0), f"recorder did not end after the sim\n{runner.logs()}"
        assert rec.rc == 0, f"recorder exited {rec.rc}\n{runner.logs()}"
        for p in (gui, ctl):
            assert p.running, f"{p.name} ended before SIGINT\n{runner.logs()}"
    finally:
        runner.stop([gui, ctl, rec, sim])
    for p in (gui, ctl):
        assert not p.killed and p.rc == 0, f"{p.name} did not stop on SIGINT\n{runner.logs()}"
    crashed = [p.name for p in procs.values() if "Traceback" in p.stderr()]
    assert not crashed, f"tracebacks in the stderr of {crashed}\n{runner.logs(tail=60)}"
    return LockstepRun(bag, procs, sim.wall, runner.logs())


# ------------------------------------------------------------------ bags


def mcap_file(bag: Path) -> Path:
    files = sorted(Path(bag).glob("*.mcap"))
    assert len(files) == 1, f"{bag}: expected one .mcap file, found {files}"
    return files[0]


def read_mcap(bag: Path) -> dict[str, list[tuple[int, object]]]:
    """topic -> [(log_time_ns, decoded message)] via the mcap package and mcap_ros2."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list[tuple[int, object]]] = {}
    with open(mcap_file(bag), "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


def logged_resends(log: str) -> int:
    """How often the sim re-sent its first state before the loop answered it, by its own log
    line (docs/reliability.md #21); 0 when it did not."""
    m = re.search(r"and (\d+) re-sends of its state", log)
    return int(m.group(1)) if m else 0


def missing_steps(contents, n: int, topics: Iterable[str], dt_ns: int = 10_000_000
                  ) -> dict[str, str]:
    """topic -> 'k missing: first indices' for each topic lacking one of the n steps."""
    out = {}
    for topic in topics:
        have = {k // dt_ns for k in contents.rows.get(topic, {})}
        miss = sorted(set(range(n)) - have)
        if miss:
            out[topic] = f"{len(miss)} missing, steps {miss[:12]}{' ...' if len(miss) > 12 else ''}"
    return out


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def odom_state(m) -> tuple[float, ...]:
    p, o, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    return (p.x, p.z, 2.0 * math.atan2(o.y, o.w), tw.linear.x, tw.linear.z, tw.angular.y)
