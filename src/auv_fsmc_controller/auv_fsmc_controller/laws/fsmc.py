"""Law ``fsmc``: eq. (24) with kappa_u, kappa_q tuned by fuzzy logic, eq. (29); still sgn."""

from __future__ import annotations

from typing import Mapping, NamedTuple, Sequence

from auv_common.config import section
from auv_common.numerics import sgn
from auv_fsmc_controller.fuzzy import FuzzyTuning, fuzzy_gain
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
    kappa_u0: float  # m/s^2, kappa_u at the start (controller.kappa_u)
    kappa_q0: float  # rad/s^2
    gamma: float  # guidance.gamma
    fuzzy_u: FuzzyTuning
    fuzzy_q: FuzzyTuning


class State(NamedTuple):
    started: bool
    t: float  # s, time of the last step
    kappa_u: float  # m/s^2
    kappa_q: float  # rad/s^2
    delta_u: float  # last Delta kappa_u
    delta_q: float
    u_e: float  # m/s, error of the last step (the fuzzy input's e[k-1])
    q_e: float  # rad/s


def params_from_config(cfg: Mapping[str, object]) -> Params:
    f = section(cfg, "fuzzy")

    def tuning(axis: str) -> FuzzyTuning:
        return FuzzyTuning(float(f[f"kappa_{axis}_min"]), float(f[f"kappa_{axis}_max"]),
                           float(f[f"input_scale_{axis}"]), float(f[f"rate_{axis}"]),
                           float(f["width"]))

    return Params(eq24_from_config(cfg), float(cfg["controller.kappa_u"]),
                  float(cfg["controller.kappa_q"]), float(cfg["guidance.gamma"]),
                  tuning("u"), tuning("q"))


def start(p: Params) -> State:
    return State(False, 0.0, p.kappa_u0, p.kappa_q0, 0.0, 0.0, 0.0, 0.0)


def step(p: Params, st: State, t: float, x: Sequence[float], ref: Reference
         ) -> tuple[State, ControlOutput]:
    """Eq. (29) first (the new gains act at this step), then eq. (24)."""
    u_e, q_e = tracking_errors(x, ref)
    kappa_u, kappa_q, d_u, d_q = st.kappa_u, st.kappa_q, st.delta_u, st.delta_q
    if st.started:
        h = t - st.t
        kappa_u, d_u = fuzzy_gain(p.fuzzy_u, h, kappa_u, d_u, st.u_e, u_e)
        kappa_q, d_q = fuzzy_gain(p.fuzzy_q, h, kappa_q, d_q, st.q_e, q_e)
    return (State(True, t, kappa_u, kappa_q, d_u, d_q, u_e, q_e),
            eq24(p.eq, x, ref, u_e, q_e, kappa_u * sgn(u_e), kappa_q * sgn(q_e),
                 ref.sigma / p.gamma, kappa_u, kappa_q, d_u, d_q))
