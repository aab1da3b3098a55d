"""Law ``robust``: eq. (24) with the switching term replaced by disturbance observers fed
with the applied wrench (its own saturated output, or what a vehicle's actuators achieved:
:func:`applied`), and lambda sigma in place of sigma / gamma; with the guidance's command
filter (not in the paper; docs/robust_law.md)."""

from __future__ import annotations

from typing import Mapping, NamedTuple, Sequence

from auv_fsmc_controller.nominal import (
    ControlOutput,
    Eq24,
    Reference,
    eq24,
    eq24_from_config,
    pitch_terms,
    surge_terms,
    tracking_errors,
)
from auv_fsmc_controller.observer import observer_start, observer_step


class Params(NamedTuple):
    eq: Eq24
    dob_omega_u: float  # rad/s, surge observer bandwidth L_u
    dob_omega_q: float  # rad/s, pitch observer bandwidth L_q
    sigma_gain: float  # 1/s^2, lambda on sigma


class State(NamedTuple):
    started: bool
    t: float  # s, time of the last step
    p_u: float  # observer states p and estimates d_hat [N, N m]
    d_u: float
    p_q: float
    d_q: float
    tau_u: float  # the wrench applied at the last step [N, N m]
    tau_q: float
    mF_u: float  # -F(x) at the last step's state [N, N m]: the observers integrate tau + F
    mF_q: float


def params_from_config(cfg: Mapping[str, object]) -> Params:
    return Params(eq24_from_config(cfg), float(cfg["controller.dob_omega_u"]),
                  float(cfg["controller.dob_omega_q"]), float(cfg["controller.sigma_gain"]))


def start(p: Params) -> State:
    return State(False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def step(p: Params, st: State, t: float, x: Sequence[float], ref: Reference
         ) -> tuple[State, ControlOutput]:
    """Eq. (24) with kappa sgn(e) replaced by the observed disturbance d_hat / m_bar."""
    _, _, theta, u, w, q = x
    n = p.eq.n
    if st.started:
        h = t - st.t
        p_u, d_u = observer_step(p.dob_omega_u, n.m11, h, st.p_u, st.d_u, st.tau_u - st.mF_u,
                                 u)
        p_q, d_q = observer_step(p.dob_omega_q, n.m33, h, st.p_q, st.d_q, st.tau_q - st.mF_q,
                                 q)
    else:
        p_u, p_q = observer_start(p.dob_omega_u, n.m11, u), observer_start(p.dob_omega_q,
                                                                             n.m33, q)
        d_u = d_q = 0.0
    u_e, q_e = tracking_errors(x, ref)
    a_u, a_q = d_u / n.m11, d_q / n.m33
    out = eq24(p.eq, x, ref, u_e, q_e, a_u, a_q, p.sigma_gain * ref.sigma, a_u, a_q)
    return State(True, t, p_u, d_u, p_q, d_q, out.tau_u, out.tau_q, surge_terms(n, u, w, q),
                 pitch_terms(n, theta, u, w, q)), out


def applied(p: Params, st: State, tau_u: float, tau_q: float) -> State:
    """The wrench the actuators achieved for the last step's output [N, N m]: what the
    observers integrate (a vehicle with actuators: the allocation's, through its model)."""
    return State(st.started, st.t, st.p_u, st.d_u, st.p_q, st.d_q, tau_u, tau_q, st.mF_u,
                 st.mF_q)
