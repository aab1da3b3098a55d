"""Law ``fsmc`` in 3-D: the paper's fsmc (laws.fsmc, eq. (24) with the fuzzy-tuned gains of
eq. (29)) for surge and pitch, and the yaw counterpart of laws3d.smc with kappa_r tuned by
the same fuzzy rule on r_e, with the pitch axis's tuning (fuzzy.*_q: both are body rates;
docs/guidance3d.md)."""

from __future__ import annotations

from typing import Any, Mapping, NamedTuple, Sequence

from auv_common.numerics import sgn
from auv_fsmc_controller.fuzzy import FuzzyTuning, fuzzy_gain
from auv_fsmc_controller.laws.fsmc import Params as VerticalParams
from auv_fsmc_controller.laws.fsmc import State as VerticalState
from auv_fsmc_controller.laws.fsmc import params_from_config as vertical_params
from auv_fsmc_controller.laws.fsmc import start as vertical_start
from auv_fsmc_controller.laws.fsmc import step as vertical_step
from auv_fsmc_controller.laws3d import Control3Output
from auv_fsmc_controller.laws3d.yaw import YawModel, yaw_model_from_config, yaw_moment
from auv_vehicles.remus100 import RemusParams


class Params(NamedTuple):
    vertical: VerticalParams
    yaw: YawModel
    kappa_r0: float  # rad/s^2, kappa_r at the start (control3d.kappa_r)
    gamma_h: float  # guidance3d.gamma
    fuzzy_r: FuzzyTuning


class State(NamedTuple):
    vertical: VerticalState
    kappa_r: float  # rad/s^2
    delta_r: float  # last Delta kappa_r
    r_e: float  # rad/s, the last step's yaw-rate error (the fuzzy input's e[k-1])


def params_from_config(cfg: Mapping[str, Any], model: RemusParams) -> Params:
    vp = vertical_params(cfg)
    return Params(vp, yaw_model_from_config(cfg, model), float(cfg["control3d.kappa_r"]),
                  float(cfg["guidance3d.gamma"]), vp.fuzzy_q)


def start(p: Params) -> State:
    return State(vertical_start(p.vertical), p.kappa_r0, 0.0, 0.0)


def step(p: Params, st: State, t: float, y: Sequence[float], ref: Any
         ) -> tuple[State, Control3Output]:
    """Eq. (29) on each axis first (the new gains act at this step), then eq. (24) and the
    yaw moment."""
    vst, out = vertical_step(p.vertical, st.vertical, t,
                              (y[0], y[2], y[4], y[6], y[8], y[10]), ref)
    r_e = y[11] - ref.r_d
    kappa_r, d_r = st.kappa_r, st.delta_r
    if st.vertical.started:
        kappa_r, d_r = fuzzy_gain(p.fuzzy_r, t - st.vertical.t, kappa_r, d_r, st.r_e, r_e)
    ym = yaw_moment(p.yaw, y[11], ref.r_d, ref.r_d_dot, ref.sigma_h / p.gamma_h,
                    kappa_r * sgn(r_e))
    return (State(vst, kappa_r, d_r, r_e),
            Control3Output(out.tau_u, out.tau_q, ym.tau_r, out.saturated_u, out.saturated_q,
                           ym.saturated, ym.r_e, kappa_r))


def applied(p: Params, st: State, tau_u: float, tau_q: float, tau_r: float) -> State:
    return st
