"""LOS guidance: the numerics where the paper is silent, differentiator, command filter,
eq. (9) errors and the V1 decrease (15)."""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from auv_common.config import paper_config
from auv_common.paths import LinePath, TanhDepthPath
from auv_los_guidance.guidance import (
    LosGuidance,
    command_filter,
    differentiate,
    differentiator_decay,
    guidance_from_config,
    guidance_params,
    sin_difference_quotient,
)

# ---------------------------------------------------------------- sin difference quotient


def _sdq_reference(a: float, b: float) -> float:
    """(sin a - sin b)/(a - b) via sin(b+d) - sin b = cos b sin d - sin b (1 - cos d).

    An independent closed form: cos b sin(d)/d - sin b * 2 sin^2(d/2)/d, d = a - b,
    which has no cancellation for small d (sin(d)/d and sin(d/2)^2/d are well conditioned).
    """
    d = a - b
    if d == 0.0:
        return math.cos(b)
    return math.cos(b) * math.sin(d) / d - math.sin(b) * 2.0 * math.sin(0.5 * d) ** 2 / d


@pytest.mark.parametrize("b", [-3.0, -1.2, -0.3, 0.0, 0.4, 1.0, math.pi / 2, 2.9])
def test_sdq_at_equal_arguments_is_cos(b):
    v = sin_difference_quotient(b, b)
    assert math.isfinite(v)
    assert v == pytest.approx(math.cos(b), abs=1e-15)


@pytest.mark.parametrize("b", [-2.5, -0.7, 0.0, 0.3, 1.1, 2.0])
@pytest.mark.parametrize("d", [1e-9, -1e-9, 1e-5, -1e-5, 2e-4, -2e-4, 1e-3, -1e-3])
def test_sdq_continuous_across_a_equals_b(b, d):
    a = b + d
    v = sin_difference_quotient(a, b)
    # continuity: within |d|/2 * |sin b| + O(d^2) of the limit cos b
    assert abs(v - math.cos(b)) <= 0.5 * abs(d) + d * d
    # value: against the independent well-conditioned closed form
    assert v == pytest.approx(_sdq_reference(a, b), rel=1e-13, abs=1e-15)
    # and against the literal quotient where that is well conditioned
    # (cancellation error ~ 1e-16 / |d|: fine at 1e-5 and above, useless at 1e-9)
    if abs(d) >= 1e-5:
        naive = (math.sin(a) - math.sin(b)) / (a - b)
        assert v == pytest.approx(naive, abs=1e-16 / abs(d) * 10)


def test_sdq_continuous_at_series_switch():
    """sinc switches from its series to sin(h)/h at |a-b|/2 = 0.1 (before: 1e-4): no jump."""
    b = 0.8
    for d in (2e-4 * (1 - 1e-12), 2e-4 * (1 + 1e-12), 2e-4, 0.2 * (1 - 1e-12),
              0.2 * (1 + 1e-12), 0.2):
        assert sin_difference_quotient(b + d, b) == pytest.approx(_sdq_reference(b + d, b),
                                                                  rel=1e-15)


@settings(max_examples=500, deadline=None)
@given(a=st.floats(-3.0, 3.0), b=st.floats(-3.0, 3.0))
def test_sdq_property(a, b):
    v = sin_difference_quotient(a, b)
    assert math.isfinite(v)
    assert abs(v) <= 1.0 + 1e-15  # mean value theorem: it is cos of some point
    assert v == pytest.approx(_sdq_reference(a, b), rel=1e-12, abs=1e-15)
    assert v == sin_difference_quotient(b, a) or v == pytest.approx(
        sin_difference_quotient(b, a), rel=1e-15, abs=1e-16)
    if abs(a - b) > 1e-3:
        assert v == pytest.approx((math.sin(a) - math.sin(b)) / (a - b), rel=1e-10, abs=1e-12)


# ---------------------------------------------------------------- differentiator


def _discrete_freq_response(omega: float, h: float, w: float) -> complex:
    """Exact response of the sampled differentiator (input held over each step) at w.

    Over [t_k, t_{k+1}] the input is the new sample r_{k+1} held; with X = (y, y') and
    Phi = expm(A h), A = [[0, 1], [-omega^2, -2 omega]] on (y - r, y'):
    X_{k+1} = Phi X_k + (I - Phi) e1 r_{k+1}. Transfer r -> y' at z = exp(j w h).
    """
    A = np.array([[0.0, 1.0], [-omega * omega, -2.0 * omega]])
    Phi = expm(A * h)
    gam = (np.eye(2) - Phi) @ np.array([1.0, 0.0])
    z = cmath.exp(1j * w * h)
    X = np.linalg.solve(z * np.eye(2) - Phi, z * gam)
    return complex(X[1])


