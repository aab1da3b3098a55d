"""Path-following metrics (docs/paper_notes.md, "What reproduces the paper"), accumulated online.

One accumulator, :class:`Metrics`, fed one row at a time by :func:`metrics_update`: the
compiled closed loop feeds it every step (memory O(1) per run, so a campaign is O(trials)),
and :func:`compute_metrics` feeds it the rows of a trajectory table (in-process or from a
bag). ROS-free, plain floats. Keys of the result are stable: every tool prints them.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, NamedTuple, Sequence

import numpy as np

REQUIRED = ("t", "z", "x_e", "z_e", "nu_e", "U", "z_F", "tau_u", "tau_q", "sat_u", "sat_q")

# The numeric metrics in the order metrics_values gives them.
METRIC_ARRAYS = ("s_e_max_ss", "nu_e_max_ss", "U_e_max_ss", "final_depth_error", "min_depth",
                 "max_depth", "tv_tau_u_ss", "tv_tau_q_ss", "energy_tau_u", "energy_tau_q",
                 "iae_s_e", "saturated_fraction")
METRIC_KEYS = ("law", "t_ss", *METRIC_ARRAYS)

# The bounds the steady-state metrics must stay under to reproduce the paper.
PAPER_BOUNDS = {"s_e_max_ss": 0.05, "nu_e_max_ss": 0.01, "U_e_max_ss": 0.05,
               "final_depth_error": 0.05}
# The REMUS 100's targets after the transient (docs/remus100.md): s_e, the stern plane never at
# its limit, its median rate; each met at <= the bound.
REMUS_BOUNDS = {"s_e_max_ss": 0.05, "stern_plane_at_limit_fraction": 0.0,
                "delta_s_rate_median_of_limit": 0.2}


class Metrics(NamedTuple):
    """The running metrics of one run after some rows (see :func:`metrics_update`)."""

    t_ss: float  # s, start of the steady-state window
    rows: float  # rows taken
    saturated: float  # rows with an actuator at its limit
    t: float  # s, time of the last row
    s_e: float  # m, the last row's s_e, tau_u, tau_q (left-rectangle integrals use them)
    tau_u: float
    tau_q: float
    depth_error: float  # m, |z - z_F| of the last row
    min_depth: float  # m
    max_depth: float  # m
    energy_u: float  # N^2 s, integral of tau_u^2
    energy_q: float  # N^2 m^2 s
    iae: float  # m s, integral of s_e
    t_first_ss: float  # s, time of the first row at or after t_ss (nan: none yet)
    s_e_max: float  # m, over the steady-state rows
    nu_e_max: float  # rad
    U_e_max: float  # m/s
    tv_u: float  # N, total variation of tau_u over the steady-state rows
    tv_q: float  # N m


def metrics_start(t_ss: float) -> Metrics:
    """No rows yet."""
    nan = math.nan
    return Metrics(float(t_ss), 0.0, 0.0, nan, nan, nan, nan, nan, math.inf, -math.inf, 0.0,
                   0.0, 0.0, nan, -math.inf, -math.inf, -math.inf, 0.0, 0.0)


def metrics_update(m: Metrics, t: float, z: float, z_F: float, s_e: float, nu_e: float,
                   U_e: float, tau_u: float, tau_q: float, saturated: bool) -> Metrics:
    """The metrics after one more row at time t [s] (rows in time order).

    Integrals are left rectangles (each row's value held until the next row: the inputs are
    a zero-order hold); total variation and maxima over the rows with t >= t_ss.
    """
    first = m.rows == 0.0
    dt = 0.0 if first else t - m.t
    energy_u = m.energy_u if first else m.energy_u + m.tau_u * m.tau_u * dt
    energy_q = m.energy_q if first else m.energy_q + m.tau_q * m.tau_q * dt
    iae = m.iae if first else m.iae + m.s_e * dt
    t_first_ss, s_e_max, nu_e_max, U_e_max = m.t_first_ss, m.s_e_max, m.nu_e_max, m.U_e_max
    tv_u, tv_q = m.tv_u, m.tv_q
    if t >= m.t_ss:
        if math.isnan(t_first_ss):
            t_first_ss = t
        else:
            tv_u += abs(tau_u - m.tau_u)
            tv_q += abs(tau_q - m.tau_q)
        s_e_max = max(s_e_max, s_e)
        nu_e_max = max(nu_e_max, abs(nu_e))
        U_e_max = max(U_e_max, abs(U_e))
    return Metrics(m.t_ss, m.rows + 1.0, m.saturated + (1.0 if saturated else 0.0), t, s_e,
                   tau_u, tau_q, abs(z - z_F), min(m.min_depth, z), max(m.max_depth, z),
                   energy_u, energy_q, iae, t_first_ss, s_e_max, nu_e_max, U_e_max, tv_u, tv_q)


def metrics_values(m: Metrics) -> tuple[float, ...]:
    """The numeric metrics in :data:`METRIC_ARRAYS` order (ss maxima inf if no row >= t_ss)."""
    has_ss = not math.isnan(m.t_first_ss)
    span = m.t - m.t_first_ss if has_ss else 0.0
    inf = math.inf
    return (m.s_e_max if has_ss else inf, m.nu_e_max if has_ss else inf,
            m.U_e_max if has_ss else inf, m.depth_error, m.min_depth, m.max_depth,
            m.tv_u / span if span > 0.0 else 0.0, m.tv_q / span if span > 0.0 else 0.0,
            m.energy_u, m.energy_q, m.iae, m.saturated / m.rows if m.rows > 0.0 else 0.0)


def metrics_dict(values: Sequence[float], law: str, t_ss: float) -> dict[str, Any]:
    """The metrics dict (keys :data:`METRIC_KEYS`) of :func:`metrics_values`."""
    out: dict[str, Any] = {"law": law, "t_ss": float(t_ss)}
    out.update({k: float(v) for k, v in zip(METRIC_ARRAYS, values)})
    return out


def steady_window(t_ss: float, t_end: float) -> tuple[float, str]:
    """(the steady-state window's start [s], '' or why it moved) for a run that ends at t_end
    [s]: t_ss, or the run's second half where t_ss is not before its end (a short run)."""
    if t_ss < t_end:
        return t_ss, ""
    start = 0.5 * t_end
    return start, (f"scenario.t_ss = {t_ss:g} s is not before the run's end at {t_end:g} s: "
                   f"the steady-state window is clamped to the run's second half, "
                   f"t >= {start:g} s")


def compute_metrics(traj: Mapping[str, np.ndarray], law: str, t_ss: float,
                    U_d: float) -> dict[str, float | str]:
    """The metrics dict (keys :data:`METRIC_KEYS`) of one run's trajectory table."""
    missing = [c for c in REQUIRED if c not in traj]
    if missing:
        raise KeyError(f"trajectory lacks column '{missing[0]}'")
    cols = [np.asarray(traj[c], dtype=float).tolist() for c in REQUIRED]
    t = cols[0]
    if len(t) == 0:
        raise ValueError("trajectory is empty")
    if not t[-1] >= t_ss:
        raise ValueError(f"run ends at t = {t[-1]:.3f} s, before t_ss = {t_ss} s")
    m = metrics_start(t_ss)
    for tk, z, x_e, z_e, nu_e, U, z_F, tau_u, tau_q, sat_u, sat_q in zip(*cols):
        m = metrics_update(m, tk, z, z_F, math.sqrt(x_e * x_e + z_e * z_e), nu_e, U - U_d,
                           tau_u, tau_q, sat_u > 0.0 or sat_q > 0.0)
    return metrics_dict(metrics_values(m), law, t_ss)


def spec_failures(metrics: Mapping[str, float | str],
                  bounds: Mapping[str, float] = PAPER_BOUNDS, inclusive: bool = False
                  ) -> list[str]:
    """Human-readable list of the bounds (default the paper's, met below the bound; or met at
    or below with ``inclusive``) that the metrics break (empty: all met)."""
    if inclusive:
        return [f"{k} = {metrics[k]:.4g} > {bound}" for k, bound in bounds.items()
                if not float(metrics[k]) <= bound]
    return [f"{k} = {metrics[k]:.4g} >= {bound}" for k, bound in bounds.items()
            if not float(metrics[k]) < bound]


AT_LIMIT = 0.99  # a fin within 1 % of its angle limit is at it (a first-order fin nears a
# clipped command without reaching it: 14.99 deg held for 100 s is at the 15 deg stop)


def actuator_metrics(traj: Mapping[str, np.ndarray], t_ss: float, delta_max_s: float,
                     fin_rate_max: float) -> dict[str, float]:
    """The stern plane over t >= t_ss of a run with actuators (remus100): its largest angle
    [rad], the fraction of steps at its limit ``delta_max_s`` [rad] (within 1 %,
    :data:`AT_LIMIT`), and its median rate [rad/s], also as a fraction of ``fin_rate_max``
    [rad/s]."""
    w = np.asarray(traj["t"]) >= t_ss
    delta_s = np.abs(np.asarray(traj["delta_s"], dtype=float)[w])
    rate = np.abs(np.asarray(traj["delta_s_dot"], dtype=float)[w])
    if not len(delta_s):  # a run that ended before t_ss: NaN, as metrics_dict gives
        return dict.fromkeys(("delta_s_max", "stern_plane_at_limit_fraction",
                              "delta_s_rate_median", "delta_s_rate_median_of_limit"), math.nan)
    median_rate = float(np.median(rate))
    return {"delta_s_max": float(np.max(delta_s)),
            "stern_plane_at_limit_fraction": float(np.mean(delta_s >= AT_LIMIT * delta_max_s)),
            "delta_s_rate_median": median_rate,
            "delta_s_rate_median_of_limit": median_rate / fin_rate_max}
