"""Vertical-plane AUV plant: kinematics eq. (1), dynamics eq. (3), disturbances eq. (31).

ROS-free, plain floats and ``math`` (the compiled closed loop runs this same source). State
``(x, z, theta, u, w, q)`` in the paper's NED/FRD x–z plane: z is depth (down positive),
theta pitch (nose-up positive). :class:`PlantParams` holds everything the plant needs;
:func:`plant_step` advances one control period; :class:`Plant` is the sim node's holder.
"""

from __future__ import annotations

import math
from math import cos, sin
from typing import Mapping, NamedTuple

from auv_common.config import section
from auv_common.numerics import clip, rotate
from auv_common.vehicle import Coefficients

State = tuple[float, float, float, float, float, float]


class PlantParams(NamedTuple):
    """True coefficients (eq. 3), disturbance (eq. 31), actuator limits and time step."""

    c: Coefficients
    tau_Ex: float  # N, inertial-frame disturbance loads of eq. (31)
    tau_Ez: float  # N
    tau_Eq: float  # N m
    amplitude: float  # a of f(t) = 1 + a sin(omega t + phase)
    omega: float  # rad/s
    phase: float  # rad
    tau_u_max: float  # N, actuator limit (inf: none)
    tau_q_max: float  # N m
    dt: float  # s, one control period
    substeps: int  # RK4 steps per period


def loads(p: PlantParams, sin_phase: float) -> tuple[float, float, float]:
    """Eq. (31): (tau_Ex, tau_Ez, tau_Eq) f with f = 1 + a sin_phase, sin_phase the value of
    sin(omega t + phase) at the time wanted."""
    f = 1.0 + p.amplitude * sin_phase
    return p.tau_Ex * f, p.tau_Ez * f, p.tau_Eq * f


def disturbance(p: PlantParams, t: float) -> tuple[float, float, float]:
    """Eq. (31) at time t [s]: the loads with f(t) = 1 + a sin(omega t + phase)."""
    return loads(p, math.sin(p.omega * t + p.phase))


def derivative(c: Coefficients, theta: float, u: float, w: float, q: float, tau_u: float,
               tau_q: float, tau_E: tuple[float, float, float]) -> State:
    """Eq. (1) + eq. (3): d/dt (x, z, theta, u, w, q) for inputs tau_u [N], tau_q [N m] and
    the disturbance loads tau_E (x and z do not enter the right-hand side)."""
    return derivative_sc(c, inverse_masses(c), sin(theta), cos(theta), u, w, q, tau_u, tau_q,
                         tau_E)


def inverse_masses(c: Coefficients) -> tuple[float, float, float]:
    """(1 / m11, 1 / m22, 1 / m33) [1/kg, 1/kg, 1/(kg m^2)]."""
    return 1.0 / c.m11, 1.0 / c.m22, 1.0 / c.m33


def derivative_sc(c: Coefficients, inv_m: tuple[float, float, float], st: float, ct: float,
                  u: float, w: float, q: float, tau_u: float, tau_q: float,
                  tau_E: tuple[float, float, float]) -> State:
    """:func:`derivative` with the inverse masses and sin(theta), cos(theta) given (RK4
    forms the first once per step, and turns the angle per stage)."""
    inv_m11, inv_m22, inv_m33 = inv_m
    tau_Ex, tau_Ez, tau_Eq = tau_E
    x_dot = u * ct + w * st  # eq. (1)
    z_dot = -u * st + w * ct
    u_dot = (-c.m22 * w * q - (c.d11 + c.du2 * abs(u) + c.du3 * u * u) * u + tau_u
             + tau_Ex * ct - tau_Ez * st) * inv_m11  # eq. (3)
    w_dot = (c.m11 * u * q - (c.d22 + c.dw2 * abs(w) + c.dw3 * w * w) * w
             + tau_Ex * st + tau_Ez * ct) * inv_m22
    q_dot = ((c.m22 - c.m11) * u * w - (c.d33 + c.dq2 * abs(q) + c.dq3 * q * q) * q
             - c.B * c.l_cb * st + tau_q + tau_Eq) * inv_m33
    return x_dot, z_dot, q, u_dot, w_dot, q_dot


