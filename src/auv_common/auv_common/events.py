"""Lines on ``/suite/events`` that a program reads back (ROS-free): written and parsed here only."""

from __future__ import annotations

import re

SIM = "sim_node"  # the source a sim line starts with (the sim node's name)
_WRENCH_WAIT = re.compile(rf"^{SIM}: wrench wait at t_ns=(\d+) ended after ([0-9.]+) s$")


def line(source: str, text: str) -> str:
    """One ``/suite/events`` line: the node it comes from, then what happened."""
    return f"{source}: {text}"


def wrench_wait(t_ns: int, waited: float) -> str:
    """The sim's own account of a wrench wait it warned about, as the line it publishes:
    ``waited`` s of wall time from the step's first publish."""
    return line(SIM, f"wrench wait at t_ns={t_ns} ended after {waited:.3f} s")


def parse_wrench_wait(text: str) -> tuple[int, float] | None:
    """(t_ns, waited s) of a line :func:`wrench_wait` wrote, as received; None for any other."""
    m = _WRENCH_WAIT.match(text)
    return None if m is None else (int(m.group(1)), float(m.group(2)))
