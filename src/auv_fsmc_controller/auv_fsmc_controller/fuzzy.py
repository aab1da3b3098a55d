"""Single-input fuzzy gain tuner of the paper's Figs. 2–4 and eq. (29).

Five Gaussian input sets NB, NM, ZO, PM, PB centred at -1, -0.5, 0, 0.5, 1 on the
normalised input, singleton outputs -1, -0.5, 0, 0.5, 1 (Table 1), rules
Ri: IF input is Xi THEN output is Xi, centre-of-area defuzzification
(the weighted average of the singletons).
"""

from __future__ import annotations

import math
from math import exp

CENTRES = (-1.0, -0.5, 0.0, 0.5, 1.0)  # NB, NM, ZO, PM, PB
SINGLETONS = (-1.0, -0.5, 0.0, 0.5, 1.0)  # Table 1
RULES = tuple(zip(CENTRES, SINGLETONS))  # Ri: IF input is Xi THEN output is Xi


def gaussian(x: float, centre: float, width: float) -> float:
    """Gaussian membership exp(-(x - c)^2 / (2 width^2))."""
    d = (x - centre) / width
    return math.exp(-0.5 * d * d)


def infer(x: float, width: float) -> float:
    """Crisp output in [-1, 1] for a normalised input x (clipped to the universe [-1, 1])."""
    # clip as max(-1, min(1, x)) does (NaN gives 1), without the two builtin calls
    x = x if x < 1.0 else 1.0
    x = x if x > -1.0 else -1.0
    num = den = 0.0
    for c, y in RULES:
        d = (x - c) / width  # gaussian(x, c, width), inlined
        mu = exp(-0.5 * d * d)
        num += mu * y
        den += mu
    return num / den


class FuzzyGain:
    """One sliding gain kappa of eq. (29): kappa = kappa0 + integral of Delta kappa dt.

    The input is the discrete sliding condition e[k-1] (e[k] - e[k-1]) / h, i.e.
    e * e_dot evaluated for the control that was actually applied over the last
    step: negative while the error is reached or chatters around zero (gain
    decreases), positive while it grows (gain increases). kappa stays in
    [kappa_min, kappa_max].
    """

    def __init__(self, kappa0: float, kappa_min: float, kappa_max: float,
                 input_scale: float, rate: float, width: float) -> None:
        self.kappa = kappa0
        self.kappa_min = kappa_min
        self.kappa_max = kappa_max
        self.input_scale = input_scale  # units of e * e_dot mapped to 1
        self.rate = rate  # kappa units per second at full output
        self.width = width  # Gaussian width on the normalised input
        self._e_prev: float | None = None
        self.delta = 0.0  # last Delta kappa

    def update(self, h: float, e: float) -> float:
        """Advance the gain over a step of h [s] given the new error e; return kappa."""
        e_prev = self._e_prev
        if e_prev is not None and h > 0.0:
            x = e_prev * (e - e_prev) / h
            self.delta = delta = self.rate * infer(x / self.input_scale, self.width)
            kappa = self.kappa + h * delta  # eq. (29), explicit Euler
            kappa = kappa if kappa > self.kappa_min else self.kappa_min  # max(kappa_min, .)
            self.kappa = kappa if kappa < self.kappa_max else self.kappa_max  # min(kappa_max, .)
        self._e_prev = e
        return self.kappa
