"""3-D guidance on a path-tangential frame: the paper's LOS law in both planes, and ALOS.

ROS-free, plain floats and ``math`` (the compiled closed loop runs this source). One step
(:func:`guidance3_step`) advances the virtual target s and gives, at its point of the path
(auv_common.paths3d: R_p = R_z(chi_F) R_y(nu_F), errors (x_e, y_e, z_e)):

- **vertical plane**, the paper's eqs. (10), (11), (18) (:func:`guidance.plane_los`) on the
  flight-path error nu_e = theta - alpha - nu_F: nu_LOS, q_d, sigma, as the 2-D guidance;
- **horizontal plane**, the same function on the course error chi_e = psi + beta - chi_F with
  the cross-track error mirrored (z_e -> -y_e, kappa -> d chi_F / ds, alpha -> -beta):
  chi_LOS = -atan(y_e / Delta_h), r_d, sigma_h (docs/guidance3d.md derives the mapping);
- **the virtual target**, eq. (14) in 3-D: U_F = k1 x_e + (the velocity along the tangent);
- **ALOS** (Fossen & Aguiar 2024, Automatica 163, 111556; MSS toolbox ALOS3D.m):
  psi_ref = chi_F - beta_hat - atan2(y_e, Delta_h), theta_ref = nu_F + alpha_hat +
  atan2(z_e, Delta_v), the crab-angle estimates adapted as gamma Delta / sqrt(Delta^2 + e^2) e
  with their projection on |.| <= M; smoothed to (psi_d, r_d), (theta_d, q_d) for the
  autopilots of law pid_los.

The state is measured and 6-DOF: (x, y, z, phi, theta, psi, u, v, w, p, q, r), NED and body
FRD; u, v, w over ground (a DVL in bottom track), so chi and the flight-path angle are the
ground track's.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, NamedTuple, Sequence

from auv_common.numerics import wrap_angle
from auv_common.paths3d import Path3Params, path3_params, path_point3, track_errors
from auv_los_guidance.guidance import (
    GuidanceParams,
    differentiate,
    differentiator_decay,
    guidance_params,
    guidance_params_from_config,
    plane_los,
    target_rate,
)


class AlosParams(NamedTuple):
    delta_h: float  # m, horizontal look-ahead Delta_h
    delta_v: float  # m, vertical look-ahead Delta_v
    gamma_h: float  # adaptation gain of beta_hat [rad/(m s)]
    gamma_v: float  # adaptation gain of alpha_hat [rad/(m s)]
    bound: float  # rad, projection bound M on |alpha_hat|, |beta_hat|
    omega: float  # rad/s, bandwidth of the filter giving (theta_d, q_d), (psi_d, r_d)


class Guidance3Params(NamedTuple):
    k1: float  # 1/s, along-track gain of eq. (14)
    U_d: float  # m/s
    vertical: GuidanceParams  # the vertical plane's law (2-D guidance.* keys)
    horizontal: GuidanceParams  # the horizontal plane's (delta_z: Delta_h, k2, gamma, ...)
    alos: AlosParams


class Guidance3State(NamedTuple):
    started: bool
    t: float  # s
    s: float
    s_dot: float
    v_alpha_y: float  # vertical plane's filters (guidance.plane_los)
    v_alpha_y_dot: float
    v_q_y: float
    v_q_y_dot: float
    v_xi: float
    v_q_raw: float
    h_alpha_y: float  # horizontal plane's
    h_alpha_y_dot: float
    h_q_y: float
    h_q_y_dot: float
    h_xi: float
    h_q_raw: float
    alpha_hat: float  # rad, ALOS estimates
    beta_hat: float
    y_e: float  # m, the last step's errors (the ALOS update is forward Euler)
    z_e: float
    theta_d: float  # rad, filtered ALOS angles and their rates
    q_d: float
    psi_d: float
    r_d: float


class Guidance3Output(NamedTuple):
    s: float
    s_dot: float
    x_F: float  # m
    y_F: float
    z_F: float
    chi_F: float  # rad
    nu_F: float  # rad
    x_e: float  # m, along-track
    y_e: float  # m, cross-track (right of the tangent positive)
    z_e: float  # m, vertical-track (below positive)
    U: float  # m/s
    U_F: float  # m/s, eq. (14) in 3-D
    nu_e: float  # rad, vertical plane (the 2-D law's Reference fields follow)
    nu_los: float
    alpha: float
    alpha_dot: float
    u_d: float  # m/s, eq. (20)
    u_d_dot: float
    q_d: float  # rad/s, eq. (18)
    q_d_dot: float
    sigma: float
    chi_e: float  # rad, horizontal plane
    chi_los: float  # rad, -atan(y_e / Delta_h)
    psi_los: float  # rad, the heading it asks: chi_F + chi_los - beta
    beta: float
    r_d: float  # rad/s, eq. (18) in the horizontal plane
    r_d_dot: float
    sigma_h: float
    alpha_hat: float  # rad, ALOS
    beta_hat: float
    theta_ref: float
    psi_ref: float
    theta_d: float  # rad, filtered
    theta_d_rate: float  # rad/s
    psi_d: float
    psi_d_rate: float


def guidance3_start(s0: float) -> Guidance3State:
    """The state before the first sample, virtual target at s0."""
    return Guidance3State(False, 0.0, float(s0), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                          0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def alos_update(estimate: float, gain: float, delta: float, e: float, bound: float,
                h: float) -> float:
    """One forward-Euler step of an ALOS estimate: gain Delta / sqrt(Delta^2 + e^2) e, stopped
    while the estimate is beyond +-bound and the update would take it further (MSS ALOS3D.m's
    projection)."""
    rate = gain * delta / math.sqrt(delta * delta + e * e) * e
    if abs(estimate) > bound and estimate * rate > 0.0:
        rate = 0.0
    return estimate + h * rate


def along_track_speed(U: float, flight_path: float, chi_e: float, c_nu: float,
                      s_nu: float) -> float:
    """The velocity's component along the path tangent [m/s]: speed U on the flight-path
    angle and course error chi_e against a tangent of elevation nu_F (its cos and sin)."""
    return U * (math.cos(flight_path) * math.cos(chi_e) * c_nu + math.sin(flight_path) * s_nu)


def smooth_angle(omega: float, h: float, started: bool, y: float, y_dot: float,
                 ref: float) -> tuple[float, float]:
    """(angle, rate) of a reference angle through the critically damped filter of
    :func:`guidance.differentiate`, the reference unwrapped to the filter's angle."""
    if not started:
        return ref, 0.0
    r = y + wrap_angle(ref - y)
    return differentiate(omega, h, differentiator_decay(omega, h), y, y_dot, r)


