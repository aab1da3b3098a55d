"""A node's health for /diagnostics (ROS-free): levels, thresholds, per-period counters.

Each suite node reports once per ``diagnostics.period`` (wall) a :class:`Health`: the worst
level of its checks with that check's reason, and key-values (docs/diagnostics.md). The
thresholds are the ``diagnostics.*`` parameters of the params file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

OK, WARN, ERROR = 0, 1, 2  # diagnostic_msgs/DiagnosticStatus levels
# What the diagnostics.<measure>_warn / _error parameters limit (auv_common.config)
MEASURES = ("rejected", "stall", "wrench_wait", "envelope", "saturation", "shortfall",
            "dropped")


@dataclass(frozen=True)
class Thresholds:
    """WARN / ERROR limits of one measure: a value at or above ``warn`` is WARN."""

    warn: float
    error: float

    def level(self, value: float) -> int:
        if not math.isfinite(value) or value >= self.error:
            return ERROR
        return WARN if value >= self.warn else OK


def thresholds(cfg: Mapping[str, object], what: str) -> Thresholds:
    """``diagnostics.<what>_warn`` / ``_error`` of a validated config."""
    return Thresholds(float(cfg[f"diagnostics.{what}_warn"]),
                      float(cfg[f"diagnostics.{what}_error"]))


@dataclass
class Health:
    """One report: the worst level found, its reason, and the values shown beside it."""

    level: int = OK
    message: str = "OK"
    values: dict[str, str] = field(default_factory=dict)

    def check(self, level: int, reason: str) -> None:
        """Raise the report to ``level`` with ``reason`` if that is worse than so far."""
        if level > self.level:
            self.level, self.message = level, reason

    def measure(self, key: str, value: float, limits: Thresholds, text: str) -> None:
        """Show ``value`` under ``key`` and check it against ``limits`` (``text``: the
        reason, formatted with the value as ``{v}``)."""
        self.values[key] = f"{value:.6g}"
        self.check(limits.level(value), text.format(v=value))

    def add(self, **values: object) -> None:
        for key, value in values.items():
            self.values[key] = f"{value:.6g}" if isinstance(value, float) else str(value)


class PeriodCounter:
    """Events and their total over the node's life, and how many came since the last report."""

    def __init__(self) -> None:
        self.total = 0
        self._at_report = 0

    def add(self, n: int = 1) -> None:
        self.total += n

    def take(self) -> int:
        """The count since the last take."""
        n, self._at_report = self.total - self._at_report, self.total
        return n


class StepMeter:
    """A node's control steps: rate per wall second between reports, time since the last."""

    def __init__(self, now: float) -> None:
        self.steps = PeriodCounter()
        self.last_step: float | None = None
        self.reported_at = now

    def step(self, now: float) -> None:
        self.steps.add()
        self.last_step = now

    def take(self, now: float) -> tuple[int, float]:
        """(steps, steps per wall second) since the last call."""
        dt, self.reported_at = now - self.reported_at, now
        n = self.steps.take()
        return n, (n / dt if dt > 0.0 else 0.0)

    def idle(self, now: float) -> float:
        """Wall seconds since the last step (0 before the first)."""
        return 0.0 if self.last_step is None else now - self.last_step


class PeakMeter:
    """The largest value seen since the last report."""

    def __init__(self) -> None:
        self.peak = 0.0

    def add(self, value: float) -> None:
        self.peak = max(self.peak, value)

    def take(self) -> float:
        peak, self.peak = self.peak, 0.0
        return peak
