"""Vertical-plane AUV plant: kinematics eq. (1), dynamics eq. (3), disturbances eq. (31).

ROS-free. State vector ``(x, z, theta, u, w, q)`` in the paper's NED/FRD
x–z plane: z is depth (down positive), theta pitch (nose-up positive).
Hot-path functions use plain floats and ``math`` for speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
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


def rhs(c: Coefficients, disturbance: Disturbance, t: float, s: State,
        tau_u: float, tau_q: float) -> State:
    """State derivative of eq. (1) + eq. (3) for inputs tau_u [N], tau_q [N m]."""
    _, _, theta, u, w, q = s
    st, ct = math.sin(theta), math.cos(theta)
    tau_Ex, tau_Ez, tau_Eq = disturbance(t)
    x_dot = u * ct + w * st  # eq. (1)
    z_dot = -u * st + w * ct
    u_dot = (-c.m22 * w * q - (c.d11 + c.du2 * abs(u) + c.du3 * u * u) * u + tau_u
             + tau_Ex * ct - tau_Ez * st) / c.m11  # eq. (3)
    w_dot = (c.m11 * u * q - (c.d22 + c.dw2 * abs(w) + c.dw3 * w * w) * w
             + tau_Ex * st + tau_Ez * ct) / c.m22
    q_dot = ((c.m22 - c.m11) * u * w - (c.d33 + c.dq2 * abs(q) + c.dq3 * q * q) * q
             - c.B * c.l_cb * st + tau_q + tau_Eq) / c.m33
    return x_dot, z_dot, q, u_dot, w_dot, q_dot


def rk4_step(c: Coefficients, disturbance: Disturbance, t: float, s: State,
             tau_u: float, tau_q: float, h: float) -> State:
    """One classical RK4 step of length h [s], inputs held (zero-order hold)."""
    k1 = rhs(c, disturbance, t, s, tau_u, tau_q)
    h2 = 0.5 * h
    s2 = tuple(a + h2 * b for a, b in zip(s, k1))
    k2 = rhs(c, disturbance, t + h2, s2, tau_u, tau_q)
    s3 = tuple(a + h2 * b for a, b in zip(s, k2))
    k3 = rhs(c, disturbance, t + h2, s3, tau_u, tau_q)
    s4 = tuple(a + h * b for a, b in zip(s, k3))
    k4 = rhs(c, disturbance, t + h, s4, tau_u, tau_q)
    h6 = h / 6.0
    return tuple(a + h6 * (b1 + 2.0 * (b2 + b3) + b4)
                 for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4))  # type: ignore[return-value]


def saturate(value: float, limit: float) -> float:
    """Clip value to [-limit, limit]; limit <= 0 or inf disables the clip."""
    if limit <= 0.0 or math.isinf(limit):
        return value
    return max(-limit, min(limit, value))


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

    def step(self, tau_u: float, tau_q: float) -> State:
        """Integrate one control period with saturated, held inputs; return the new state."""
        tau_u = saturate(tau_u, self.tau_u_max)
        tau_q = saturate(tau_q, self.tau_q_max)
        h = self.dt / self.substeps
        s, t = self.state, self.t
        for i in range(self.substeps):
            s = rk4_step(self.c, self.disturbance, t + i * h, s, tau_u, tau_q, h)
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