def guidance3_step(g: Guidance3Params, path: Path3Params, st: Guidance3State, t: float,
                   y: Sequence[float]) -> tuple[Guidance3State, Guidance3Output]:
    """Guidance outputs at time t [s] for the measured 6-DOF state y, and the next state."""
    h = t - st.t if st.started else 0.0
    s = st.s + h * st.s_dot  # explicit Euler on eq. (17)
    x, yy, z, _, theta, psi, u, v, w = y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8]
    p = path_point3(path, s)
    x_e, y_e, z_e = track_errors(p, x, yy, z)
    U_v = math.sqrt(u * u + w * w)
    alpha = math.atan(w / u) if u > 0.0 else math.atan2(w, u)
    cos_alpha, sin_alpha = (u / U_v, w / U_v) if U_v > 0.0 else (1.0, 0.0)
    U_h = math.sqrt(u * u + v * v)
    beta = math.atan(v / u) if u > 0.0 else math.atan2(v, u)
    U = math.sqrt(u * u + v * v + w * w)
    nu_e = wrap_angle(theta - alpha - p.nu_F)
    chi_e = wrap_angle(psi + beta - p.chi_F)
    U_F = g.k1 * x_e + along_track_speed(U, theta - alpha, chi_e, p.c_nu, p.s_nu)  # eq. (14)
    s_dot = target_rate(U_F, p.r_norm)  # eq. (17)
    ov = plane_los(g.vertical, st.started, h, st.v_alpha_y, st.v_alpha_y_dot, st.v_q_y,
                   st.v_q_y_dot, st.v_xi, st.v_q_raw, x_e, z_e, nu_e, p.nu_rate, U_v, U_F,
                   alpha)
    oh = plane_los(g.horizontal, st.started, h, st.h_alpha_y, st.h_alpha_y_dot, st.h_q_y,
                   st.h_q_y_dot, st.h_xi, st.h_q_raw, x_e, -y_e, chi_e, p.chi_rate, U_h, U_F,
                   -beta)
    a = g.alos
    alpha_hat, beta_hat = st.alpha_hat, st.beta_hat
    if st.started:
        alpha_hat = alos_update(alpha_hat, a.gamma_v, a.delta_v, st.z_e, a.bound, h)
        beta_hat = alos_update(beta_hat, a.gamma_h, a.delta_h, st.y_e, a.bound, h)
    # ALOS's own LOS angles, on its look-aheads (not eq. (11)'s)
    psi_ref = wrap_angle(p.chi_F - beta_hat - math.atan2(y_e, a.delta_h))
    theta_ref = p.nu_F + alpha_hat + math.atan2(z_e, a.delta_v)
    theta_d, q_d = smooth_angle(a.omega, h, st.started, st.theta_d, st.q_d, theta_ref)
    psi_d, r_d = smooth_angle(a.omega, h, st.started, st.psi_d, st.r_d, psi_ref)
    U_d = g.U_d
    u_d = U_d * cos_alpha  # eq. (20)
    u_d_dot = -U_d * sin_alpha * ov.alpha_dot
    return (Guidance3State(True, t, s, s_dot, ov.alpha_y, ov.alpha_dot, ov.q_y, ov.q_d_dot,
                           ov.xi, ov.q_raw, oh.alpha_y, oh.alpha_dot, oh.q_y, oh.q_d_dot,
                           oh.xi, oh.q_raw, alpha_hat, beta_hat, y_e, z_e, theta_d, q_d,
                           psi_d, r_d),
            Guidance3Output(s, s_dot, p.x_F, p.y_F, p.z_F, p.chi_F, p.nu_F, x_e, y_e, z_e, U,
                            U_F, nu_e, ov.nu_los, alpha, ov.alpha_dot, u_d, u_d_dot, ov.q_d,
                            ov.q_d_dot, ov.sigma, chi_e, oh.nu_los,
                            wrap_angle(p.chi_F + oh.nu_los - beta), beta, oh.q_d, oh.q_d_dot,
                            oh.sigma, alpha_hat, beta_hat, theta_ref, psi_ref, theta_d, q_d,
                            psi_d, r_d))