def rk4_step(p: PlantParams, t: float, s: State, tau_u: float, tau_q: float,
             h: float) -> State:
    """One classical RK4 step of length h [s] from time t, inputs held (zero-order hold).

    Stages k1..k4 at t, t + h/2, t + h/2, t + h. The sine and cosine of each stage's pitch,
    and of the disturbance phase at the three stage times, come from one library call each
    at t, turned by the stage's small increment (auv_common.numerics.rotate).
    """
    x, z, theta, u, w, q = s
    c, h2 = p.c, 0.5 * h
    inv_m = inverse_masses(c)
    st1, ct1 = sin(theta), cos(theta)
    phase = p.omega * t + p.phase
    sp, cp = sin(phase), cos(phase)
    tau_E_start = loads(p, sp)
    tau_E_mid = loads(p, rotate(sp, cp, p.omega * h2)[0])
    tau_E_end = loads(p, rotate(sp, cp, p.omega * h)[0])
    k1x, k1z, k1t, k1u, k1w, k1q = derivative_sc(c, inv_m, st1, ct1, u, w, q, tau_u, tau_q,
                                                 tau_E_start)
    st2, ct2 = rotate(st1, ct1, h2 * k1t)
    k2x, k2z, k2t, k2u, k2w, k2q = derivative_sc(c, inv_m, st2, ct2, u + h2 * k1u,
                                                 w + h2 * k1w, q + h2 * k1q, tau_u, tau_q,
                                                 tau_E_mid)
    st3, ct3 = rotate(st1, ct1, h2 * k2t)
    k3x, k3z, k3t, k3u, k3w, k3q = derivative_sc(c, inv_m, st3, ct3, u + h2 * k2u,
                                                 w + h2 * k2w, q + h2 * k2q, tau_u, tau_q,
                                                 tau_E_mid)
    st4, ct4 = rotate(st1, ct1, h * k3t)
    k4x, k4z, k4t, k4u, k4w, k4q = derivative_sc(c, inv_m, st4, ct4, u + h * k3u, w + h * k3w,
                                                 q + h * k3q, tau_u, tau_q, tau_E_end)
    h6 = h / 6.0
    return (x + h6 * (k1x + 2.0 * (k2x + k3x) + k4x),
            z + h6 * (k1z + 2.0 * (k2z + k3z) + k4z),
            theta + h6 * (k1t + 2.0 * (k2t + k3t) + k4t),
            u + h6 * (k1u + 2.0 * (k2u + k3u) + k4u),
            w + h6 * (k1w + 2.0 * (k2w + k3w) + k4w),
            q + h6 * (k1q + 2.0 * (k2q + k3q) + k4q))


def plant_step(p: PlantParams, t: float, s: State, tau_u: float, tau_q: float) -> State:
    """One control period from time t: inputs saturated to the actuator limits and held."""
    tau_u = clip(tau_u, -p.tau_u_max, p.tau_u_max)
    tau_q = clip(tau_q, -p.tau_q_max, p.tau_q_max)
    h = p.dt / p.substeps
    for i in range(p.substeps):
        s = rk4_step(p, t + i * h, s, tau_u, tau_q, h)
    return s


# -- the vehicle interface of the closed loop (auv_evaluation.closed_loop binds these) --------
# A vehicle is a module with these seven functions over its own parameter type and state; the
# paper's vehicle state is the measured state, with no sensors, actuators or random draws.


def vehicle_measure(p: PlantParams, v: State, draws: object, k: int) -> State:
    """What the stack sees at step k: (x, z, theta, u, w, q); here the true state."""
    return v


def vehicle_water(p: PlantParams, v: State, draws: object, k: int) -> tuple[float, float]:
    """The body's (u, w) through the water at step k: the paper's vehicle meets no current."""
    return v[3], v[4]


