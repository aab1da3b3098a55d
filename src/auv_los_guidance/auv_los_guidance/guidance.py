"""LOS guidance in the Serret–Frenet frame: eqs. (9), (10), (11), (14), (17), (18), (20).

ROS-free, plain floats and ``math`` (the compiled closed loop runs this same source).
:func:`guidance_step` advances the virtual target s and the differentiators that supply
alpha_dot and q_d_dot (the paper leaves these undefined: :func:`differentiate`), or the
command filter (:func:`command_filter`); :class:`LosGuidance` holds its state for the node.
"""

from __future__ import annotations

import math
from typing import Mapping, NamedTuple, Sequence

from auv_common.numerics import clip, sinc, wrap_angle
from auv_common.paths import Path, PathParams, frenet_errors, path_from_config, path_point


def sin_difference_quotient(a: float, b: float) -> float:
    """(sin a - sin b) / (a - b) of eq. (14), continuous at a = b where it equals cos b.

    Uses the identity 2 cos((a+b)/2) sin((a-b)/2) / (a-b) = cos((a+b)/2) sinc((a-b)/2),
    so it never divides by a small number (and is symmetric in a, b).
    """
    return math.cos(0.5 * (a + b)) * sinc(0.5 * (a - b))


def differentiate(omega: float, h: float, decay: float, y: float, y_dot: float, r: float
                  ) -> tuple[float, float]:
    """One step of the linear differentiator y'' = omega^2 (r - y) - 2 omega y'.

    (y, y') after h [s] with the new sample r held over the step (decay = exp(-omega h),
    :func:`differentiator_decay`): the exact solution exp(A h) of the critically damped
    filter, so y' is the derivative of r filtered at omega [rad/s] (causal; -40 dB/decade
    keeps sample-rate chatter out of y').
    """
    if not h > 0.0:
        return y, y_dot
    e = y - r
    e_new = decay * ((1.0 + omega * h) * e + h * y_dot)  # exp(A h) [e, y']
    return r + e_new, decay * (-omega * omega * h * e + (1.0 - omega * h) * y_dot)


def differentiator_decay(omega: float, h: float) -> float:
    """exp(-omega h): the decay of :func:`differentiate` over one step of h [s]."""
    return math.exp(-omega * h)


def command_filter(omega: float, q_max: float, rate_max: float, k2: float, h: float,
                   q_c: float, q_c_dot: float, xi: float, q_d_prev: float, q_d: float
                   ) -> tuple[float, float, float]:
    """One step of the magnitude- and rate-limited command filter with compensation.

    Farrell, Polycarpou, Sharma & Dong (2009): q_c'' = 2 zeta omega (S_R(omega / (2 zeta)
    (S_M(q_d) - q_c)) - q_c') with zeta = 1, |q_c| <= q_max (S_M) and |q_c'| <= rate_max
    (S_R), so the pitch-rate command q_c and its derivative stay within what the pitch torque
    can follow. The compensation xi' = -k2 xi + (q_c - q_d) carries what the filter withheld;
    sigma_bar = sigma - xi replaces sigma in eq. (24) (docs/robust_law.md). |xi| is held to
    q_max / k2, what a raw command twice the limit would leave (ours, not Farrell's: a raw
    command far beyond it for long, far off the path, would otherwise turn sigma_bar against
    sigma and steer away from the path). Explicit Euler at the control rate; returns (q_c,
    q_c_dot, xi) after h [s] with the new raw command.
    """
    if not h > 0.0:
        return q_c, q_c_dot, xi
    q_lim = clip(q_d, -q_max, q_max)  # S_M
    rate = clip(0.5 * omega * (q_lim - q_c), -rate_max, rate_max)  # S_R
    xi = clip(xi + h * (q_c - q_d_prev - k2 * xi), -q_max / k2, q_max / k2)  # compensation
    return q_c + h * q_c_dot, q_c_dot + h * (2.0 * omega * (rate - q_c_dot)), xi


