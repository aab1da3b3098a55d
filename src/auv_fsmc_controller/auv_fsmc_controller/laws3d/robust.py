"""Law ``robust`` in 3-D: the vertical-plane law (laws.robust) for surge and pitch, and its
yaw counterpart: eq. (24)'s structure on the yaw rate, r_d and sigma_h of the horizontal
plane's LOS (auv_los_guidance.guidance3d), a disturbance observer fed with the yaw moment
the rudder achieved (docs/guidance3d.md)."""

from __future__ import annotations

from typing import Any, Mapping, NamedTuple, Sequence

from auv_fsmc_controller.laws.robust import Params as VerticalParams
from auv_fsmc_controller.laws.robust import State as VerticalState
from auv_fsmc_controller.laws.robust import applied as vertical_applied
from auv_fsmc_controller.laws.robust import params_from_config as vertical_params
from auv_fsmc_controller.laws.robust import start as vertical_start
from auv_fsmc_controller.laws.robust import step as vertical_step
from auv_fsmc_controller.laws3d import Control3Output
from auv_fsmc_controller.laws3d.yaw import YawModel, yaw_model_from_config, yaw_moment
from auv_fsmc_controller.observer import observer_start, observer_step
from auv_vehicles.remus100 import RemusParams


class Params(NamedTuple):
    vertical: VerticalParams
    yaw: YawModel
    sigma_gain_h: float  # 1/s^2, lambda_h on sigma_h
    dob_omega_r: float  # rad/s, yaw observer bandwidth


class State(NamedTuple):
    vertical: VerticalState
    started: bool
    t: float  # s
    p_r: float  # yaw observer state and estimate [N m]
    d_r: float
    tau_r: float  # N m, the yaw moment applied at the last step
    mF_r: float  # N m, -F_r at the last step's state


def params_from_config(cfg: Mapping[str, Any], model: RemusParams) -> Params:
    """The vertical law's parameters, the yaw model (laws3d.yaw) and control3d.*."""
    return Params(vertical_params(cfg), yaw_model_from_config(cfg, model),
                  float(cfg["control3d.sigma_gain_h"]), float(cfg["control3d.dob_omega_r"]))


def start(p: Params) -> State:
    return State(vertical_start(p.vertical), False, 0.0, 0.0, 0.0, 0.0, 0.0)


def step(p: Params, st: State, t: float, y: Sequence[float], ref: Any
         ) -> tuple[State, Control3Output]:
    """Surge and pitch by the vertical law on (x, z, theta, u, w, q); yaw:
    tau_r = -F_r + m66 (r_d' - k5 r_e - lambda_h sigma_h - d_r_hat / m66)."""
    vst, out = vertical_step(p.vertical, st.vertical, t,
                              (y[0], y[2], y[4], y[6], y[8], y[10]), ref)
    r = y[11]
    m66 = p.yaw.m66
    if st.started:
        p_r, d_r = observer_step(p.dob_omega_r, m66, t - st.t, st.p_r, st.d_r,
                                 st.tau_r - st.mF_r, r)
    else:
        p_r, d_r = observer_start(p.dob_omega_r, m66, r), 0.0
    ym = yaw_moment(p.yaw, r, ref.r_d, ref.r_d_dot, p.sigma_gain_h * ref.sigma_h, d_r / m66)
    return (State(vst, True, t, p_r, d_r, ym.tau_r, ym.mF_r),
            Control3Output(out.tau_u, out.tau_q, ym.tau_r, out.saturated_u, out.saturated_q,
                           ym.saturated, ym.r_e, d_r / m66))


def applied(p: Params, st: State, tau_u: float, tau_q: float, tau_r: float) -> State:
    """What the allocation achieved for the last output: what the observers integrate."""
    return State(vertical_applied(p.vertical, st.vertical, tau_u, tau_q), st.started,
                 st.t, st.p_r, st.d_r, tau_r, st.mF_r)
