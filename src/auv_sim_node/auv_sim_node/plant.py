"""Vertical-plane AUV plant: kinematics eq. (1), dynamics eq. (3), disturbances eq. (31).

ROS-free. State vector ``(x, z, theta, u, w, q)`` in the paper's NED/FRD
x–z plane: z is depth (down positive), theta pitch (nose-up positive).
Hot-path functions use plain floats and ``math`` for speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from math import cos, sin
from typing import Callable, Mapping

from auv_common.config import section
from auv_common.vehicle import Coefficients

State = tuple[float, float, float, float, float, float]
Disturbance = Callable[[float], tuple[float, float, float]]


@dataclass(frozen=True)
class SinusoidalDisturbance:
    """Eq. (31): constant inertial-frame loads scaled by f(t) = 1 + a sin(omega t + phase)."""

    tau_Ex: float  # N
    tau_Ez: float  # N
    tau_Eq: float  # N m
    amplitude: float = 0.1
    omega: float = 2.0  # rad/s
    phase: float = 0.0  # rad

    def __call__(self, t: float) -> tuple[float, float, float]:
        f = 1.0 + self.amplitude * math.sin(self.omega * t + self.phase)
        return self.tau_Ex * f, self.tau_Ez * f, self.tau_Eq * f


def no_disturbance(t: float) -> tuple[float, float, float]:
    """Disturbance-free environment."""
    return 0.0, 0.0, 0.0


Derivative = Callable[[float, float, float, float, float, float, tuple[float, float, float]],
                      State]


def derivative_of(c: Coefficients) -> Derivative:
    """Eq. (1) + eq. (3) with the coefficients bound once: the plant's hot path.

    Returns ``f(theta, u, w, q, tau_u, tau_q, (tau_Ex, tau_Ez, tau_Eq)) -> State``
    (x and z do not enter the right-hand side). The coefficients live in the closure as
    plain floats, so an evaluation does no attribute lookups. Products of constants are
    formed once exactly as the left-to-right evaluation of the written equation forms
    them, so the result is bit-for-bit that of the equation as printed.
    """
    m11, m22, m33 = c.m11, c.m22, c.m33
    d11, d22, d33 = c.d11, c.d22, c.d33
    du2, du3, dw2, dw3, dq2, dq3 = c.du2, c.du3, c.dw2, c.dw3, c.dq2, c.dq3
    neg_m22 = -m22
    m22_minus_m11 = m22 - m11
    B_l_cb = c.B * c.l_cb  # restoring moment per unit sin(theta)

    def f(theta: float, u: float, w: float, q: float, tau_u: float, tau_q: float,
          tau_E: tuple[float, float, float]) -> State:
        tau_Ex, tau_Ez, tau_Eq = tau_E
        st, ct = sin(theta), cos(theta)
        x_dot = u * ct + w * st  # eq. (1)
        z_dot = -u * st + w * ct
        u_dot = (neg_m22 * w * q - (d11 + du2 * abs(u) + du3 * u * u) * u + tau_u
                 + tau_Ex * ct - tau_Ez * st) / m11  # eq. (3)
        w_dot = (m11 * u * q - (d22 + dw2 * abs(w) + dw3 * w * w) * w
                 + tau_Ex * st + tau_Ez * ct) / m22
        q_dot = (m22_minus_m11 * u * w - (d33 + dq2 * abs(q) + dq3 * q * q) * q
                 - B_l_cb * st + tau_q + tau_Eq) / m33
        return x_dot, z_dot, q, u_dot, w_dot, q_dot

    return f


def rhs(c: Coefficients, disturbance: Disturbance, t: float, s: State,
        tau_u: float, tau_q: float) -> State:
    """State derivative of eq. (1) + eq. (3) for inputs tau_u [N], tau_q [N m]."""
    _, _, theta, u, w, q = s
    return derivative_of(c)(theta, u, w, q, tau_u, tau_q, disturbance(t))


def rk4(f: Derivative, disturbance: Disturbance, t: float, s: State,
        tau_u: float, tau_q: float, h: float) -> State:
    """One classical RK4 step of length h [s] of the derivative f, inputs held (ZOH).

    Stages k1..k4 at t, t + h/2, t + h/2, t + h; the disturbance is evaluated once per
    distinct stage time. Written out per component: no per-stage tuples or generators.
    """
    x, z, theta, u, w, q = s
    h2 = 0.5 * h
    tau_E_start, tau_E_mid, tau_E_end = disturbance(t), disturbance(t + h2), disturbance(t + h)
    k1x, k1z, k1t, k1u, k1w, k1q = f(theta, u, w, q, tau_u, tau_q, tau_E_start)
    k2x, k2z, k2t, k2u, k2w, k2q = f(theta + h2 * k1t, u + h2 * k1u, w + h2 * k1w,
                                     q + h2 * k1q, tau_u, tau_q, tau_E_mid)
    k3x, k3z, k3t, k3u, k3w, k3q = f(theta + h2 * k2t, u + h2 * k2u, w + h2 * k2w,
                                     q + h2 * k2q, tau_u, tau_q, tau_E_mid)
    k4x, k4z, k4t, k4u, k4w, k4q = f(theta + h * k3t, u + h * k3u, w + h * k3w,
                                     q + h * k3q, tau_u, tau_q, tau_E_end)
    h6 = h / 6.0
    return (x + h6 * (k1x + 2.0 * (k2x + k3x) + k4x),
            z + h6 * (k1z + 2.0 * (k2z + k3z) + k4z),
            theta + h6 * (k1t + 2.0 * (k2t + k3t) + k4t),
            u + h6 * (k1u + 2.0 * (k2u + k3u) + k4u),
            w + h6 * (k1w + 2.0 * (k2w + k3w) + k4w),
            q + h6 * (k1q + 2.0 * (k2q + k3q) + k4q))


def rk4_step(c: Coefficients, disturbance: Disturbance, t: float, s: State,
             tau_u: float, tau_q: float, h: float) -> State:
    """One classical RK4 step of length h [s] of eq. (1) + (3), inputs held (zero-order hold)."""
    return rk4(derivative_of(c), disturbance, t, s, tau_u, tau_q, h)


def saturate(value: float, limit: float) -> float:
    """Clip value to [-limit, limit]; limit <= 0 or inf disables the clip."""
    if limit <= 0.0 or limit == math.inf:
        return value
    # max(-limit, min(limit, value)) without the builtin calls (same result, NaN included)
    value = value if value < limit else limit
    return value if value > -limit else -limit


class Plant:
    """The simulated vehicle: true coefficients, disturbance, RK4 with ZOH inputs."""

    def __init__(self, coefficients: Coefficients, disturbance: Disturbance,
                 initial_state: State, dt: float, substeps: int = 1,
                 tau_u_max: float = math.inf, tau_q_max: float = math.inf) -> None:
        self.c = coefficients
        self.disturbance = disturbance
        self.state: State = tuple(float(v) for v in initial_state)  # type: ignore[assignment]
        self.t = 0.0
        self.k = 0
        self.dt = dt  # s, one control period
        self.substeps = substeps
        self.tau_u_max = tau_u_max  # N
        self.tau_q_max = tau_q_max  # N m
        self._f = derivative_of(coefficients)  # eq. (1) + (3), coefficients bound once
        self._h = dt / substeps

    def step(self, tau_u: float, tau_q: float) -> State:
        """Integrate one control period with saturated, held inputs; return the new state."""
        tau_u = saturate(tau_u, self.tau_u_max)
        tau_q = saturate(tau_q, self.tau_q_max)
        h = self._h
        s, t = self.state, self.t
        for i in range(self.substeps):
            s = rk4(self._f, self.disturbance, t + i * h, s, tau_u, tau_q, h)
        self.k += 1
        self.t = self.k * self.dt
        self.state = s
        return s


def plant_from_config(cfg: Mapping[str, object]) -> Plant:
    """The true plant of a validated flat config (see auv_common.config)."""
    d = section(cfg, "disturbance")
    init = section(cfg, "initial")
    return Plant(Coefficients.from_mapping(section(cfg, "plant")),
                 SinusoidalDisturbance(d["tau_Ex"], d["tau_Ez"], d["tau_Eq"],
                                       d["amplitude"], d["omega"], d["phase"]),
                 tuple(init[k] for k in ("x", "z", "theta", "u", "w", "q")),
                 cfg["sim.dt"], cfg["sim.substeps"],
                 cfg["controller.tau_u_max"], cfg["controller.tau_q_max"])