class GuidanceParams(NamedTuple):
    k1: float  # 1/s, along-track gain of eq. (14)
    k2: float  # 1/s, elevation-error gain of eq. (14)
    delta_z: float  # m, LOS look-ahead of eq. (11)
    gamma: float  # rad^2/m^2, weight of the cross term in eq. (14); 1 is the paper's V1 (12)
    U_d: float  # m/s, desired resultant speed
    diff_omega: float  # rad/s, differentiator bandwidth for alpha_dot and q_d_dot
    command_filter: bool  # q_d through the command filter (law robust)
    cf_omega: float  # rad/s, command filter natural frequency
    cf_q_max: float  # rad/s, command filter magnitude limit
    cf_rate_max: float  # rad/s^2, command filter rate limit
    current_gain: float  # speed policy: U_d + current_gain * max(0, c_hat) (0: off)
    current_omega: float  # rad/s, bandwidth of the along-path current estimate c_hat


class GuidanceState(NamedTuple):
    """What the guidance carries from one step to the next."""

    started: bool  # a first sample has been taken
    t: float  # s, time of the last sample
    s: float  # virtual target parameter
    s_dot: float  # eq. (17) at the last sample
    alpha_y: float  # rad, differentiator of alpha: (y, y')
    alpha_y_dot: float
    q_y: float  # rad/s, differentiator of q_d: (y, y'); command filter: (q_c, q_c')
    q_y_dot: float
    xi: float  # rad, command filter compensation
    q_d_raw: float  # rad/s, eq. (18) of the last sample (the command filter's input)
    c_y: float  # m/s, the along-path current estimate c_hat, and its rate
    c_y_dot: float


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
    c_hat: float  # m/s, estimated current along the path, with the vehicle positive (0: off)
    U_d: float  # m/s, the desired speed the policy gives (guidance.U_d when it is off)