class Differentiator:
    """The guidance's use of :func:`differentiate`: the first sample initialises (r, 0)."""

    def __init__(self, omega: float) -> None:
        self.omega, self.y, self.y_dot = omega, None, 0.0

    def update(self, h: float, r: float) -> tuple[float, float]:
        if self.y is None:
            self.y = r
        else:
            decay = differentiator_decay(self.omega, h)
            self.y, self.y_dot = differentiate(self.omega, h, decay, self.y, self.y_dot, r)
        return self.y, self.y_dot


def test_differentiator_holds_for_no_time_step():
    assert differentiate(20.0, 0.0, 1.0, 3.5, 0.2, 9.0) == (3.5, 0.2)  # h = 0: no step


def test_guidance_first_sample_initialises_its_differentiators():
    g = LosGuidance(LinePath(0.0, 10.0, 0.0), GAINS, s0=5.0)
    out = g.update(0.0, (7.0, 12.0, 0.1, 2.0, 0.3, 0.0))
    assert out.alpha_dot == 0.0 and out.q_d_dot == 0.0
    assert (g.state.alpha_y, g.state.q_y) == (out.alpha, out.q_d)


@pytest.mark.parametrize("w", [0.2, 0.5, 1.0])
def test_differentiator_on_a_sine(w):
    omega, h = 20.0, 0.01
    d = Differentiator(omega)
    G = _discrete_freq_response(omega, h, w)
    lag = 2.0 / omega - 0.5 * h  # group delay of omega^2/(s+omega)^2, held sample leads h/2
    worst_exact = worst_lagged = worst_raw = 0.0
    for k in range(1500):
        t = k * h
        _, yd = d.update(h, math.sin(w * t))
        if t >= 2.0:  # settled: transients decay like exp(-omega t) t
            worst_exact = max(worst_exact, abs(yd - (G * cmath.exp(1j * w * t)).imag))
            worst_lagged = max(worst_lagged, abs(yd - w * math.cos(w * (t - lag))))
            worst_raw = max(worst_raw, abs(yd - w * math.cos(w * t)))
    assert worst_exact < 1e-10  # the implementation is the exact sampled filter
    # approx w cos(w t) up to a small lag (~0.1 s) and a small gain error
    # (continuous gain omega^2/(omega^2+w^2), sampling bias (omega h)^2/12)
    gain_err = (w / omega) ** 2 + (omega * h) ** 2 / 12.0
    assert worst_lagged <= w * (gain_err * 1.1 + (w * lag) ** 2)
    assert worst_raw <= w * (w * lag * 1.05 + gain_err * 1.1)
    assert worst_raw >= 0.5 * w * w * lag  # the lag is there (this is a causal filter)


def test_differentiator_on_a_ramp():
    """A ramp's slope after settling, up to the sampling bias of the held input.

    Exact fixed point of X = Phi (X - c h e1): y' = c (1 - (omega h)^2/12 + O((omega h)^4)).
    For the default omega = 20 rad/s, h = 0.01 s that is 0.33 % low; it vanishes as h -> 0.
    """
    c = 0.7
    for omega, h in ((20.0, 0.01), (20.0, 0.001), (5.0, 0.01)):
        d = Differentiator(omega)
        n = int(round(40.0 / omega / h))  # transient (1 + omega t) exp(-omega t) ~ 1e-16
        for k in range(n):
            _, yd = d.update(h, 1.0 + c * k * h)
        A = np.array([[0.0, 1.0], [-omega * omega, -2.0 * omega]])
        Phi = expm(A * h)
        Z = np.linalg.solve(Phi - np.eye(2), np.array([c * h, 0.0]))
        assert yd == pytest.approx(Z[1], rel=1e-9)
        assert yd == pytest.approx(c * (1.0 - (omega * h) ** 2 / 12.0), rel=(omega * h) ** 4)
        # further samples: it stays there (settled, constant)
        _, yd2 = d.update(h, 1.0 + c * n * h)
        assert yd2 == pytest.approx(yd, rel=1e-12)


# ---------------------------------------------------------------- guidance errors, eq. (9)

GAINS = guidance_params(k1=1.0, k2=6.0, delta_z=15.0, gamma=0.15, U_d=2.0, diff_omega=20.0)


