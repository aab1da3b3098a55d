"""The REMUS 100 as a vehicle of the closed loop (plant.model 'remus100').

Composes what the nodes run: the sim's plant, current and sensors
(:mod:`auv_sim_node.remus_sim`) and the controller's allocation with its heading hold
(:mod:`auv_fsmc_controller.actuation`), in the lockstep order: the law's (tau_u, tau_q) for
measured state k is allocated to actuator commands, which the plant follows for one period.
The vehicle state is (6-DOF state, actuators, current variation).
"""

from __future__ import annotations

from typing import Any, Mapping, NamedTuple

import numpy as np

from auv_common.paths import PathParams, frenet_errors, path_point
from auv_evaluation.metrics import actuator_metrics
from auv_fsmc_controller.actuation import AllocationParams, allocate, allocation_from_config
from auv_los_guidance.guidance import GuidanceOutput
from auv_sim_node.remus_sim import (
    CURRENT_COLUMN,
    RemusSim,
    remus_advance,
    remus_draws,
    remus_finite,
    remus_measure,
    remus_sim_from_config,
    remus_start,
    remus_water,
    vertical,
    white,
)

# Log columns of its own: the actuators' state at each step (docs/topics: /auv/actuators), and
# the fins' rates over the last period that derive() adds, as RemusPlant.rates gives them.
COLUMNS = ("delta_r", "delta_s", "n")  # rad, rad, rad/s
RATES = ("delta_r_dot", "delta_s_dot")  # rad/s


class RemusLoop(NamedTuple):
    sim: RemusSim
    alloc: AllocationParams
    dt: float  # s, the control period


def vehicle_measure(p: RemusLoop, v: Any, draws: Any, k: int) -> Any:
    """The measured (x, z, theta, u, w, q) at step k."""
    return vertical(remus_measure(p.sim, v[0], white(draws, k)))


def vehicle_water(p: RemusLoop, v: Any, draws: Any, k: int) -> tuple[float, float]:
    """The water track's (u_r, w_r) at step k (the body's velocity through the water)."""
    u_r, _, w_r = remus_water(p.sim, v[0], v[2], draws, k)
    return u_r, w_r


def vehicle_vertical(p: RemusLoop, v: Any) -> Any:
    """The true (x, z, theta, u, w, q)."""
    return vertical(v[0])


def vehicle_step(p: RemusLoop, t: float, v: Any, y: Any, water: Any, tau_u: float,
                 tau_q: float, draws: Any, k: int) -> Any:
    """Allocate the law's output at step k's measurement and water track (vehicle_water's
    (u_r, w_r)), then one period of the plant; and the wrench the allocation achieved
    (through its model)."""
    s, act, gm = v
    a = allocate(p.alloc, remus_measure(p.sim, s, white(draws, k)), water[0], act, tau_u,
                 tau_q, p.dt)
    return remus_advance(p.sim, t, s, act, gm, a.cmd, draws[k, CURRENT_COLUMN]), a.tau_u, a.tau_q


def vehicle_log(p: RemusLoop, v: Any, log: np.ndarray, k: int, col: int) -> None:
    """The actuators (delta_r, delta_s, n) of :data:`COLUMNS` into row k from column col."""
    act = v[1]
    log[k, col] = act[0]
    log[k, col + 1] = act[1]
    log[k, col + 2] = act[2]


def derive(traj: dict[str, np.ndarray], dt: float) -> dict[str, np.ndarray]:
    """The trajectory with the fins' rates over the last period (0 at the first row)."""
    for name, rate in zip(COLUMNS, RATES):
        a = traj[name]
        traj[rate] = np.concatenate(([0.0], (a[1:] - a[:-1]) / dt))
    return traj


def metrics(traj: Mapping[str, np.ndarray], p: RemusLoop, t_ss: float) -> dict[str, float]:
    """The stern plane's metrics (metrics.actuator_metrics) against the true model's limits."""
    return actuator_metrics(traj, t_ss, p.sim.model.delta_max_s, p.sim.model.fin_rate_max)


def vehicle_finite(v: Any) -> bool:
    return remus_finite(v[0], v[1], v[2])


def vehicle_errors(p: RemusLoop, path: PathParams, g: GuidanceOutput,
                   x: Any) -> tuple[float, float]:
    """Eq. (9) for the true position at guidance's virtual target (guidance saw the
    measured one)."""
    return frenet_errors(path_point(path, g.s), x[0], x[1])


def setup(cfg: Mapping[str, Any], n: int) -> tuple[RemusLoop, Any, np.ndarray]:
    """(parameters, initial vehicle state, draws) of n steps of a validated flat config."""
    sim = remus_sim_from_config(cfg)
    loop = RemusLoop(sim, allocation_from_config(cfg), float(cfg["sim.dt"]))
    return loop, remus_start(sim, cfg), remus_draws(cfg, n)
