"""Law ``smc_bl``: smc with sgn(e) replaced by sat(e / phi), a boundary layer (not in the
paper; a third, separately named law so that ``smc`` stays the paper's discontinuous one)."""

from __future__ import annotations

from typing import Mapping, NamedTuple, Sequence

from auv_common.numerics import clip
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
    kappa_u: float  # m/s^2
    kappa_q: float  # rad/s^2
    gamma: float  # guidance.gamma
    boundary_layer_u: float  # m/s, phi_u
    boundary_layer_q: float  # rad/s, phi_q


class State(NamedTuple):
    t: float  # s


def params_from_config(cfg: Mapping[str, object]) -> Params:
    return Params(eq24_from_config(cfg), float(cfg["controller.kappa_u"]),
                  float(cfg["controller.kappa_q"]), float(cfg["guidance.gamma"]),
                  float(cfg["controller.boundary_layer_u"]),
                  float(cfg["controller.boundary_layer_q"]))


def start(p: Params) -> State:
    return State(0.0)


def step(p: Params, st: State, t: float, x: Sequence[float], ref: Reference
         ) -> tuple[State, ControlOutput]:
    """Eq. (24) with sat(e / phi) in place of sgn(e)."""
    u_e, q_e = tracking_errors(x, ref)
    switch_u = clip(u_e / p.boundary_layer_u, -1.0, 1.0)
    switch_q = clip(q_e / p.boundary_layer_q, -1.0, 1.0)
    return State(t), eq24(p.eq, x, ref, u_e, q_e, p.kappa_u * switch_u, p.kappa_q * switch_q,
                          ref.sigma / p.gamma, p.kappa_u, p.kappa_q)