@pytest.fixture()
def paper_cfg() -> dict:
    return paper_config()


def test_errors_eq9_horizontal_line_hand_computed():
    """Path z = 10 (x0 = 0), target at s = 5: P = (5, 10), nu_F = 0. Vehicle at (7, 12)."""
    g = LosGuidance(LinePath(0.0, 10.0, 0.0), GAINS, s0=5.0)
    out = g.update(0.0, (7.0, 12.0, 0.1, 2.0, 0.0, 0.0))
    assert (out.x_F, out.z_F, out.nu_F, out.kappa) == (5.0, 10.0, 0.0, 0.0)
    assert out.x_e == pytest.approx(2.0)  # ahead of P
    assert out.z_e == pytest.approx(2.0)  # 2 m deeper than the path
    assert out.nu_e == pytest.approx(0.1)  # theta - alpha - nu_F, alpha = 0
    assert out.nu_los == pytest.approx(math.atan(2.0 / 15.0))  # eq. (11)
    assert out.U == pytest.approx(2.0)
    assert out.U_F == pytest.approx(1.0 * 2.0 + 2.0 * math.cos(0.1))  # eq. (14)
    assert out.s_dot == pytest.approx(out.U_F)  # eq. (17), |r'| = 1
    assert out.sigma == pytest.approx(0.1 - math.atan(2.0 / 15.0))
    assert out.u_d == pytest.approx(2.0)  # eq. (20), alpha = 0


def test_errors_eq9_inclined_line_hand_computed():
    """Path rising at 30 deg from (0, 10); s = 4: P = (2 sqrt 3, 8), nu_F = pi/6.

    Vehicle at (5, 9): dx = 5 - 2 sqrt 3, dz = 1;
    x_e = dx cos30 - dz sin30 = (5 sqrt 3)/2 - 3 - 1/2 = 2.5 sqrt 3 - 3.5,
    z_e = dx sin30 + dz cos30 = 2.5 - sqrt 3 + sqrt 3 / 2 = 2.5 - sqrt 3 / 2.
    """
    r3 = math.sqrt(3.0)
    g = LosGuidance(LinePath(0.0, 10.0, math.pi / 6), GAINS, s0=4.0)
    u, w = 1.8, 0.1
    out = g.update(0.0, (5.0, 9.0, 0.5, u, w, 0.0))
    assert out.x_F == pytest.approx(2 * r3) and out.z_F == pytest.approx(8.0)
    assert out.nu_F == pytest.approx(math.pi / 6)
    assert out.x_e == pytest.approx(2.5 * r3 - 3.5, abs=1e-12)
    assert out.z_e == pytest.approx(2.5 - r3 / 2, abs=1e-12)
    alpha = math.atan2(w, u)
    assert out.alpha == pytest.approx(alpha)
    assert out.nu_e == pytest.approx(0.5 - alpha - math.pi / 6)
    assert out.u_d == pytest.approx(2.0 * math.cos(alpha))


def test_nu_e_is_wrapped():
    g = LosGuidance(LinePath(0.0, 10.0, 0.0), GAINS, s0=0.0)
    out = g.update(0.0, (0.0, 10.0, 2 * math.pi + 0.2, 1.0, 0.0, 0.0))
    assert out.nu_e == pytest.approx(0.2)


def test_virtual_target_advances_by_eq17():
    g = LosGuidance(LinePath(0.0, 10.0, 0.0), GAINS, s0=5.0)
    first = g.update(0.0, (7.0, 12.0, 0.1, 2.0, 0.0, 0.0))
    second = g.update(0.01, (7.0, 12.0, 0.1, 2.0, 0.0, 0.0))
    assert second.s == pytest.approx(5.0 + 0.01 * first.s_dot)


def test_guidance_from_config(paper_cfg):
    g = guidance_from_config(paper_cfg)
    assert g.s == paper_cfg["guidance.s0"]
    assert g.g == guidance_params(paper_cfg["guidance.k1"], paper_cfg["guidance.k2"],
                                  paper_cfg["guidance.delta_z"], paper_cfg["guidance.gamma"],
                                  paper_cfg["guidance.U_d"], paper_cfg["guidance.diff_omega"],
                                  False, paper_cfg["guidance.cf_omega"],
                                  paper_cfg["guidance.cf_q_max"],
                                  paper_cfg["guidance.cf_rate_max"])
    assert guidance_from_config(paper_cfg, "robust").g.command_filter  # auto: on for robust
    paper_cfg["guidance.command_filter"] = "on"
    assert guidance_from_config(paper_cfg, "smc").g.command_filter
    assert g.path == TanhDepthPath(10.0, 0.25, 75.0, 15.0)


