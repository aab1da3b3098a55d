"""Law ``smc_bl``: smc with sgn(e) replaced by sat(e / phi), a boundary layer (not in the
paper; a third, separately named law so that ``smc`` stays the paper's discontinuous one)."""

from __future__ import annotations

from typing import Mapping, NamedTuple, Sequence

from auv_common.config import section
from auv_common.numerics import clip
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
    k3: float  # 1/s
    k4: float  # 1/s
    kappa_u: float  # m/s^2
    kappa_q: float  # rad/s^2
    gamma: float  # guidance.gamma
    boundary_layer_u: float  # m/s, phi_u
    boundary_layer_q: float  # rad/s, phi_q


class State(NamedTuple):
    t: float  # s


def params_from_config(cfg: Mapping[str, object]) -> Params:
    c = section(cfg, "controller")
    return Params(Coefficients.from_mapping(section(cfg, "nominal")),
                  Limits(float(c["tau_u_max"]), float(c["tau_q_max"])), float(c["k3"]),
                  float(c["k4"]), float(c["kappa_u"]), float(c["kappa_q"]),
                  float(cfg["guidance.gamma"]), float(c["boundary_layer_u"]),
                  float(c["boundary_layer_q"]))


def start(p: Params) -> State:
    return State(0.0)


def step(p: Params, st: State, t: float, x: Sequence[float], ref: Reference
         ) -> tuple[State, ControlOutput]:
    """Eq. (24) with sat(e / phi) in place of sgn(e)."""
    _, _, theta, u, w, q = x
    u_e, q_e = u - ref.u_d, q - ref.q_d
    switch_u = clip(u_e / p.boundary_layer_u, -1.0, 1.0)
    switch_q = clip(q_e / p.boundary_layer_q, -1.0, 1.0)
    tau_u = surge_force(p.n, p.k3, u, w, q, ref, u_e, p.kappa_u * switch_u)
    tau_q = pitch_moment(p.n, p.k4, theta, u, w, q, ref, q_e, ref.sigma / p.gamma,
                         p.kappa_q * switch_q)
    return State(t), saturated_output(p.lim, tau_u, tau_q, u_e, q_e, p.kappa_u, p.kappa_q,
                                      0.0, 0.0)