def vehicle_vertical(p: PlantParams, v: State) -> State:
    """The true (x, z, theta, u, w, q) of vehicle state ``v``, for the log and the metrics."""
    return v


def vehicle_step(p: PlantParams, t: float, v: State, y: State, water: object, tau_u: float,
                 tau_q: float, draws: object, k: int) -> tuple[State, float, float]:
    """One control period from time t with the law's (tau_u, tau_q) (:func:`plant_step`),
    and that wrench as achieved: the law's output is within the plant's limits."""
    return plant_step(p, t, v, tau_u, tau_q), tau_u, tau_q


def vehicle_log(p: PlantParams, v: State, log: object, k: int, col: int) -> None:
    """No log columns of its own: no actuators."""


def vehicle_finite(v: State) -> bool:
    """Whether every number of vehicle state ``v`` is finite."""
    return (math.isfinite(v[0]) and math.isfinite(v[1]) and math.isfinite(v[2])
            and math.isfinite(v[3]) and math.isfinite(v[4]) and math.isfinite(v[5]))


def vehicle_errors(p: PlantParams, path: object, g: object, x: State) -> tuple[float, float]:
    """The true (x_e, z_e): guidance's own, as it saw the true state."""
    return g.x_e, g.z_e  # type: ignore[attr-defined]


def plant_params(c: Coefficients, disturbance_loads: tuple[float, float, float] = (0.0, 0.0,
                 0.0), amplitude: float = 0.0, omega: float = 0.0, phase: float = 0.0,
                 dt: float = 0.01, substeps: int = 1, tau_u_max: float = math.inf,
                 tau_q_max: float = math.inf) -> PlantParams:
    """PlantParams with every number a float (the compiled loop is typed on them)."""
    tau_Ex, tau_Ez, tau_Eq = (float(v) for v in disturbance_loads)
    return PlantParams(Coefficients(*(float(v) for v in c)), tau_Ex, tau_Ez, tau_Eq,
                       float(amplitude), float(omega), float(phase), float(tau_u_max),
                       float(tau_q_max), float(dt), int(substeps))


def plant_params_from_config(cfg: Mapping[str, object]) -> PlantParams:
    """The true plant of a validated flat config (see auv_common.config)."""
    d = section(cfg, "disturbance")
    return plant_params(Coefficients.from_mapping(section(cfg, "plant")),
                        (d["tau_Ex"], d["tau_Ez"], d["tau_Eq"]), d["amplitude"], d["omega"],
                        d["phase"], cfg["sim.dt"], cfg["sim.substeps"],
                        cfg["controller.tau_u_max"], cfg["controller.tau_q_max"])


def initial_state(cfg: Mapping[str, object]) -> State:
    """(x, z, theta, u, w, q) at t = 0 of a validated flat config."""
    init = section(cfg, "initial")
    return tuple(float(init[k]) for k in ("x", "z", "theta", "u", "w", "q"))  # type: ignore


class Plant:
    """The simulated vehicle of the sim node: its parameters, state and step counter k."""

    def __init__(self, params: PlantParams, initial: State) -> None:
        self.p = params
        self.state: State = tuple(float(v) for v in initial)  # type: ignore[assignment]
        self.k = 0  # control steps done: the run's one step counter

    @property
    def t(self) -> float:
        """Time of the current state [s]."""
        return self.k * self.p.dt

    def vertical(self) -> State:
        """The true (x, z, theta, u, w, q): the state itself."""
        return self.state

    def finite(self) -> bool:
        return vehicle_finite(self.state)

    def step(self, tau_u: float, tau_q: float) -> State:
        """Integrate one control period with saturated, held inputs; return the new state."""
        self.state = plant_step(self.p, self.t, self.state, tau_u, tau_q)
        self.k += 1
        return self.state


def plant_from_config(cfg: Mapping[str, object]) -> Plant:
    """The sim node's plant for a validated flat config, at its initial state."""
    return Plant(plant_params_from_config(cfg), initial_state(cfg))