# ---------------------------------------------------------------- V1 decrease, eq. (12)-(15)


def _v1_dot_analytic(x_e, z_e, sigma, U, k1, k2, dz, gamma):
    """Eq. (15) for V1 = 0.5 (s_e^2 + sigma^2 / gamma) (gamma = 1: the paper's V1)."""
    return -k1 * x_e ** 2 - U * z_e ** 2 / math.sqrt(z_e ** 2 + dz ** 2) - k2 / gamma * sigma ** 2


def _error_rhs(X, U, kappa, k1, k2, dz, gamma):
    """Error dynamics eq. (10) closed by eq. (14) (cross term weighted by gamma)."""
    x_e, z_e, nu_e = X
    U_F = k1 * x_e + U * math.cos(nu_e)
    x_e_dot = -U_F * (1.0 + kappa * z_e) + U * math.cos(nu_e)
    z_e_dot = kappa * U_F * x_e - U * math.sin(nu_e)
    nu_los = math.atan(z_e / dz)
    nu_los_dot = dz * z_e_dot / (z_e ** 2 + dz ** 2)
    nu_e_dot = (nu_los_dot + gamma * z_e * U * sin_difference_quotient(nu_e, nu_los)
                - k2 * (nu_e - nu_los))
    return np.array([x_e_dot, z_e_dot, nu_e_dot])


def _v1(X, dz, gamma):
    x_e, z_e, nu_e = X
    return 0.5 * (x_e ** 2 + z_e ** 2 + (nu_e - math.atan(z_e / dz)) ** 2 / gamma)


def _rk4(f, X, h):
    k1 = f(X)
    k2 = f(X + 0.5 * h * k1)
    k3 = f(X + 0.5 * h * k2)
    k4 = f(X + h * k3)
    return X + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


gains_st = dict(k1=st.floats(0.1, 5.0), k2=st.floats(0.1, 10.0), dz=st.floats(1.0, 30.0),
                gamma=st.one_of(st.just(1.0), st.floats(0.05, 5.0)))


def _v1_dot_fd(f, X0, dz, gamma, h):
    """dV1/dt at X0 by Richardson-extrapolated central differences, O(h^4)."""
    def central(h):
        return (_v1(_rk4(f, X0, h), dz, gamma) - _v1(_rk4(f, X0, -h), dz, gamma)) / (2 * h)
    return (4.0 * central(0.5 * h) - central(h)) / 3.0


@settings(max_examples=300, deadline=None)
@given(x_e=st.floats(-20.0, 20.0), z_e=st.floats(-20.0, 20.0), nu_e=st.floats(-1.3, 1.3),
       U=st.floats(0.3, 3.0), kappa=st.floats(-0.05, 0.05), **gains_st)
# a plain central difference at h = 1e-4 missed this one by its O(h^2) error (1.0e-5 relative)
@example(x_e=0.0, z_e=1.0, nu_e=0.0, U=3.0, kappa=0.0, k1=1.0, k2=8.0, dz=25.0, gamma=5.0)
# a fixed 0.02 s step was unstable here, and V1 of the RK4 steps grew (2026-12-22 CI)
@example(x_e=0.0, z_e=20.0, nu_e=0.0, U=3.0, kappa=0.0, k1=1.0, k2=1.0, dz=9.0, gamma=5.0)
def test_v1_decreases_along_error_dynamics(x_e, z_e, nu_e, U, kappa, k1, k2, dz, gamma):
    """dV1/dt of eq. (15) (generalised by gamma) <= 0 and equals a FD along eq. (10)+(14)."""
    f = lambda X: _error_rhs(X, U, kappa, k1, k2, dz, gamma)  # noqa: E731
    X0 = np.array([x_e, z_e, nu_e])
    sigma = nu_e - math.atan(z_e / dz)
    analytic = _v1_dot_analytic(x_e, z_e, sigma, U, k1, k2, dz, gamma)
    assert analytic <= 0.0
    fd = _v1_dot_fd(f, X0, dz, gamma, h=1e-4)
    scale = abs(analytic) + _v1(X0, dz, gamma) * 1e-6 + 1e-9
    assert fd == pytest.approx(analytic, abs=1e-5 * scale)
    # and over a finite horizon (1 s) V1 never increases, integrated with a step inside RK4's
    # stability region: the cross term makes nu_e's own rate up to gamma U |z_e| / 2 (plus
    # k2 and U / dz), 150 /s at gamma 5, U 3, z_e 20, where a 0.02 s step is unstable (and V1
    # grew: a property of the step, not of eq. (15))
    rate = k1 + k2 + gamma * U * abs(z_e) + U / dz
    steps = max(50, math.ceil(rate))  # h = 1 / steps <= 1 / rate
    X, V = X0, _v1(X0, dz, gamma)
    for _ in range(steps):
        X = _rk4(f, X, 1.0 / steps)
        V_new = _v1(X, dz, gamma)
        assert V_new <= V + 1e-12 * (1.0 + V)
        V = V_new


