"""Single-input fuzzy gain tuner of the paper's Figs. 2–4 and eq. (29).

Five Gaussian input sets NB, NM, ZO, PM, PB centred at -1, -0.5, 0, 0.5, 1 on the
normalised input, singleton outputs -1, -0.5, 0, 0.5, 1 (Table 1), rules
Ri: IF input is Xi THEN output is Xi, centre-of-area defuzzification
(the weighted average of the singletons). ROS-free, plain floats.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from auv_common.numerics import clip

CENTRES = (-1.0, -0.5, 0.0, 0.5, 1.0)  # NB, NM, ZO, PM, PB
SINGLETONS = (-1.0, -0.5, 0.0, 0.5, 1.0)  # Table 1
RULES = tuple(zip(CENTRES, SINGLETONS))  # Ri: IF input is Xi THEN output is Xi


def gaussian(x: float, centre: float, width: float) -> float:
    """Gaussian membership exp(-(x - c)^2 / (2 width^2))."""
    d = (x - centre) / width
    return math.exp(-0.5 * d * d)


def infer(x: float, width: float) -> float:
    """Crisp output in [-1, 1] for a normalised input x (clipped to the universe [-1, 1]).

    The centre of area of the singletons of :data:`RULES` (Table 1: each the centre of its
    set, 0.5 j for j = -2..2), each weighted by its set's membership at x. The memberships
    are taken relative to ZO's: mu_j / mu_0 = exp(a (x^2 - (x - c_j)^2)) = F^j K_j with
    F = exp(a x), K_j = exp(-a j^2 / 4) and a = 1 / (2 width^2), so one exponential of x
    replaces five (K_j are constants of the width). F^2 <= exp(2 a) stays finite for
    width >= 0.05, fuzzy.width's lower bound.
    """
    x = clip(x, -1.0, 1.0)
    a = 0.5 / (width * width)
    k1, k2 = math.exp(-0.25 * a), math.exp(-a)
    f = math.exp(a * x)
    f_inv = 1.0 / f
    r1p, r2p, r1m, r2m = f * k1, f * f * k2, f_inv * k1, f_inv * f_inv * k2  # mu_j / mu_0
    num = (r2p - r2m) + 0.5 * (r1p - r1m)  # singletons 1, 0.5 and -1, -0.5 (ZO's is 0)
    return num / (1.0 + (r1p + r1m) + (r2p + r2m))


class FuzzyTuning(NamedTuple):
    """The tuner of one gain: its bounds, input normalisation, rate and set width."""

    kappa_min: float
    kappa_max: float
    input_scale: float  # units of e * e_dot mapped to 1
    rate: float  # kappa units per second at full output
    width: float  # Gaussian width on the normalised input


def fuzzy_gain(f: FuzzyTuning, h: float, kappa: float, delta: float, e_prev: float,
               e: float) -> tuple[float, float]:
    """Eq. (29), one step: (kappa, Delta kappa) after h [s] given the new error e.

    The input is the discrete sliding condition e[k-1] (e[k] - e[k-1]) / h, i.e. e * e_dot
    evaluated for the control that was actually applied over the last step: negative while
    the error is reached or chatters around zero (the gain decreases), positive while it
    grows (the gain increases). kappa = kappa0 + integral of Delta kappa dt (explicit Euler)
    stays in [kappa_min, kappa_max]. With h = 0 nothing changes.
    """
    if not h > 0.0:
        return kappa, delta
    x = e_prev * (e - e_prev) / h
    delta = f.rate * infer(x / f.input_scale, f.width)
    return clip(kappa + h * delta, f.kappa_min, f.kappa_max), delta
