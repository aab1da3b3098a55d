"""Law ``smc``: eq. (24) with fixed gains kappa_u, kappa_q and the discontinuous sgn."""

from __future__ import annotations

from typing import Mapping, NamedTuple, Sequence

from auv_common.numerics import sgn
from auv_fsmc_controller.nominal import (
    ControlOutput,
    Eq24,
    Reference,
    eq24,
    eq24_from_config,
    tracking_errors,
)


class Params(NamedTuple):
    eq: Eq24
    kappa_u: float  # m/s^2, switching gain
    kappa_q: float  # rad/s^2
    gamma: float  # cross-term weight of V1 (guidance.gamma): eq. (24) feeds back sigma / gamma


class State(NamedTuple):
    t: float  # s, time of the last step (smc keeps nothing else)


def params_from_config(cfg: Mapping[str, object]) -> Params:
    return Params(eq24_from_config(cfg), float(cfg["controller.kappa_u"]),
                  float(cfg["controller.kappa_q"]), float(cfg["guidance.gamma"]))


def start(p: Params) -> State:
    return State(0.0)


def step(p: Params, st: State, t: float, x: Sequence[float], ref: Reference
         ) -> tuple[State, ControlOutput]:
    """Eq. (24): tau for the state x = (x, z, theta, u, w, q) at time t [s]."""
    u_e, q_e = tracking_errors(x, ref)
    return State(t), eq24(p.eq, x, ref, u_e, q_e, p.kappa_u * sgn(u_e), p.kappa_q * sgn(q_e),
                          ref.sigma / p.gamma, p.kappa_u, p.kappa_q)
