"""Realtime pacing by the wall clock: the steps due at a wall time, late ticks caught up.

ROS-free. A periodic timer that fires late skips the periods it missed (rcl's timers move
their next call forward past now), so a sim that steps once per tick falls behind the wall
clock by every stall of its process. :class:`WallPacer` instead counts the steps due since
the start at the real-time factor and lets a late tick take the ones it owes, at most
``max_burst`` at a time: sim time follows the wall clock through scheduling stalls, and
falls behind only while the machine cannot do the steps at all.
"""

from __future__ import annotations

import math


class WallPacer:
    """Steps due by the wall clock: step k is due at start + k dt / rtf [s]."""

    def __init__(self, dt: float, real_time_factor: float, max_burst: int = 10) -> None:
        self.period = dt / real_time_factor  # s wall per step
        self.max_burst = max_burst
        self.start = math.nan
        self.done = 0  # steps handed out
        self.caught_up = 0  # of them, taken by a late tick beyond its own

    def begin(self, wall: float) -> None:
        """Start the clock at wall time ``wall`` [s] (step 0 is due then)."""
        self.start, self.done, self.caught_up = wall, 0, 0

    def due(self, wall: float) -> int:
        """How many steps to take at wall time ``wall``: those due and not yet taken, at most
        max_burst (0 before the start)."""
        if math.isnan(self.start) or wall < self.start:
            return 0
        owed = int((wall - self.start) / self.period + 1e-9) + 1 - self.done
        n = max(0, min(owed, self.max_burst))
        self.done += n
        self.caught_up += max(0, n - 1)
        return n

    def lag(self, wall: float) -> float:
        """Seconds of wall time the steps taken trail the wall clock (0 when on time)."""
        if math.isnan(self.start):
            return 0.0
        return max(0.0, wall - (self.start + (self.done - 1) * self.period))
