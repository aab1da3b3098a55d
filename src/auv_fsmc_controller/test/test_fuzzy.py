"""Fuzzy layer of Figs. 2-4 / Table 1 / eq. (29), cross-checked against scikit-fuzzy."""

from __future__ import annotations

import math

import numpy as np
import pytest
import skfuzzy
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc_controller.fuzzy import (
    CENTRES,
    SINGLETONS,
    FuzzyTuning,
    fuzzy_gain,
    gaussian,
    infer,
)

SK_CENTRES = (-1.0, -0.5, 0.0, 0.5, 1.0)  # NB NM ZO PM PB, written out independently
SK_SINGLETONS = (-1.0, -0.5, 0.0, 0.5, 1.0)  # Table 1
WIDTHS = (0.1, 0.25, 0.4, 1.0)
INPUTS = np.linspace(-1.0, 1.0, 121)


def _sk_infer_gaussmf(x: float, width: float) -> float:
    """skfuzzy membership at x, weighted average of the singletons (centre of area)."""
    xa = np.array([x])
    mu = [float(skfuzzy.gaussmf(xa, c, width)[0]) for c in SK_CENTRES]
    return sum(m * y for m, y in zip(mu, SK_SINGLETONS)) / sum(mu)


def test_tables_match_the_paper():
    assert CENTRES == SK_CENTRES
    assert SINGLETONS == SK_SINGLETONS


@pytest.mark.parametrize("width", WIDTHS)
def test_membership_matches_skfuzzy_gaussmf(width):
    for c in SK_CENTRES:
        ref = skfuzzy.gaussmf(INPUTS, c, width)
        got = np.array([gaussian(x, c, width) for x in INPUTS])
        np.testing.assert_allclose(got, ref, rtol=1e-13, atol=1e-300)


@pytest.mark.parametrize("width", WIDTHS)
def test_infer_matches_skfuzzy_weighted_average(width):
    assert len(INPUTS) >= 100
    for x in INPUTS:
        assert infer(float(x), width) == pytest.approx(_sk_infer_gaussmf(float(x), width),
                                                       abs=1e-12)


@pytest.mark.parametrize("width", (0.25, 0.4))
def test_infer_matches_skfuzzy_interp_membership(width):
    """Fuzzification on a sampled universe (the usual skfuzzy workflow).

    Linear interpolation on a grid of step 1e-4 errs by <= step^2/8 max|mu''| ~ 2e-8/width^2
    per membership, so the crisp outputs agree to ~1e-6.
    """
    universe = np.linspace(-1.0, 1.0, 20001)
    mfs = [skfuzzy.gaussmf(universe, c, width) for c in SK_CENTRES]
    rng = np.random.default_rng(7)
    for x in rng.uniform(-1.0, 1.0, 150):
        mu = [skfuzzy.interp_membership(universe, mf, x) for mf in mfs]
        ref = float(np.dot(mu, SK_SINGLETONS) / np.sum(mu))
        assert infer(float(x), width) == pytest.approx(ref, abs=1e-6)


@pytest.mark.parametrize("width", WIDTHS)
def test_infer_odd_monotone_bounded(width):
    # zero input -> zero gain change; exact up to the rounding of the left-to-right sum
    # (-mu_NB - 0.5 mu_NM + 0 + 0.5 mu_PM + mu_PB), which leaves |infer(0)| ~ 1e-17
    assert abs(infer(0.0, width)) <= 1e-15
    ys = [infer(float(x), width) for x in INPUTS]
    assert all(b > a for a, b in zip(ys, ys[1:]))  # strictly increasing on the universe
    assert all(-1.0 <= y <= 1.0 for y in ys)
    for x in INPUTS:
        assert infer(-float(x), width) == pytest.approx(-infer(float(x), width), abs=1e-15)


def test_infer_hits_the_singletons_for_narrow_sets():
    """With narrow sets the output at a centre is (almost) that set's singleton."""
    for c, y in zip(SK_CENTRES, SK_SINGLETONS):
        assert infer(c, 0.05) == pytest.approx(y, abs=1e-10)


def test_infer_clips_to_universe():
    assert infer(5.0, 0.25) == infer(1.0, 0.25)
    assert infer(-1e9, 0.25) == infer(-1.0, 0.25)
    assert infer(1.0, 0.25) < 1.0  # centre of area never reaches the extreme singleton


@settings(max_examples=300, deadline=None)
@given(x=st.floats(-10.0, 10.0), width=st.floats(0.05, 2.0))
def test_infer_property(x, width):
    y = infer(x, width)
    assert -1.0 <= y <= 1.0
    assert y == pytest.approx(_sk_infer_gaussmf(max(-1.0, min(1.0, x)), width), abs=1e-12)
    if abs(x) > 1e-12:  # same sign as the input (sliding condition met <-> kappa falls)
        assert math.copysign(1.0, y) == math.copysign(1.0, x)


# ---------------------------------------------------------------- fuzzy_gain, eq. (29)


