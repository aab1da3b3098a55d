"""The simulated REMUS 100 (plant.model 'remus100'): the 6-DOF model of
:mod:`auv_vehicles.remus100` in an ocean current, seen through noisy sensors.

ROS-free, plain floats and ``math`` in the steps (the compiled closed loop runs this source).
The plant integrates the true state; the sensors add a constant bias and white noise per
measured quantity; the current's speed varies as a first-order Gauss-Markov process. Random
numbers are drawn before they are used, from the configured seeds (:func:`remus_draws`), so
one seed gives the same bits in the sim node, ``auv-offline`` and a campaign.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, NamedTuple

import numpy as np

from auv_common.config import section
from auv_vehicles.coefficients import true_coefficients_from_config
from auv_vehicles.remus100 import (
    Actuators,
    RemusParams,
    State,
    Vec3,
    current_ned,
    gauss_markov_step,
    measure,
    remus_params,
    remus_step,
    steady_propeller,
    water_velocity,
)

NOISE_COLUMNS = 12  # one white number per state quantity and step
CURRENT_COLUMN = NOISE_COLUMNS  # and one for the current's variation
WATER_COLUMN = CURRENT_COLUMN + 1  # and three from here for the water track (u_r, v_r, w_r)
DRAW_COLUMNS = WATER_COLUMN + 3


class RemusSim(NamedTuple):
    """The true vehicle, its current and its sensors."""

    model: RemusParams
    std: State  # white-noise std per state quantity
    bias: State  # constant bias per state quantity
    current_speed: float  # m/s, horizontal, mean
    current_direction: float  # rad, toward, clockwise from north
    current_vertical: float  # m/s, down positive
    gm_mu: float  # 1/s
    gm_sigma: float  # m/s^1.5
    dt: float  # s
    water_std: float  # m/s, the water track's white-noise std per axis
    water_bias: float  # m/s, its constant bias per axis


def white(draws: Any, k: int) -> State:
    """Step k's white numbers of the sensors (columns 0-11 of the draws)."""
    return (draws[k, 0], draws[k, 1], draws[k, 2], draws[k, 3], draws[k, 4], draws[k, 5],
            draws[k, 6], draws[k, 7], draws[k, 8], draws[k, 9], draws[k, 10], draws[k, 11])


def remus_measure(sp: RemusSim, s: State, w: State) -> State:
    """The measured 6-DOF state for true state ``s`` and white numbers ``w``."""
    return measure(s, w, sp.bias, sp.std)


def remus_water(sp: RemusSim, s: State, gm: float, draws: Any, k: int) -> Vec3:
    """The water track at step k: the body's velocity through the water (u_r, v_r, w_r)
    [m/s] in the present current, plus bias and step k's white noise (from WATER_COLUMN)."""
    u_r, v_r, w_r = water_velocity(s, remus_current(sp, gm))
    b, sd, j = sp.water_bias, sp.water_std, WATER_COLUMN
    return (u_r + b + sd * draws[k, j], v_r + b + sd * draws[k, j + 1],
            w_r + b + sd * draws[k, j + 2])


def vertical(s: State) -> tuple[float, float, float, float, float, float]:
    """(x, z, theta, u, w, q) of a 6-DOF state: what guidance and the laws see."""
    return s[0], s[2], s[4], s[6], s[8], s[10]


def remus_current(sp: RemusSim, gm: float) -> Vec3:
    """The NED current [m/s] with the Gauss-Markov variation ``gm`` [m/s] of its speed."""
    return current_ned(sp.current_speed + gm, sp.current_direction, sp.current_vertical)


def remus_advance(sp: RemusSim, t: float, s: State, act: Actuators, gm: float,
                  cmd: Actuators, w_gm: float) -> tuple[State, Actuators, float]:
    """One control period from time t: the vehicle in the present current, actuators toward
    ``cmd``; then the current's variation over the period for its white number w_gm."""
    s, act = remus_step(sp.model, t, s, act, cmd, remus_current(sp, gm))
    return s, act, gauss_markov_step(gm, sp.gm_mu, sp.gm_sigma, w_gm, sp.dt)


def remus_finite(s: State, act: Actuators, gm: float) -> bool:
    """Whether the state, the actuators and the current's variation are finite."""
    for i in range(12):
        if not math.isfinite(s[i]):
            return False
    return (math.isfinite(act[0]) and math.isfinite(act[1]) and math.isfinite(act[2])
            and math.isfinite(gm))


# -- set-up from a validated config (NumPy allowed: runs once) ----------------------------------

SENSOR_GROUPS = (("position", (0, 1)), ("depth", (2,)), ("attitude", (3, 4, 5)),
                 ("speed", (6, 7, 8)), ("rate", (9, 10, 11)))


def sensor_tuple(cfg: Mapping[str, Any], what: str) -> State:
    """The 12 per-quantity values of ``noise.<group>_<what>`` ('std' or 'bias')."""
    out = [0.0] * 12
    for group, indices in SENSOR_GROUPS:
        for i in indices:
            out[i] = float(cfg[f"noise.{group}_{what}"])
    return tuple(out)  # type: ignore[return-value]