def _vehicle_state(path, s, x_e, z_e, nu_e, U, alpha):
    """Place the vehicle at Frenet errors (x_e, z_e, nu_e) from P(s)."""
    p = path.point(s)
    c, sn = math.cos(p.nu_F), math.sin(p.nu_F)
    x = p.x_F + x_e * c + z_e * sn  # inverse of eq. (9)
    z = p.z_F - x_e * sn + z_e * c
    theta = nu_e + p.nu_F + alpha
    return x, z, theta, U * math.cos(alpha), U * math.sin(alpha), 0.0


@settings(max_examples=150, deadline=None)
@given(s=st.floats(0.0, 150.0), x_e=st.floats(-10.0, 10.0), z_e=st.floats(-10.0, 10.0),
       nu_e=st.floats(-1.0, 1.0), U=st.floats(0.5, 3.0), alpha=st.floats(-0.3, 0.3),
       **gains_st)
def test_v1_decreases_with_losguidance_q_d(s, x_e, z_e, nu_e, U, alpha, k1, k2, dz, gamma):
    """Full kinematics eq. (2) with q = q_d from LosGuidance (eq. 18), s_dot from eq. (17).

    U and alpha are constant (so alpha_dot = 0, which the differentiator reports exactly
    on its first sample). The curved tanh path of eq. (30) makes kappa matter: with the
    wrong curvature sign the FD of V1 would not match eq. (15).
    """
    path = TanhDepthPath(10.0, 0.25, 75.0, 15.0)
    gains = guidance_params(k1=k1, k2=k2, delta_z=dz, gamma=gamma, U_d=2.0, diff_omega=20.0)

    def out(X):
        x, z, theta, s_ = X
        y = (x, z, theta, U * math.cos(alpha), U * math.sin(alpha), 0.0)
        return LosGuidance(path, gains, s0=s_).update(0.0, y)

    def f(X):
        o = out(X)
        nu = X[2] - alpha
        return np.array([U * math.cos(nu), -U * math.sin(nu), o.q_d, o.s_dot])

    def V(X):
        o = out(X)
        return 0.5 * (o.x_e ** 2 + o.z_e ** 2 + o.sigma ** 2 / gamma)

    x, z, theta, *_ = _vehicle_state(path, s, x_e, z_e, nu_e, U, alpha)
    X0 = np.array([x, z, theta, s])
    o0 = out(X0)
    assert o0.x_e == pytest.approx(x_e, abs=1e-9) and o0.z_e == pytest.approx(z_e, abs=1e-9)
    assert o0.nu_e == pytest.approx(nu_e, abs=1e-9) and o0.alpha_dot == 0.0
    analytic = _v1_dot_analytic(o0.x_e, o0.z_e, o0.sigma, U, k1, k2, dz, gamma)
    assert analytic <= 0.0
    h = 1e-5
    fd = (V(_rk4(f, X0, h)) - V(_rk4(f, X0, -h))) / (2 * h)
    scale = abs(analytic) + V(X0) * 1e-5 + 1e-8
    assert fd == pytest.approx(analytic, abs=1e-4 * scale)


def test_v1_fd_check_detects_a_wrong_law():
    """Sanity of the FD check itself: dropping the cross term breaks the match."""
    U, kappa, k1, k2, dz, gamma = 2.0, 0.01, 1.0, 6.0, 15.0, 0.15
    X0 = np.array([1.0, 3.0, 0.4])

    def wrong(X):
        r = _error_rhs(X, U, kappa, k1, k2, dz, gamma)
        x_e, z_e, nu_e = X
        r[2] -= gamma * z_e * U * sin_difference_quotient(nu_e, math.atan(z_e / dz))
        return r

    h = 1e-4
    fd = (_v1(_rk4(wrong, X0, h), dz, gamma) - _v1(_rk4(wrong, X0, -h), dz, gamma)) / (2 * h)
    sigma = 0.4 - math.atan(3.0 / dz)
    analytic = _v1_dot_analytic(1.0, 3.0, sigma, U, k1, k2, dz, gamma)
    assert abs(fd - analytic) > 0.1 * abs(analytic)