def guidance3_params_from_config(cfg: Mapping[str, object]) -> Guidance3Params:
    """The 3-D guidance of a config of auv_common.params3d.load_config3: the vertical plane
    from ``guidance.*`` (its command filter as for law robust), the horizontal plane and
    ALOS from ``guidance3d.*``."""
    def f(name: str) -> float:
        return float(cfg[name])  # type: ignore[arg-type]

    vertical = guidance_params_from_config(cfg, "robust")
    horizontal = guidance_params(f("guidance.k1"), f("guidance3d.k2"), f("guidance3d.delta_h"),
                                 f("guidance3d.gamma"), f("guidance.U_d"),
                                 f("guidance.diff_omega"), bool(cfg["guidance3d.command_filter"]),
                                 f("guidance3d.cf_omega"), f("guidance3d.cf_r_max"),
                                 f("guidance3d.cf_rate_max"))
    return Guidance3Params(f("guidance.k1"), f("guidance.U_d"), vertical, horizontal,
                           AlosParams(f("guidance3d.alos_delta_h"), f("guidance3d.alos_delta_v"),
                                      f("guidance3d.alos_gamma_h"), f("guidance3d.alos_gamma_v"),
                                      f("guidance3d.alos_bound"), f("guidance3d.alos_omega")))


class LosGuidance3:
    """Stateful 3-D guidance (the node's): call :meth:`update` once per control step with the
    measured 12-state."""

    def __init__(self, path: Any, params: Guidance3Params, s0: float) -> None:
        self.path = path
        self.g = params
        self._path = path3_params(path)
        self.state = guidance3_start(s0)

    @property
    def s(self) -> float:
        """The virtual target parameter."""
        return self.state.s

    @property
    def s_end(self) -> float:
        """Where the mission ends (inf: the path has none)."""
        return self._path.s_end

    def retune(self, cfg: Mapping[str, object]) -> None:
        """New gains from a config of params3d.load_config3; path, virtual target and
        filters carry on."""
        self.g = guidance3_params_from_config(cfg)

    def update(self, t: float, y: Sequence[float]) -> Guidance3Output:
        """Guidance outputs at time t [s] for the measured state y."""
        self.state, out = guidance3_step(self.g, self._path, self.state, float(t), y)
        return out


def guidance3_from_config(cfg: Mapping[str, object]) -> LosGuidance3:
    """3-D guidance for the path and gains of a config of params3d.load_config3."""
    from auv_common.params3d import path3_from_config

    return LosGuidance3(path3_from_config(cfg), guidance3_params_from_config(cfg),
                        float(cfg["guidance.s0"]))  # type: ignore[arg-type]
