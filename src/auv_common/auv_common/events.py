"""Lines on ``/suite/events`` that a program reads back (ROS-free): written and parsed here only."""

from __future__ import annotations

import re

_WRENCH_WAIT = re.compile(r"^sim_node: wrench wait at t_ns=(\d+) ended after ([0-9.]+) s$")


def wrench_wait(t_ns: int, waited: float) -> str:
    """The sim's own account of a wrench wait it warned about; ``waited`` s of wall time from
    the step's first publish. ``SimNode.event`` prefixes it with ``sim_node: ``."""
    return f"wrench wait at t_ns={t_ns} ended after {waited:.3f} s"


def parse_wrench_wait(line: str) -> tuple[int, float] | None:
    """(t_ns, waited s) of a line :func:`wrench_wait` wrote, as received; None for any other."""
    m = _WRENCH_WAIT.match(line)
    return None if m is None else (int(m.group(1)), float(m.group(2)))