def guidance_start(s0: float) -> GuidanceState:
    """The state before the first sample, virtual target at s0."""
    return GuidanceState(False, 0.0, float(s0), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def target_rate(U_F: float, r_norm: float) -> float:
    """Eq. (17): s_dot of the virtual target for its speed U_F [m/s] along the path."""
    return U_F / r_norm


class PlaneOutput(NamedTuple):
    """One plane's LOS law at a step (:func:`plane_los`), with its filter states."""

    nu_los: float  # rad, eq. (11)
    nu_los_dot: float  # rad/s
    alpha_y: float  # differentiator of alpha: (y, y')
    alpha_dot: float  # rad/s
    q_y: float  # differentiator of q_d, or the command filter's q_c
    q_d: float  # rad/s, eq. (18) (command filter: q_c)
    q_d_dot: float  # rad/s^2
    xi: float  # rad, command filter compensation
    q_raw: float  # rad/s, eq. (18) before the command filter
    sigma: float  # rad, nu_e - nu_los (command filter: minus xi)


def plane_los(g: GuidanceParams, started: bool, h: float, alpha_y: float, alpha_y_dot: float,
              q_y: float, q_y_dot: float, xi: float, q_d_raw: float, x_e: float, z_e: float,
              nu_e: float, kappa: float, U: float, U_F: float, alpha: float) -> PlaneOutput:
    """Eqs. (10), (11), (18) in one plane, with the differentiators of alpha and q_d or the
    command filter, for the errors (x_e, z_e), the angle error nu_e, the path's curvature in
    the plane, the speed U, the virtual target's U_F of eq. (14) and the angle alpha between
    the body x axis and the velocity in the plane (the vertical plane's angle of attack; the
    horizontal plane maps onto this one: auv_los_guidance.guidance3d)."""
    delta_z = g.delta_z
    nu_los = math.atan(z_e / delta_z)  # eq. (11)
    z_e_dot = kappa * U_F * x_e - U * math.sin(nu_e)  # eq. (10)
    nu_los_dot = delta_z * z_e_dot / (z_e * z_e + delta_z * delta_z)
    decay = differentiator_decay(g.diff_omega, h)  # both differentiators share the step
    if started:
        a_y, alpha_dot = differentiate(g.diff_omega, h, decay, alpha_y, alpha_y_dot, alpha)
    else:  # a first sample initialises y = r, y' = 0
        a_y, alpha_dot = alpha, 0.0
    sigma = nu_e - nu_los
    q_d = (nu_los_dot + g.gamma * z_e * U * sin_difference_quotient(nu_e, nu_los)
           - g.k2 * sigma + alpha_dot + kappa * U_F)  # eq. (18)
    q_raw = q_d
    if not g.command_filter:
        if started:
            q_y, q_d_dot = differentiate(g.diff_omega, h, decay, q_y, q_y_dot, q_raw)
        else:
            q_y, q_d_dot = q_raw, 0.0
    else:  # q_d, q_d_dot := q_c, q_c_dot; sigma := sigma - xi
        if started:
            q_d, q_d_dot, xi = command_filter(g.cf_omega, g.cf_q_max, g.cf_rate_max, g.k2, h,
                                              q_y, q_y_dot, xi, q_d_raw, q_raw)
        else:
            q_d, q_d_dot = clip(q_raw, -g.cf_q_max, g.cf_q_max), 0.0
        q_y = q_d
        sigma = sigma - xi
    return PlaneOutput(nu_los, nu_los_dot, a_y, alpha_dot, q_y, q_d, q_d_dot, xi, q_raw, sigma)


def along_path_current(theta: float, du: float, dw: float, c_F: float, s_F: float) -> float:
    """m/s: the current's component along the path tangent (c_F, -s_F) of the (x, z) plane,
    for the body's velocity over ground minus its velocity through the water (du, dw) [m/s]
    at pitch theta (the current in body axes, rotated to the world's by theta)."""
    cth, sth = math.cos(theta), math.sin(theta)
    return (cth * du + sth * dw) * c_F + (sth * du - cth * dw) * s_F


def speed_policy(g: GuidanceParams, c_hat: float, c_hat_dot: float) -> tuple[float, float]:
    """(U_d, its rate): guidance.U_d raised by current_gain times the along-path current
    estimate where it follows the vehicle, so the vehicle flies faster through the water
    and its fins keep their authority (docs/remus100.md, "Speed policy")."""
    if g.current_gain > 0.0 and c_hat > 0.0:
        return g.U_d + g.current_gain * c_hat, g.current_gain * c_hat_dot
    return g.U_d, 0.0


def guidance_step(g: GuidanceParams, path: PathParams, st: GuidanceState, t: float,
                  state: Sequence[float], water: Sequence[float]
                  ) -> tuple[GuidanceState, GuidanceOutput]:
    """Guidance outputs at time t [s] for state (x, z, theta, u, w, q) and the water track's
    (u_r, w_r) [m/s] (the body's velocity through the water; (u, w) where none is measured),
    and the next state."""
    h = t - st.t if st.started else 0.0
    s = st.s + h * st.s_dot  # explicit Euler on eq. (17)
    x, z, theta, u, w, _ = state
    p = path_point(path, s)
    x_e, z_e = frenet_errors(p, x, z)  # eq. (9)
    U = math.sqrt(u * u + w * w)
    alpha = math.atan(w / u) if u > 0.0 else math.atan2(w, u)  # atan2(w, u)
    cos_alpha, sin_alpha = (u / U, w / U) if U > 0.0 else (1.0, 0.0)
    nu_e = wrap_angle(theta - alpha - p.nu_F)
    U_F = g.k1 * x_e + U * math.cos(nu_e)  # eq. (14)
    s_dot = target_rate(U_F, p.r_norm)
    o = plane_los(g, st.started, h, st.alpha_y, st.alpha_y_dot, st.q_y, st.q_y_dot, st.xi,
                  st.q_d_raw, x_e, z_e, nu_e, p.kappa, U, U_F, alpha)
    c_y, c_y_dot = 0.0, 0.0  # the policy off: no estimate (and none of its cost)
    if g.current_gain > 0.0:
        c = along_path_current(theta, u - water[0], w - water[1], p.c_F, p.s_F)
        if st.started:
            c_y, c_y_dot = differentiate(g.current_omega, h,
                                         differentiator_decay(g.current_omega, h), st.c_y,
                                         st.c_y_dot, c)
        else:
            c_y = c
    U_d, U_d_dot = speed_policy(g, c_y, c_y_dot)
    u_d = U_d * cos_alpha  # eq. (20)
    u_d_dot = U_d_dot * cos_alpha - U_d * sin_alpha * o.alpha_dot
    return (GuidanceState(True, t, s, s_dot, o.alpha_y, o.alpha_dot, o.q_y, o.q_d_dot, o.xi,
                          o.q_raw, c_y, c_y_dot),
            GuidanceOutput(s, s_dot, p.x_F, p.z_F, p.nu_F, p.kappa, x_e, z_e, nu_e, o.nu_los,
                           o.nu_los_dot, U, U_F, alpha, o.alpha_dot, u_d, u_d_dot, o.q_d,
                           o.q_d_dot, o.sigma, c_y, U_d))


class LosGuidance:
    """Stateful LOS guidance: call :meth:`update` once per control step with the state."""

    def __init__(self, path: Path, params: GuidanceParams, s0: float) -> None:
        self.path = path
        self.g = params
        self._path = path.params()  # type: ignore[attr-defined]
        self.state = guidance_start(s0)

    @property
    def s(self) -> float:
        """The virtual target parameter."""
        return self.state.s

    @s.setter
    def s(self, value: float) -> None:
        self.state = self.state._replace(s=float(value))

    def follow(self, path: Path, s: float) -> None:
        """A new path (a mission), the virtual target at ``s`` on it; the filters carry on."""
        self.path = path
        self._path = path.params()  # type: ignore[attr-defined]
        self.s = s

    def retune(self, cfg: Mapping[str, object]) -> None:
        """New gains from a validated config; path, virtual target and filters carry on."""
        self.g = guidance_params_from_config(cfg)

    def update(self, t: float, state: Sequence[float],
               water: Sequence[float] | None = None) -> GuidanceOutput:
        """Guidance outputs at time t [s] for state (x, z, theta, u, w, q) and the water
        track's (u_r, w_r) [m/s] (None: none measured, the current estimate stays 0)."""
        if water is None:
            water = (state[3], state[4])
        self.state, out = guidance_step(self.g, self._path, self.state, float(t), state, water)
        return out


def command_filter_on(cfg: Mapping[str, object], law: str | None = None) -> bool:
    """guidance.command_filter: 'on', 'off', or 'auto' (on for the law 'robust' only)."""
    mode = str(cfg["guidance.command_filter"])
    return mode == "on" or (mode == "auto" and (law or str(cfg["controller.law"])) == "robust")


def guidance_params(k1: float, k2: float, delta_z: float, gamma: float, U_d: float,
                    diff_omega: float, command_filter: bool = False, cf_omega: float = 40.0,
                    cf_q_max: float = 0.3, cf_rate_max: float = 1.0, current_gain: float = 0.0,
                    current_omega: float = 0.5) -> GuidanceParams:
    """GuidanceParams with every number a float (the compiled loop is typed on them)."""
    return GuidanceParams(float(k1), float(k2), float(delta_z), float(gamma), float(U_d),
                          float(diff_omega), bool(command_filter), float(cf_omega),
                          float(cf_q_max), float(cf_rate_max), float(current_gain),
                          float(current_omega))


def guidance_params_from_config(cfg: Mapping[str, object], law: str | None = None
                                ) -> GuidanceParams:
    """Gains of a validated flat config; ``law`` overrides controller.law where
    guidance.command_filter is 'auto'."""
    g = {k: cfg[f"guidance.{k}"] for k in ("k1", "k2", "delta_z", "gamma", "U_d", "diff_omega",
                                           "cf_omega", "cf_q_max", "cf_rate_max",
                                           "current_gain", "current_omega")}
    return guidance_params(command_filter=command_filter_on(cfg, law), **g)


def guidance_from_config(cfg: Mapping[str, object], law: str | None = None) -> LosGuidance:
    """LOS guidance for the path and gains of a validated flat config."""
    return LosGuidance(path_from_config(cfg), guidance_params_from_config(cfg, law),
                       float(cfg["guidance.s0"]))