# ---------------------------------------------------------------- command filter


def test_command_filter_compensation_is_bounded_and_decays():
    """A raw command 10x the magnitude limit for 30 s, then inside: xi held to q_max / k2
    (what a raw command twice the limit leaves), then -> 0."""
    k2, q_max, h = 6.0, 0.3, 0.01
    q_c, q_c_dot, xi, q_prev = q_max, 0.0, 0.0, 3.0  # the first sample: q_c = S_M(q_d)
    xis, qcs = [], []
    for k in range(1, 4000):
        q_d = 3.0 if k < 3000 else 0.1
        q_c, q_c_dot, xi = command_filter(40.0, q_max, 1.0, k2, h, q_c, q_c_dot, xi, q_prev, q_d)
        q_prev = q_d
        assert abs(q_c) <= q_max + 1e-12 and abs(q_c_dot) <= 1.0 + 1e-12
        xis.append(xi)
        qcs.append(q_c)
    xis = np.array(xis)
    assert np.max(np.abs(xis)) <= q_max / k2  # unbounded: -> -(3.0 - q_max) / k2
    assert xis[2999] == -q_max / k2
    assert abs(xis[-1]) < 1e-3 and abs(qcs[-1] - 0.1) < 1e-6  # recovered in 10 s


def test_command_filter_holds_for_no_time_step():
    assert command_filter(40.0, 0.3, 1.0, 6.0, 0.0, 0.2, 0.1, 0.05, 0.3, 9.0) == (0.2, 0.1, 0.05)


def test_along_path_current_projects_the_world_current_on_the_tangent():
    """The current (body velocity over ground minus through the water, in body axes) rotated
    to the world and projected on the path's unit tangent, here from a finite difference of
    the tanh path (an independent reference for c_F, s_F)."""
    from auv_common.paths import path_point
    from auv_los_guidance.guidance import along_path_current

    rng = np.random.default_rng(3)
    path = TanhDepthPath(10.0, 0.5, 75.0, 25.0).params()
    for s in (0.0, 60.0, 75.0, 90.0):
        p = path_point(path, s)
        h = 1e-5
        a, b = path_point(path, s - h), path_point(path, s + h)
        t = np.array([b.x_F - a.x_F, b.z_F - a.z_F])
        t /= np.linalg.norm(t)
        for _ in range(5):
            theta = rng.uniform(-0.5, 0.5)
            c_world = rng.uniform(-0.5, 0.5, 2)  # (north, down)
            rot = np.array([[math.cos(theta), math.sin(theta)],
                            [-math.sin(theta), math.cos(theta)]])  # body (u, w) -> (x, z)
            du, dw = np.linalg.solve(rot, c_world)
            got = along_path_current(theta, du, dw, p.c_F, p.s_F)
            assert got == pytest.approx(float(t @ c_world), abs=1e-9)


def test_speed_policy_raises_u_d_in_a_following_current_only():
    from auv_los_guidance.guidance import speed_policy

    off = GAINS._replace(current_gain=0.0)
    on = GAINS._replace(current_gain=3.0)
    assert speed_policy(off, 0.4, 0.1) == (GAINS.U_d, 0.0)
    assert speed_policy(on, 0.4, 0.1) == pytest.approx((GAINS.U_d + 1.2, 0.3))
    assert speed_policy(on, -0.4, 0.1) == (GAINS.U_d, 0.0)  # a head current: U_d as set


def test_guidance_without_a_water_track_is_the_guidance_with_one_that_reads_no_current():
    """update(t, state) takes (u, w) as the water track: no current, U_d unchanged."""
    gains = GAINS._replace(current_gain=3.0)
    path = TanhDepthPath(10.0, 0.5, 75.0, 25.0)
    a, b = LosGuidance(path, gains, 0.0), LosGuidance(path, gains, 0.0)
    for k in range(50):
        state = (0.1 * k, 5.2, 0.01, 1.4, 0.02, 0.0)
        ga, gb = a.update(0.01 * k, state), b.update(0.01 * k, state, (1.4, 0.02))
        assert ga == gb and ga.c_hat == 0.0 and ga.U_d == gains.U_d
