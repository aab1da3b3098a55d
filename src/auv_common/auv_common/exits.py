"""Exit codes of the suite's nodes and tools, by name (ROS-free)."""

from __future__ import annotations

from enum import IntEnum


class Exit(IntEnum):
    OK = 0  # the run ended as asked (duration, mission complete, a stop signal)
    FAILED = 1  # a teardown stall ended by the watchdog, or an unexpected error
    BAD_CONFIG = 2  # a bad parameter, file or argument, named in the one-line message
    ENVELOPE = 3  # the sim ended the run: the vehicle left its envelope (status "envelope: ...")
    WRENCH_TIMEOUT = 4  # lockstep with sim.on_wrench_timeout abort: no wrench in time