def remus_sim_from_config(cfg: Mapping[str, Any],
                          coefficients: Mapping[str, float] | None = None) -> RemusSim:
    """The simulated vehicle of a validated flat config (``coefficients``: the true ones,
    default the configured file's scaled by ``plant.scale.*``)."""
    coeffs = true_coefficients_from_config(cfg) if coefficients is None else coefficients
    c = section(cfg, "current")
    return RemusSim(remus_params(coeffs, float(cfg["sim.dt"]), int(cfg["sim.substeps"])),
                    sensor_tuple(cfg, "std"), sensor_tuple(cfg, "bias"), float(c["speed"]),
                    float(c["direction"]), float(c["vertical"]), float(c["gm_mu"]),
                    float(c["gm_sigma"]), float(cfg["sim.dt"]),
                    float(cfg["noise.water_speed_std"]), float(cfg["noise.water_speed_bias"]))


def remus_start(sp: RemusSim, cfg: Mapping[str, Any]) -> tuple[State, Actuators, float]:
    """(state, actuators, current variation) at t = 0: the vertical-plane initial state of
    ``initial.*`` with no sway or roll, east position and heading those of a 3-D mission
    (path3d.initial.y, .psi; else 0), the fins at zero and the propeller at the speed that
    holds initial.u."""
    i = section(cfg, "initial")
    y0, psi0 = float(cfg.get("path3d.initial.y", 0.0)), float(cfg.get("path3d.initial.psi", 0.0))
    s = (float(i["x"]), y0, float(i["z"]), 0.0, float(i["theta"]), psi0, float(i["u"]), 0.0,
         float(i["w"]), 0.0, float(i["q"]), 0.0)
    return s, (0.0, 0.0, steady_propeller(sp.model, float(i["u"]))), 0.0


class RemusDraws:
    """The random numbers of a run, step by step, from the configured seeds: the sensors'
    from ``noise.seed``, the current's from ``current.seed``, the water track's from a stream
    spawned off ``noise.seed`` (numpy's PCG64; the first two as before the water track came).
    Row k of :func:`remus_draws` equals the k-th :meth:`next`."""

    def __init__(self, cfg: Mapping[str, Any]) -> None:
        seed = int(cfg["noise.seed"])
        self.noise = np.random.default_rng(seed)
        self.current = np.random.default_rng(int(cfg["current.seed"]))
        self.water = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,)))

    def next(self) -> np.ndarray:
        """One step's DRAW_COLUMNS numbers."""
        return np.concatenate((self.noise.standard_normal(NOISE_COLUMNS),
                               self.current.standard_normal(1),
                               self.water.standard_normal(DRAW_COLUMNS - WATER_COLUMN)))


def remus_draws(cfg: Mapping[str, Any], n: int) -> np.ndarray:
    """The random numbers of n steps, (n, DRAW_COLUMNS)."""
    d = RemusDraws(cfg)
    return np.concatenate((d.noise.standard_normal((n, NOISE_COLUMNS)),
                           d.current.standard_normal((n, 1)),
                           d.water.standard_normal((n, DRAW_COLUMNS - WATER_COLUMN))), axis=1)


class RemusPlant:
    """The sim node's REMUS 100: true state, actuators, current variation and the run's step
    counter k, with step k's random numbers drawn as the closed loop's row k."""

    def __init__(self, sim: RemusSim, cfg: Mapping[str, Any]) -> None:
        self.sim = sim
        self.state, self.act, self.gm = remus_start(sim, cfg)
        self.draws = RemusDraws(cfg)
        self.row = self.draws.next()[None, :]  # step k's numbers, as row 0 of a draws table
        self.rates = (0.0, 0.0)  # rad/s: the fins' mean rates over the last period
        self.k = 0

    @property
    def t(self) -> float:
        return self.k * self.sim.dt

    def measured(self) -> State:
        """What the sensors give at step k."""
        return remus_measure(self.sim, self.state, white(self.row, 0))

    def water(self) -> Vec3:
        """What the water track gives at step k (:func:`remus_water`)."""
        return remus_water(self.sim, self.state, self.gm, self.row, 0)

    def vertical(self) -> tuple[float, float, float, float, float, float]:
        """The true (x, z, theta, u, w, q)."""
        return vertical(self.state)

    def finite(self) -> bool:
        return remus_finite(self.state, self.act, self.gm)

    def step(self, cmd: Actuators) -> State:
        """One control period with the actuators driven toward ``cmd``; the new true state."""
        before = self.act
        self.state, self.act, self.gm = remus_advance(self.sim, self.t, self.state, self.act,
                                                      self.gm, cmd,
                                                      self.row[0, CURRENT_COLUMN])
        self.rates = ((self.act[0] - before[0]) / self.sim.dt,
                      (self.act[1] - before[1]) / self.sim.dt)
        self.k += 1
        self.row = self.draws.next()[None, :]
        return self.state


def remus_plant_from_config(cfg: Mapping[str, Any]) -> RemusPlant:
    """The sim node's REMUS 100 of a validated flat config, at its initial state."""
    return RemusPlant(remus_sim_from_config(cfg), cfg)
