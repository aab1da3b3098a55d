"""The yaw counterpart of eq. (24) that the 3-D laws robust, smc and fsmc share: the nominal
yaw model of the REMUS 100 (remus100.yaw_nominal) and the moment

    tau_r = -F_r(r) + m66 (r_d' - k5 r_e - a - b),   r_e = r - r_d,

with the law's own terms a (the sigma_h feedback) and b (robust: its disturbance estimate
d_r / m66; smc, fsmc: the switching term kappa_r sgn(r_e)), clipped to tau_r_max.
docs/guidance3d.md."""

from __future__ import annotations

from typing import Any, Mapping, NamedTuple

from auv_common.numerics import clip
from auv_vehicles.remus100 import RemusParams, yaw_nominal


class YawModel(NamedTuple):
    m66: float  # kg m^2, nominal yaw inertia
    d66: float  # N m s, nominal linear yaw damping
    dr2: float  # N m s^2, nominal quadratic yaw damping
    k5: float  # 1/s, yaw-rate gain
    tau_r_max: float  # N m


class YawMoment(NamedTuple):
    tau_r: float  # N m, clipped
    saturated: bool
    r_e: float  # rad/s
    mF_r: float  # N m, -F_r at this state


def yaw_model_from_config(cfg: Mapping[str, Any], model: RemusParams) -> YawModel:
    """The nominal yaw model fitted to ``model`` at guidance.U_d (+-0.3 rad/s, 41 rates),
    control3d.k5 and control3d.tau_r_max."""
    m66, d66, dr2 = yaw_nominal(model, float(cfg["guidance.U_d"]), 0.3, 41)
    return YawModel(m66, d66, dr2, float(cfg["control3d.k5"]), float(cfg["control3d.tau_r_max"]))


def yaw_terms(p: YawModel, r: float) -> float:
    """-F_r(x) of the nominal yaw model: d66 r + dr2 |r| r [N m]."""
    return p.d66 * r + p.dr2 * abs(r) * r


def yaw_moment(p: YawModel, r: float, r_d: float, r_d_dot: float, a: float, b: float
               ) -> YawMoment:
    """The module docstring's tau_r for yaw rate r and the reference (r_d, r_d_dot)."""
    r_e = r - r_d
    mF_r = yaw_terms(p, r)
    tau_r = mF_r + p.m66 * (r_d_dot - p.k5 * r_e - a - b)
    tr = clip(tau_r, -p.tau_r_max, p.tau_r_max)
    return YawMoment(tr, tr != tau_r, r_e, mF_r)
