"""Allocation: the law's surge force, pitch and yaw moments -> propeller speed, fin angles.

ROS-free, plain floats and ``math`` (the compiled closed loop runs this source). It inverts
the thrust and fin-lift models of :mod:`auv_vehicles.remus100` (written once there) at the
measured surge speed, with the controller's nominal coefficients: a yaw moment of a 3-D law
(:func:`allocate3`), or the heading hold of the vertical-plane problem (:func:`allocate`).
Limits and rates are respected in the command: each fin angle within its limit and within one
step of its rate limit of the present angle, the propeller within its speed limit. What the
limited command gives through the same models is returned as achieved, with a bit per actuator
that could not deliver.
"""

from __future__ import annotations

from typing import Mapping, NamedTuple

from auv_common.numerics import clip, wrap_angle
from auv_vehicles import coefficients_from_config
from auv_vehicles.remus100 import (
    Actuators,
    RemusParams,
    State,
    propeller_for_thrust,
    propeller_thrust,
    remus_params,
    rudder_yaw_moment,
    stern_pitch_moment,
)


class AllocationParams(NamedTuple):
    """The controller's model of the vehicle and the heading hold."""

    model: RemusParams  # nominal coefficients (a campaign scales only the plant's)
    k_psi: float  # N m / rad, yaw moment per heading error
    k_r: float  # N m s / rad, yaw moment per yaw rate
    psi_d: float  # rad, heading held
    u_min: float  # m/s: below it the fins are taken to have no authority


class Allocation(NamedTuple):
    cmd: Actuators  # (delta_r [rad], delta_s [rad], n [rad/s]) commanded
    tau_u: float  # N, surge force the command gives (achieved)
    tau_q: float  # N m, pitch moment the command gives (achieved)
    tau_r: float  # N m, yaw moment the command gives (achieved)
    sat_u: bool  # the propeller could not give the force asked
    sat_q: bool  # the stern planes could not give the moment asked (limit, rate, speed)
    sat_r: bool  # the rudder could not give the moment asked (limit, rate, speed)


def fin_command(wanted: float, present: float, limit: float, max_change: float) -> float:
    """A fin angle [rad] as close to ``wanted`` as its angle limit and one step of its rate
    limit (``max_change`` = rate limit x dt) from the ``present`` angle allow."""
    return clip(clip(wanted, present - max_change, present + max_change), -limit, limit)


def fin_speed(u: float, u_min: float) -> float:
    """The surge speed [m/s] the fins' moments are computed at: u, no lower than u_min."""
    return u if u > u_min else u_min


def heading_hold(a: AllocationParams, y: State) -> float:
    """Yaw moment [N m] that holds the heading a.psi_d: PD on the measured heading and yaw
    rate (the vertical-plane problem's rudder)."""
    return -a.k_psi * wrap_angle(y[5] - a.psi_d) - a.k_r * y[11]


def allocate(a: AllocationParams, y: State, u_r: float, act: Actuators, tau_u: float,
             tau_q: float, dt: float) -> Allocation:
    """Actuator commands for surge force tau_u [N] and pitch moment tau_q [N m] (nose up
    positive) with the rudder on :func:`heading_hold`: :func:`allocate3`."""
    return allocate3(a, y, u_r, act, tau_u, tau_q, heading_hold(a, y), dt)


def allocate3(a: AllocationParams, y: State, u_r: float, act: Actuators, tau_u: float,
              tau_q: float, tau_r: float, dt: float) -> Allocation:
    """Actuator commands for surge force tau_u [N], pitch moment tau_q [N m] (nose up
    positive) and yaw moment tau_r [N m] (to starboard positive) at the measured 6-DOF state
    ``y``, the measured surge through the water u_r [m/s] (the water track's: what the fins'
    lift and the propeller's advance ratio depend on) and present actuators ``act``, over a
    step of dt [s]. The fins' moments per radian grow with u_r^2; below u_min they are taken
    at u_min and the moment asked is reported as not delivered."""
    p = a.model
    u = u_r
    u_fin = fin_speed(u, a.u_min)
    max_change = p.fin_rate_max * dt
    delta_s_wanted = tau_q / stern_pitch_moment(p, 1.0, u_fin)
    delta_s = fin_command(delta_s_wanted, act[1], p.delta_max_s, max_change)
    delta_r_wanted = tau_r / rudder_yaw_moment(p, 1.0, u_fin)
    delta_r = fin_command(delta_r_wanted, act[0], p.delta_max_r, max_change)
    n = clip(propeller_for_thrust(p, tau_u, u), -p.n_max, p.n_max)
    achieved_u = propeller_thrust(p, n, u)
    achieved_q = stern_pitch_moment(p, delta_s, u)
    achieved_r = rudder_yaw_moment(p, delta_r, u)
    tol = 1e-9
    return Allocation((delta_r, delta_s, n), achieved_u, achieved_q, achieved_r,
                      abs(achieved_u - tau_u) > tol * (1.0 + abs(tau_u)),
                      u < a.u_min or abs(delta_s - delta_s_wanted) > tol,
                      u < a.u_min or abs(delta_r - delta_r_wanted) > tol)


allocate.compile_inline = False  # docs/engine.md: compiled as a function of its own
allocate3.compile_inline = False


def allocation_params(model: RemusParams, cfg: Mapping[str, object]) -> AllocationParams:
    """The allocation of a validated flat config (``allocation.*``), for the nominal model."""
    return AllocationParams(model, float(cfg["allocation.k_psi"]),  # type: ignore[arg-type]
                            float(cfg["allocation.k_r"]), 0.0,  # type: ignore[arg-type]
                            float(cfg["allocation.u_min"]))  # type: ignore[arg-type]


def allocation_from_config(cfg: Mapping[str, object]) -> AllocationParams:
    """The controller node's allocation: the configured coefficient file's model (the
    nominal one) at sim.dt, and ``allocation.*``."""
    model = remus_params(coefficients_from_config(cfg), float(cfg["sim.dt"]),  # type: ignore
                         int(cfg["sim.substeps"]))  # type: ignore[arg-type]
    return allocation_params(model, cfg)
