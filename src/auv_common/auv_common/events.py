"""Lines on ``/suite/events`` that a program reads back (ROS-free): written and parsed here only."""

from __future__ import annotations

import re
from typing import NamedTuple

SIM = "sim_node"  # the source a sim line starts with (the sim node's name)
_WRENCH_WAIT = re.compile(rf"^{SIM}: wrench wait at t_ns=(\d+) ended after ([0-9.]+) s$")
_PARAMETER = re.compile(r"^(\S+): parameter (\S+) = (.+) from t_ns=(\d+) \(was (.+)\)$")
_MISSION = re.compile(r"^(\S+): mission (\d+) from t_ns=(\d+): (\d+) waypoints, ([0-9.]+) m;")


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


def mission_taken(no: int, t_ns: int, waypoints: int, length: float, s: float) -> str:
    """The guidance's account of mission ``no`` followed from the step stamped ``t_ns`` (the
    text; :meth:`SuiteNode.event` prefixes the node)."""
    return (f"mission {no} from t_ns={t_ns}: {waypoints} waypoints, {length:.3f} m; "
            f"virtual target at s = {s:.3f} (nearest the vehicle)")


class MissionTaken(NamedTuple):
    node: str
    no: int  # 1, 2, ...: the missions the guidance took, in order
    t_ns: int  # the stamp of the first step that followed it
    waypoints: int
    length: float  # m, to the millimetre as written

    def describes(self, waypoints: int, length: float) -> bool:
        """Whether a path of ``waypoints`` and ``length`` [m] is the one this line reports
        (its length as :func:`mission_taken` writes it)."""
        return waypoints == self.waypoints and f"{length:.3f}" == f"{self.length:.3f}"


def parse_mission_taken(text: str) -> MissionTaken | None:
    """The mission a :func:`mission_taken` line (as received) reports; None for others."""
    m = _MISSION.match(text)
    if m is None:
        return None
    return MissionTaken(m.group(1), int(m.group(2)), int(m.group(3)), int(m.group(4)),
                        float(m.group(5)))