class FuzzyGain:
    """One gain as fsmc carries it: the first error only initialises e[k-1]."""

    def __init__(self, kappa0, lo, hi, input_scale, rate, width):
        self.f = FuzzyTuning(lo, hi, input_scale, rate, width)
        self.kappa, self.delta, self.e_prev = kappa0, 0.0, None

    def update(self, h, e):
        if self.e_prev is not None:
            self.kappa, self.delta = fuzzy_gain(self.f, h, self.kappa, self.delta, self.e_prev, e)
        self.e_prev = e
        return self.kappa


def _gain(kappa0=0.5, lo=0.1, hi=2.0):
    return FuzzyGain(kappa0, lo, hi, input_scale=0.01, rate=0.5, width=0.25)


@settings(max_examples=200, deadline=None)
@given(errors=st.lists(st.floats(-5.0, 5.0), min_size=1, max_size=300),
       kappa0=st.floats(0.0, 3.0), lo=st.floats(0.0, 1.0), span=st.floats(0.0, 2.0),
       rate=st.floats(0.01, 100.0), scale=st.floats(1e-4, 10.0), h=st.floats(1e-4, 0.1))
def test_fuzzy_gain_stays_within_bounds(errors, kappa0, lo, span, rate, scale, h):
    hi = lo + span
    kappa0 = min(hi, max(lo, kappa0))
    g = FuzzyGain(kappa0, lo, hi, input_scale=scale, rate=rate, width=0.25)
    prev = kappa0
    for e in errors:
        k = g.update(h, e)
        assert lo <= k <= hi
        assert abs(g.delta) <= rate  # |Delta kappa| <= rate * max|infer| < rate
        assert abs(k - prev) <= h * rate + 1e-15  # eq. (29): kappa is an integral
        prev = k


def test_fuzzy_gain_decreases_for_chattering_error():
    """e = +a, -a, +a, ...: e * e_dot < 0 every step (sliding condition met): kappa falls."""
    g = _gain(kappa0=1.0, lo=0.1)
    a, h = 0.05, 0.01
    ks = [g.update(h, a * (-1) ** k) for k in range(400)]
    assert ks[0] == 1.0  # first sample only initialises
    assert all(b < a_ for a_, b in zip(ks[1:150], ks[2:151]))  # strictly decreasing
    assert ks[-1] == pytest.approx(0.1)  # and stops at kappa_min, not below
    # full negative output: x = a (-2a) / h = -0.5 = -50 input_scale -> infer(-1)
    assert g.delta == pytest.approx(0.5 * infer(-1.0, 0.25))


def test_fuzzy_gain_increases_for_growing_error():
    """e growing away from zero: e * e_dot > 0, the sliding condition fails: kappa grows."""
    g = _gain(kappa0=0.5, hi=2.0)
    h = 0.01
    ks = [g.update(h, 0.01 * math.exp(0.05 * k)) for k in range(600)]
    assert all(b > a for a, b in zip(ks[1:200], ks[2:201]))
    assert ks[-1] == pytest.approx(2.0)  # capped at kappa_max


def test_fuzzy_gain_increment_is_rate_times_inference():
    g = FuzzyGain(1.0, 0.0, 5.0, input_scale=0.02, rate=0.8, width=0.3)
    h = 0.01
    g.update(h, 0.1)
    k = g.update(h, 0.1015)  # x = 0.1 * 0.0015 / 0.01 = 0.015 -> normalised 0.75
    expected_delta = 0.8 * infer(0.75, 0.3)
    assert g.delta == pytest.approx(expected_delta, rel=1e-12)
    assert k == pytest.approx(1.0 + h * expected_delta, rel=1e-12)


def test_fuzzy_gain_constant_error_keeps_kappa():
    g = _gain(kappa0=0.7)
    for _ in range(100):
        k = g.update(0.01, 0.3)
    assert k == pytest.approx(0.7, abs=1e-14) and abs(g.delta) <= 1e-15


@pytest.mark.parametrize("width", (0.05, 0.1, 0.25, 1.0, 2.0))
def test_one_exponential_inference_equals_the_memberships_written_out(width):
    """infer (one exp of x: memberships relative to ZO's) against the weighted average of the
    five Gaussian memberships, over the universe and beyond, at fuzzy.width's extremes (0.05:
    no overflow there). Both round an exponent of up to ~a = 1/(2 width^2) (each membership
    then errs by ~a ulp): the bound is 4 ulp (1 + a)."""
    tol = 4 * 2.2e-16 * (1.0 + 0.5 / (width * width))
    for x in np.concatenate([np.linspace(-1.2, 1.2, 2401), [-1.0, -0.75, -0.25, 0.25, 0.75]]):
        xc = max(-1.0, min(1.0, float(x)))
        mu = [gaussian(xc, c, width) for c in CENTRES]
        ref = sum(m * y for m, y in zip(mu, SINGLETONS)) / sum(mu)
        got = infer(float(x), width)
        assert math.isfinite(got) and got == pytest.approx(ref, abs=tol), (x, width)
