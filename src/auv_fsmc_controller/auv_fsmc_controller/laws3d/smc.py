"""Law ``smc`` in 3-D: the paper's smc (laws.smc, eq. (24) with fixed gains and sgn) for surge
and pitch, and its yaw counterpart on r_d and sigma_h of the horizontal plane's LOS
(laws3d.yaw): tau_r = -F_r + m66 (r_d' - k5 r_e - sigma_h / gamma_h - kappa_r sgn(r_e)),
gamma_h = guidance3d.gamma as eq. (24) has 1 / gamma (docs/guidance3d.md)."""

from __future__ import annotations

from typing import Any, Mapping, NamedTuple, Sequence

from auv_common.numerics import sgn
from auv_fsmc_controller.laws.smc import Params as VerticalParams
from auv_fsmc_controller.laws.smc import State as VerticalState
from auv_fsmc_controller.laws.smc import params_from_config as vertical_params
from auv_fsmc_controller.laws.smc import start as vertical_start
from auv_fsmc_controller.laws.smc import step as vertical_step
from auv_fsmc_controller.laws3d import Control3Output
from auv_fsmc_controller.laws3d.yaw import YawModel, yaw_model_from_config, yaw_moment
from auv_vehicles.remus100 import RemusParams


class Params(NamedTuple):
    vertical: VerticalParams
    yaw: YawModel
    kappa_r: float  # rad/s^2, yaw switching gain
    gamma_h: float  # the horizontal plane's cross-term weight (guidance3d.gamma)


class State(NamedTuple):
    vertical: VerticalState


def params_from_config(cfg: Mapping[str, Any], model: RemusParams) -> Params:
    return Params(vertical_params(cfg), yaw_model_from_config(cfg, model),
                  float(cfg["control3d.kappa_r"]), float(cfg["guidance3d.gamma"]))


def start(p: Params) -> State:
    return State(vertical_start(p.vertical))


def step(p: Params, st: State, t: float, y: Sequence[float], ref: Any
         ) -> tuple[State, Control3Output]:
    """Surge and pitch by laws.smc on (x, z, theta, u, w, q); yaw by the module's tau_r."""
    vst, out = vertical_step(p.vertical, st.vertical, t,
                              (y[0], y[2], y[4], y[6], y[8], y[10]), ref)
    r_e = y[11] - ref.r_d
    ym = yaw_moment(p.yaw, y[11], ref.r_d, ref.r_d_dot, ref.sigma_h / p.gamma_h,
                    p.kappa_r * sgn(r_e))
    return (State(vst), Control3Output(out.tau_u, out.tau_q, ym.tau_r, out.saturated_u,
                                       out.saturated_q, ym.saturated, ym.r_e, p.kappa_r))


def applied(p: Params, st: State, tau_u: float, tau_q: float, tau_r: float) -> State:
    return st
