"""Law ``smc``: eq. (24) with fixed gains kappa_u, kappa_q and the discontinuous sgn."""

from __future__ import annotations

from typing import Mapping, NamedTuple, Sequence

from auv_common.config import section
from auv_common.numerics import sgn
from auv_common.vehicle import Coefficients
from auv_fsmc_controller.nominal import (
    ControlOutput,
    Limits,
    Reference,
    pitch_moment,
    saturated_output,
    surge_force,
)


class Params(NamedTuple):
    n: Coefficients  # nominal model
    lim: Limits
    k3: float  # 1/s, surge-speed gain of eq. (23)
    k4: float  # 1/s, pitch-rate gain of eq. (23)
    kappa_u: float  # m/s^2, switching gain
    kappa_q: float  # rad/s^2
    gamma: float  # cross-term weight of V1 (guidance.gamma): eq. (24) feeds back sigma / gamma


class State(NamedTuple):
    t: float  # s, time of the last step (smc keeps nothing else)


def params_from_config(cfg: Mapping[str, object]) -> Params:
    c = section(cfg, "controller")
    return Params(Coefficients.from_mapping(section(cfg, "nominal")),
                  Limits(float(c["tau_u_max"]), float(c["tau_q_max"])), float(c["k3"]),
                  float(c["k4"]), float(c["kappa_u"]), float(c["kappa_q"]),
                  float(cfg["guidance.gamma"]))


def start(p: Params) -> State:
    return State(0.0)


def step(p: Params, st: State, t: float, x: Sequence[float], ref: Reference
         ) -> tuple[State, ControlOutput]:
    """Eq. (24): tau for the state x = (x, z, theta, u, w, q) at time t [s]."""
    _, _, theta, u, w, q = x
    u_e, q_e = u - ref.u_d, q - ref.q_d
    tau_u = surge_force(p.n, p.k3, u, w, q, ref, u_e, p.kappa_u * sgn(u_e))
    tau_q = pitch_moment(p.n, p.k4, theta, u, w, q, ref, q_e, ref.sigma / p.gamma,
                         p.kappa_q * sgn(q_e))
    return State(t), saturated_output(p.lim, tau_u, tau_q, u_e, q_e, p.kappa_u, p.kappa_q,
                                      0.0, 0.0)
