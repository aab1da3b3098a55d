"""Scalar helpers every model shares: the one angle wrap, sinc, clip and sign of the suite.

ROS-free, plain floats and ``math``: the nodes call these as Python and the compiled closed
loop (auv_evaluation.compiled) compiles the same functions, so both compute the same bits.
"""

from __future__ import annotations

import math

PI = math.pi
TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """``a`` wrapped to (-pi, pi] (itself when it is in there already)."""
    if -PI < a <= PI:
        return a
    r = (a + PI) % TWO_PI  # Python's float %: fmod moved into [0, 2 pi)
    if r <= 0.0:
        r += TWO_PI
    return r - PI


def clip(x: float, lo: float, hi: float) -> float:
    """``x`` limited to [lo, hi] (NaN gives hi)."""
    x = x if x < hi else hi
    return x if x > lo else lo


def sgn(x: float) -> float:
    """Sign of x with sgn(0) = 0."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


# Taylor coefficients of sin (odd) and cos - 1 (even) to order 10 (multiplications only: a
# division by a constant costs several multiplications' time and is not turned into one).
_S3, _S5, _S7, _S9 = -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0
_C2, _C4, _C6, _C8, _C10 = -0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0


def sinc(a: float) -> float:
    """sin(a) / a: its Taylor series for |a| <= 0.1 (exact to double: the first term left out
    is below 3e-18; no division by ~0, no library call), else the quotient."""
    if abs(a) <= 0.1:
        a2 = a * a
        return 1.0 + a2 * (_S3 + a2 * (_S5 + a2 * (_S7 + a2 * _S9)))
    return math.sin(a) / a


def sin_cos_small(d: float) -> tuple[float, float]:
    """(sin d, cos d - 1), by their Taylor series for |d| <= 0.1 (to order 6 for |d| <= 0.003,
    10 above: the first term left out is below 4e-22 and 3e-19, exact to double), else by
    the library. The short series is what an RK4 stage's pitch increment h q / 2 needs."""
    d2 = d * d
    if abs(d) <= 0.003:
        return d + d * d2 * (_S3 + d2 * _S5), d2 * (_C2 + d2 * (_C4 + d2 * _C6))
    if abs(d) <= 0.1:
        return (d + d * d2 * (_S3 + d2 * (_S5 + d2 * (_S7 + d2 * _S9))),
                d2 * (_C2 + d2 * (_C4 + d2 * (_C6 + d2 * (_C8 + d2 * _C10)))))
    return math.sin(d), math.cos(d) - 1.0


def rotate(s: float, c: float, d: float) -> tuple[float, float]:
    """(sin(a + d), cos(a + d)) from s = sin a, c = cos a by the angle-sum identities; for
    |d| <= 0.1 as small corrections of (s, c) by :func:`sin_cos_small` (no library call)."""
    if abs(d) <= 0.1:
        sd, cd_1 = sin_cos_small(d)
        return s + (s * cd_1 + c * sd), c + (c * cd_1 - s * sd)
    sd, cd = math.sin(d), math.cos(d)
    return s * cd + c * sd, c * cd - s * sd


def quaternion_zyx(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """(w, x, y, z) of the rotation R = Rz(psi) Ry(theta) Rx(phi), body FRD to world NED."""
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (cf * ct * cp + sf * st * sp, sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp, cf * ct * sp - sf * st * cp)


def euler_zyx(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """(phi, theta, psi) [rad] of a unit quaternion, the inverse of :func:`quaternion_zyx`
    (theta in [-pi/2, pi/2])."""
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = math.asin(clip(2.0 * (w * y - x * z), -1.0, 1.0))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi
