"""LOS guidance in the Serret–Frenet frame: eqs. (9), (10), (11), (14), (17), (18), (20).

ROS-free. :class:`LosGuidance` owns the virtual target parameter s and the
differentiators that supply alpha_dot and q_d_dot (the paper leaves these
undefined; see :class:`CriticallyDampedDifferentiator`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, NamedTuple, Sequence

from auv_los_guidance.paths import Path, path_from_config


def wrap_angle(a: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    a = math.fmod(a + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


def sin_difference_quotient(a: float, b: float) -> float:
    """(sin a - sin b) / (a - b) of eq. (14), continuous at a = b where it equals cos b.

    Uses the identity 2 cos((a+b)/2) sin((a-b)/2) / (a-b) and a series for sinc near 0,
    so it never divides by a small number.
    """
    half = 0.5 * (a - b)
    if abs(half) < 1e-4:
        sinc = 1.0 - half * half / 6.0
    else:
        sinc = math.sin(half) / half
    return math.cos(0.5 * (a + b)) * sinc


class CriticallyDampedDifferentiator:
    """Linear second-order differentiator y'' = omega^2 (r - y) - 2 omega y'.

    Returns (y, y') with y' the filtered derivative of the input r. Propagated
    exactly over each interval h with the new sample held over that interval
    (causal); the -40 dB/decade roll-off keeps sample-rate chatter out of y'.
    The first sample initialises y = r, y' = 0.
    """

    def __init__(self, omega: float) -> None:
        self.omega = omega  # rad/s, bandwidth
        self.y: float | None = None
        self.y_dot = 0.0

    def update(self, h: float, r: float) -> tuple[float, float]:
        if self.y is None:
            self.y, self.y_dot = r, 0.0
            return self.y, self.y_dot
        if h > 0.0:
            om, y_dot = self.omega, self.y_dot
            e = self.y - r
            decay = math.exp(-om * h)
            e_new = decay * ((1.0 + om * h) * e + h * y_dot)  # exp(A h) [e, y']
            self.y_dot = decay * (-om * om * h * e + (1.0 - om * h) * y_dot)
            self.y = r + e_new
        return self.y, self.y_dot


@dataclass(frozen=True)
class GuidanceGains:
    k1: float  # 1/s, along-track gain of eq. (14)
    k2: float  # 1/s, elevation-error gain of eq. (14)
    delta_z: float  # m, LOS look-ahead of eq. (11)
    gamma: float  # rad^2/m^2, weight of the cross term in eq. (14); 1 is the paper's V1 (12)
    U_d: float  # m/s, desired resultant speed
    diff_omega: float  # rad/s, differentiator bandwidth for alpha_dot and q_d_dot


class GuidanceOutput(NamedTuple):
    s: float  # virtual target parameter
    s_dot: float  # eq. (17)
    x_F: float  # m
    z_F: float  # m
    nu_F: float  # rad
    kappa: float  # 1/m
    x_e: float  # m, eq. (9)
    z_e: float  # m
    nu_e: float  # rad, wrapped
    nu_los: float  # rad, eq. (11)
    nu_los_dot: float  # rad/s
    U: float  # m/s
    U_F: float  # m/s, eq. (14)
    alpha: float  # rad, angle of attack
    alpha_dot: float  # rad/s
    u_d: float  # m/s, eq. (20)
    u_d_dot: float  # m/s^2
    q_d: float  # rad/s, eq. (18)
    q_d_dot: float  # rad/s^2
    sigma: float  # rad, nu_e - nu_los (fed to eq. (24))


class LosGuidance:
    """Stateful LOS guidance: call :meth:`update` once per control step with the state."""

    def __init__(self, path: Path, gains: GuidanceGains, s0: float) -> None:
        self.path = path
        self.g = gains
        self.s = s0
        self._s_dot = 0.0
        self._t: float | None = None
        self._alpha_diff = CriticallyDampedDifferentiator(gains.diff_omega)
        self._q_d_diff = CriticallyDampedDifferentiator(gains.diff_omega)

    def update(self, t: float, state: Sequence[float]) -> GuidanceOutput:
        """Guidance outputs at time t [s] for state (x, z, theta, u, w, q)."""
        g = self.g
        delta_z, k1 = g.delta_z, g.k1
        h = 0.0 if self._t is None else t - self._t
        self._t = t
        self.s = s = self.s + h * self._s_dot  # explicit Euler on eq. (17)
        x, z, theta, u, w, _ = state
        x_F, z_F, nu_F, kappa, r_norm = self.path.point(s)
        cF, sF = math.cos(nu_F), math.sin(nu_F)
        dx, dz = x - x_F, z - z_F
        x_e = dx * cF - dz * sF  # eq. (9)
        z_e = dx * sF + dz * cF
        U = math.hypot(u, w)
        alpha = math.atan2(w, u)
        nu_e = wrap_angle(theta - alpha - nu_F)
        nu_los = math.atan(z_e / delta_z)  # eq. (11)
        U_F = k1 * x_e + U * math.cos(nu_e)  # eq. (14)
        s_dot = U_F / r_norm  # eq. (17)
        z_e_dot = kappa * U_F * x_e - U * math.sin(nu_e)  # eq. (10)
        nu_los_dot = delta_z * z_e_dot / (z_e * z_e + delta_z * delta_z)
        _, alpha_dot = self._alpha_diff.update(h, alpha)
        sigma = nu_e - nu_los
        q_d = (nu_los_dot + g.gamma * z_e * U * sin_difference_quotient(nu_e, nu_los)
               - g.k2 * sigma + alpha_dot + kappa * U_F)  # eq. (18)
        _, q_d_dot = self._q_d_diff.update(h, q_d)
        U_d = g.U_d
        u_d = U_d * math.cos(alpha)  # eq. (20)
        u_d_dot = -U_d * math.sin(alpha) * alpha_dot
        self._s_dot = s_dot
        return GuidanceOutput(s, s_dot, x_F, z_F, nu_F, kappa, x_e, z_e, nu_e,
                              nu_los, nu_los_dot, U, U_F, alpha, alpha_dot, u_d, u_d_dot,
                              q_d, q_d_dot, sigma)


def guidance_from_config(cfg: Mapping[str, object]) -> LosGuidance:
    """LOS guidance for the path and gains of a validated flat config."""
    g = {k: cfg[f"guidance.{k}"] for k in ("k1", "k2", "delta_z", "gamma", "U_d", "diff_omega")}
    return LosGuidance(path_from_config(cfg), GuidanceGains(**g), float(cfg["guidance.s0"]))
