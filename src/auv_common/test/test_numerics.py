"""The shared scalar helpers: angle wrap, sinc, clip, sign."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_common.numerics import clip, sgn, sinc, wrap_angle


@pytest.mark.parametrize("a, expected", [
    (0.0, 0.0),
    (math.pi, math.pi),
    (-math.pi, math.pi),
    (3 * math.pi, math.pi),
    (-3 * math.pi, math.pi),
    (2 * math.pi, 0.0),
    (1.5 * math.pi, -0.5 * math.pi),
    (-1.5 * math.pi, 0.5 * math.pi),
    (0.1, 0.1),
    (-0.1, -0.1),
    (7.0, 7.0 - 2 * math.pi),
])
def test_wrap_angle_values(a, expected):
    assert wrap_angle(a) == pytest.approx(expected, abs=1e-12)


def test_wrap_angle_pi_endpoint_exact():
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert -math.pi < wrap_angle(-math.pi + 1e-15) < -math.pi + 1e-14


@pytest.mark.parametrize("a", [1e3, -1e3, 1e6 + 0.5, -123456.789, 1e9])
def test_wrap_angle_large_values(a):
    r = wrap_angle(a)
    assert -math.pi < r <= math.pi
    k = round((a - r) / (2 * math.pi))
    assert a - r == pytest.approx(2 * math.pi * k, abs=abs(a) * 1e-15 + 1e-12)


@settings(max_examples=1000, deadline=None)
@given(a=st.floats(-1e7, 1e7, allow_nan=False))
def test_wrap_angle_property(a):
    r = wrap_angle(a)
    assert -math.pi < r <= math.pi
    # same angle: difference is a multiple of 2 pi (to the rounding of a + pi)
    assert math.remainder(a - r, 2 * math.pi) == pytest.approx(0.0, abs=4e-16 * abs(a) + 1e-14)
    # idempotent
    assert wrap_angle(r) == pytest.approx(r, abs=1e-15)


# ---------------------------------------------------------------- sinc, clip, sgn


@pytest.mark.parametrize("a", [0.0, 1e-9, -3e-5, 9.9e-5, 1e-4, -2e-4, 0.3, 1.0, -2.5, 10.0])
def test_sinc_against_the_quotient_and_its_series(a):
    if a == 0.0:
        assert sinc(a) == 1.0
    elif abs(a) < 1e-4:  # the series 1 - a^2/6 is exact to double there (next term a^4/120)
        assert sinc(a) == pytest.approx(1.0 - a * a / 6.0 + a ** 4 / 120.0, rel=1e-16)
    else:
        assert sinc(a) == pytest.approx(math.sin(a) / a, rel=1e-15)
    assert sinc(-a) == sinc(a)


def test_sinc_continuous_at_the_series_switch():
    for switch in (1e-4, 0.1):  # both sides equal the quotient: no jump
        for a in (switch * (1 - 1e-12), switch, switch * (1 + 1e-12)):
            assert sinc(a) == pytest.approx(math.sin(a) / a, rel=3e-16), a
    for a in np.linspace(1e-4, 0.1, 1001):  # the series against the quotient where it is used
        assert sinc(float(a)) == pytest.approx(math.sin(a) / a, rel=3e-16)
        assert sinc(-float(a)) == sinc(float(a))


def test_clip():
    assert (clip(-5.0, -1.0, 2.0), clip(0.5, -1.0, 2.0), clip(7.0, -1.0, 2.0)) == (-1.0, 0.5, 2.0)
    assert clip(3.0, -math.inf, math.inf) == 3.0  # infinite limits never clip
    assert clip(2.0, -1.0, 2.0) == 2.0  # at the limit: the value itself
    assert clip(math.nan, -1.0, 2.0) == 2.0  # NaN gives hi (the node rejects it before)


def test_sgn():
    assert sgn(0.0) == 0.0 and sgn(-0.0) == 0.0
    assert sgn(3.2) == 1.0 and sgn(1e-300) == 1.0
    assert sgn(-3.2) == -1.0 and sgn(-1e-300) == -1.0
    assert isinstance(sgn(2.0), float)


@settings(max_examples=200, deadline=None)
@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_quaternion_of_zyx_angles_is_scipys_and_inverts(phi, theta, psi):
    """R = Rz(psi) Ry(theta) Rx(phi) (Fossen's ZYX, body to NED), against scipy's intrinsic
    'ZYX'; euler_zyx gives the angles back."""
    from scipy.spatial.transform import Rotation

    from auv_common.numerics import euler_zyx, quaternion_zyx

    w, x, y, z = quaternion_zyx(phi, theta, psi)
    ref = Rotation.from_euler("ZYX", [psi, theta, phi]).as_quat()  # (x, y, z, w)
    sign = 1.0 if ref[3] * w >= 0.0 else -1.0
    assert np.allclose(sign * np.array([x, y, z, w]), ref, atol=1e-14)
    assert np.allclose(euler_zyx(w, x, y, z), (phi, theta, psi), atol=1e-12)
