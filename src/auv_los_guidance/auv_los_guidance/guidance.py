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


class CommandFilter:
    """Magnitude- and rate-limited second-order command filter with compensation.

    Farrell, Polycarpou, Sharma & Dong (2009): q_c'' = 2 zeta omega (S_R(omega / (2 zeta)
    (S_M(q_d) - q_c)) - q_c') with zeta = 1, |q_c| <= q_max (S_M) and |q_c'| <= rate_max
    (S_R), so the pitch-rate command q_c and its derivative stay within what the pitch torque
    can follow. The compensation xi' = -k2 xi + (q_c - q_d) carries what the filter withheld;
    sigma_bar = sigma - xi replaces sigma in eq. (24) (docs/robust_law.md). Explicit Euler at
    the control rate; the first sample initialises q_c = S_M(q_d), q_c' = 0, xi = 0.
    """

    def __init__(self, omega: float, q_max: float, rate_max: float, k2: float) -> None:
        self.omega = omega  # rad/s, natural frequency
        self.q_max = q_max  # rad/s
        self.rate_max = rate_max  # rad/s^2
        self.k2 = k2  # 1/s, eq. (18)
        self.q_c: float | None = None
        self.q_c_dot = 0.0
        self.xi = 0.0  # rad
        self._q_d = 0.0  # raw command of the last step

    def update(self, h: float, q_d: float) -> tuple[float, float, float]:
        """(q_c, q_c_dot, xi) after a step of h [s] with the new raw command q_d [rad/s]."""
        q_lim = max(-self.q_max, min(self.q_max, q_d))  # S_M
        if self.q_c is None:
            self.q_c = q_lim
        elif h > 0.0:
            q_c, q_c_dot, om = self.q_c, self.q_c_dot, self.omega
            rate = max(-self.rate_max, min(self.rate_max, 0.5 * om * (q_lim - q_c)))  # S_R
            self.xi += h * (q_c - self._q_d - self.k2 * self.xi)  # compensation
            self.q_c = q_c + h * q_c_dot
            self.q_c_dot = q_c_dot + h * (2.0 * om * (rate - q_c_dot))
        self._q_d = q_d
        return self.q_c, self.q_c_dot, self.xi


@dataclass(frozen=True)
class CommandFilterGains:
    omega: float  # rad/s, guidance.cf_omega
    q_max: float  # rad/s, guidance.cf_q_max
    rate_max: float  # rad/s^2, guidance.cf_rate_max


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
    q_d: float  # rad/s, eq. (18) (command filter: its output q_c)
    q_d_dot: float  # rad/s^2
    sigma: float  # rad, nu_e - nu_los fed to eq. (24) (command filter: sigma - xi)


class LosGuidance:
    """Stateful LOS guidance: call :meth:`update` once per control step with the state."""

    def __init__(self, path: Path, gains: GuidanceGains, s0: float,
                 command_filter: CommandFilterGains | None = None) -> None:
        self.path = path
        self.g = gains
        self.s = s0
        self._s_dot = 0.0
        self._t: float | None = None
        self._alpha_diff = CriticallyDampedDifferentiator(gains.diff_omega)
        self._q_d_diff = CriticallyDampedDifferentiator(gains.diff_omega)
        cf = command_filter
        self._filter = (None if cf is None else
                        CommandFilter(cf.omega, cf.q_max, cf.rate_max, gains.k2))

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
        if self._filter is None:
            _, q_d_dot = self._q_d_diff.update(h, q_d)
        else:  # command filter: q_d, q_d_dot := q_c, q_c_dot; sigma := sigma_bar
            q_d, q_d_dot, xi = self._filter.update(h, q_d)
            sigma = sigma - xi
        U_d = g.U_d
        u_d = U_d * math.cos(alpha)  # eq. (20)
        u_d_dot = -U_d * math.sin(alpha) * alpha_dot
        self._s_dot = s_dot
        return GuidanceOutput(s, s_dot, x_F, z_F, nu_F, kappa, x_e, z_e, nu_e,
                              nu_los, nu_los_dot, U, U_F, alpha, alpha_dot, u_d, u_d_dot,
                              q_d, q_d_dot, sigma)


def command_filter_on(cfg: Mapping[str, object], law: str | None = None) -> bool:
    """guidance.command_filter: 'on', 'off', or 'auto' (on for the law 'robust' only)."""
    mode = str(cfg["guidance.command_filter"])
    return mode == "on" or (mode == "auto" and (law or str(cfg["controller.law"])) == "robust")


def guidance_from_config(cfg: Mapping[str, object], law: str | None = None) -> LosGuidance:
    """LOS guidance for the path and gains of a validated flat config.

    ``law`` overrides controller.law where guidance.command_filter is 'auto'.
    """
    g = {k: cfg[f"guidance.{k}"] for k in ("k1", "k2", "delta_z", "gamma", "U_d", "diff_omega")}
    cf = (CommandFilterGains(float(cfg["guidance.cf_omega"]), float(cfg["guidance.cf_q_max"]),
                             float(cfg["guidance.cf_rate_max"]))
          if command_filter_on(cfg, law) else None)
    return LosGuidance(path_from_config(cfg), GuidanceGains(**g), float(cfg["guidance.s0"]), cf)
