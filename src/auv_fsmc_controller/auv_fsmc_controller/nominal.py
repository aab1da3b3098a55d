"""Eq. (24) on the nominal model: its model terms and its two outputs, written once.

Every law of auv_fsmc_controller.laws is eq. (24) with its own robustifying term: the
switching term kappa sgn(e) of SMC / FSMC, a boundary layer, or an observed disturbance.
ROS-free, plain floats (the compiled closed loop runs this same source).
"""

from __future__ import annotations

import math
from typing import Mapping, NamedTuple, Protocol, Sequence

from auv_common.config import section
from auv_common.numerics import clip
from auv_common.vehicle import Coefficients


class Reference(Protocol):
    """What eq. (24) needs from the guidance (auv_los_guidance GuidanceOutput fits)."""

    alpha_dot: float  # rad/s
    u_d: float  # m/s
    u_d_dot: float  # m/s^2
    q_d: float  # rad/s
    q_d_dot: float  # rad/s^2
    sigma: float  # rad, nu_e - nu_los (command filter: minus its compensation xi)


class ControlOutput(NamedTuple):
    """One step of a law. ``kappa_u`` / ``kappa_q`` hold the law's robustifying gain:
    kappa of eq. (24) for smc, fsmc and smc_bl; the observed disturbance d_hat / m_bar for
    robust (both m/s^2 and rad/s^2); published on /controller/gains."""

    tau_u: float  # N, after saturation
    tau_q: float  # N m, after saturation
    u_e: float  # m/s
    q_e: float  # rad/s
    kappa_u: float  # m/s^2: kappa_u (smc, fsmc, smc_bl) or d_u_hat / m11_bar (robust)
    kappa_q: float  # rad/s^2: kappa_q, or d_q_hat / m33_bar
    delta_kappa_u: float  # m/s^3, fsmc's Delta kappa_u of eq. (29) (0 for the others)
    delta_kappa_q: float  # rad/s^3
    saturated_u: bool  # the actuator limit clipped tau_u
    saturated_q: bool


class Limits(NamedTuple):
    tau_u_max: float  # N, actuator limit (inf: none)
    tau_q_max: float  # N m


class Eq24(NamedTuple):
    """What every law's eq. (24) takes: the nominal model, the limits and the linear gains."""

    n: Coefficients  # nominal model
    lim: Limits
    k3: float  # 1/s, surge-speed gain of eq. (23)
    k4: float  # 1/s, pitch-rate gain of eq. (23)


def eq24_from_config(cfg: Mapping[str, object]) -> Eq24:
    """The nominal model, actuator limits and k3, k4 of a validated flat config."""
    return Eq24(Coefficients.from_mapping(section(cfg, "nominal")),
                Limits(float(cfg["controller.tau_u_max"]), float(cfg["controller.tau_q_max"])),
                float(cfg["controller.k3"]), float(cfg["controller.k4"]))


def surge_terms(n: Coefficients, u: float, w: float, q: float) -> float:
    """-F_u(x) of eq. (24): m22 w q + (d11 + du2 |u| + du3 u^2) u [N]."""
    return n.m22 * w * q + (n.d11 + n.du2 * abs(u) + n.du3 * u * u) * u


def pitch_terms(n: Coefficients, theta: float, u: float, w: float, q: float) -> float:
    """-F_q(x) of eq. (24): -(m22 - m11) u w + B l_cb sin(theta) + (d33 + ...) q [N m]."""
    return (-(n.m22 - n.m11) * u * w + n.B * n.l_cb * math.sin(theta)
            + (n.d33 + n.dq2 * abs(q) + n.dq3 * q * q) * q)


def tan_alpha(u: float, w: float) -> float:
    """tan of the angle of attack atan2(w, u) [-]."""
    return w / u if u != 0.0 else math.copysign(math.inf, w)


def surge_force(n: Coefficients, k3: float, u: float, w: float, q: float, ref: Reference,
                u_e: float, a_u: float) -> float:
    """Eq. (24), surge, before saturation, for the robustifying acceleration a_u [m/s^2]."""
    return surge_terms(n, u, w, q) + n.m11 * (
        ref.u_d_dot - (k3 + ref.alpha_dot * tan_alpha(u, w)) * u_e - a_u)


def pitch_moment(n: Coefficients, k4: float, theta: float, u: float, w: float, q: float,
                 ref: Reference, q_e: float, sigma_term: float, a_q: float) -> float:
    """Eq. (24), pitch, before saturation: sigma_term is the law's feedback on sigma (the
    paper's sigma / gamma), a_q its robustifying acceleration [rad/s^2]."""
    return pitch_terms(n, theta, u, w, q) + n.m33 * (ref.q_d_dot - k4 * q_e - sigma_term - a_q)


def tracking_errors(x: Sequence[float], ref: Reference) -> tuple[float, float]:
    """(u_e, q_e) = (u - u_d, q - q_d) of the state x = (x, z, theta, u, w, q)."""
    return x[3] - ref.u_d, x[5] - ref.q_d


def eq24(m: Eq24, x: Sequence[float], ref: Reference, u_e: float, q_e: float, a_u: float,
         a_q: float, sigma_term: float, kappa_u: float, kappa_q: float, delta_u: float = 0.0,
         delta_q: float = 0.0) -> ControlOutput:
    """Eq. (24) with a law's robustifying accelerations a_u, a_q and its feedback on sigma,
    clipped to the actuator limits; kappa_*, delta_* are reported as the law's gain."""
    _, _, theta, u, w, q = x
    tau_u = surge_force(m.n, m.k3, u, w, q, ref, u_e, a_u)
    tau_q = pitch_moment(m.n, m.k4, theta, u, w, q, ref, q_e, sigma_term, a_q)
    tu = clip(tau_u, -m.lim.tau_u_max, m.lim.tau_u_max)
    tq = clip(tau_q, -m.lim.tau_q_max, m.lim.tau_q_max)
    return ControlOutput(tu, tq, u_e, q_e, kappa_u, kappa_q, delta_u, delta_q,
                         tu != tau_u, tq != tau_q)
