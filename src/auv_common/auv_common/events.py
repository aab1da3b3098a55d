"""Lines on ``/suite/events`` that a program reads back (ROS-free): written and parsed here only."""

from __future__ import annotations

import re
from typing import NamedTuple

SIM = "sim_node"  # the source a sim line starts with (the sim node's name)
_WRENCH_WAIT = re.compile(rf"^{SIM}: wrench wait at t_ns=(\d+) ended after ([0-9.]+) s$")
_PARAMETER = re.compile(r"^(\S+): parameter (\S+) = (.+) from t_ns=(\d+) \(was (.+)\)$")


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


def parameter_change(t_ns: int, name: str, value: object, old: object) -> str:
    """A node's account of a parameter change it applied from the step stamped ``t_ns``
    (the text; :meth:`SuiteNode.event` prefixes the node)."""
    return f"parameter {name} = {value!r} from t_ns={t_ns} (was {old!r})"


class ParameterChange(NamedTuple):
    node: str
    t_ns: int  # the stamp of the first step that used the new value
    name: str
    value: str  # as written (repr)
    old: str


def parse_parameter_change(text: str) -> ParameterChange | None:
    """The change a :func:`parameter_change` line (as received) reports; None for others."""
    m = _PARAMETER.match(text)
    if m is None:
        return None
    return ParameterChange(m.group(1), int(m.group(4)), m.group(2), m.group(3), m.group(5))
