"""Scalar helpers every model shares: the one angle wrap, sinc, clip and sign of the suite.

ROS-free, plain floats and ``math``: the nodes call these as Python and the compiled closed
loop (auv_evaluation.compiled) compiles the same functions, so both compute the same bits.
"""

from __future__ import annotations

import math

PI = math.pi
TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """``a`` wrapped to (-pi, pi]."""
    r = (a + PI) % TWO_PI  # Python's float %: fmod moved into [0, 2 pi)
    if r <= 0.0:
        r += TWO_PI
    return r - PI


def sinc(a: float) -> float:
    """sin(a) / a, with its series 1 - a^2/6 for |a| < 1e-4 (no division by ~0)."""
    return 1.0 - a * a / 6.0 if abs(a) < 1e-4 else math.sin(a) / a


def clip(x: float, lo: float, hi: float) -> float:
    """``x`` limited to [lo, hi] (NaN gives hi)."""
    x = x if x < hi else hi
    return x if x > lo else lo


def sgn(x: float) -> float:
    """Sign of x with sgn(0) = 0."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)
