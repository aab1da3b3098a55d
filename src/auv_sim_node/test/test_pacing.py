"""The realtime pacer against the wall clock, stalls included."""

from __future__ import annotations

import pytest

from auv_sim_node.pacing import WallPacer


def _run(ticks, dt=0.01, rtf=1.0, max_burst=10):
    p = WallPacer(dt, rtf, max_burst)
    p.begin(ticks[0])
    return p, [p.due(t) for t in ticks]


def test_on_time_ticks_take_one_step_each():
    ticks = [i * 0.01 + 1e-4 for i in range(500)]
    p, steps = _run(ticks)
    assert steps == [1] * 500 and p.caught_up == 0


def test_a_stalled_process_catches_up_and_tracks_the_wall_clock():
    """A timer that fires late skips the periods it missed: ticks at 10 ms with a 150 ms
    stall every second. Stepping once per tick would lose 14 steps a second; the pacer
    takes them on the late ticks, so after 5 s wall the sim has done 5 s of steps."""
    ticks, t = [], 0.0
    while t < 5.0:
        ticks.append(t)
        t += 0.15 if len(ticks) % 100 == 0 else 0.01
    p, steps = _run(ticks)
    assert sum(steps) == int(round(ticks[-1] / 0.01)) + 1
    assert max(steps) <= 10 and p.caught_up > 0
    assert p.lag(ticks[-1]) == pytest.approx(0.0, abs=1e-9)
    assert len(ticks) < sum(steps)  # the old one-step-per-tick pacing fell behind here


def test_bursts_are_bounded_and_a_long_stall_is_paid_back_over_ticks():
    p = WallPacer(0.01, 1.0, max_burst=10)
    p.begin(0.0)
    assert p.due(0.0) == 1
    assert p.due(1.0) == 10  # 100 steps owed after a 1 s stall: 10 now
    assert p.lag(1.0) == pytest.approx(0.9)
    taken = sum(p.due(1.0 + 0.01 * i) for i in range(1, 12))
    assert taken == 112 - 11 and p.lag(1.11) == pytest.approx(0.0, abs=1e-9)  # 112 due by 1.11 s


def test_real_time_factor_scales_the_period_and_nothing_is_due_before_the_start():
    p = WallPacer(0.01, 4.0)
    assert p.due(5.0) == 0
    p.begin(5.0)
    assert p.due(4.9) == 0
    assert p.due(5.0) == 1 and p.due(5.0025) == 1 and p.due(5.01) == 3  # steps 2, 3, 4
