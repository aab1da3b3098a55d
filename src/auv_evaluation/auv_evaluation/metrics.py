"""Path-following metrics of SPEC §5 from a trajectory table (in-process or from a bag).

A trajectory is a mapping of equal-length numpy arrays with at least the
columns in :data:`REQUIRED`. Keys of the result are stable: every tool prints them.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

REQUIRED = ("t", "z", "x_e", "z_e", "nu_e", "U", "z_F", "tau_u", "tau_q", "sat_u", "sat_q")

METRIC_KEYS = ("law", "t_ss", "s_e_max_ss", "nu_e_max_ss", "U_e_max_ss", "final_depth_error",
               "min_depth", "max_depth", "tv_tau_u_ss", "tv_tau_q_ss", "energy_tau_u",
               "energy_tau_q", "iae_s_e", "saturated_fraction")

# SPEC §5 bounds the steady-state metrics must stay under.
SPEC_BOUNDS = {"s_e_max_ss": 0.05, "nu_e_max_ss": 0.01, "U_e_max_ss": 0.05,
               "final_depth_error": 0.05}


def _integral(t: np.ndarray, y: np.ndarray) -> float:
    """Left-rectangle integral, matching zero-order-hold inputs."""
    if len(t) < 2:
        return 0.0
    return float(np.sum(y[:-1] * np.diff(t)))


def total_variation_rate(t: np.ndarray, y: np.ndarray) -> float:
    """Total variation of y per second over the span of t."""
    span = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    return float(np.sum(np.abs(np.diff(y))) / span) if span > 0 else 0.0


def compute_metrics(traj: Mapping[str, np.ndarray], law: str, t_ss: float,
                    U_d: float) -> dict[str, float | str]:
    """The metrics dict (keys :data:`METRIC_KEYS`) of one run."""
    missing = [c for c in REQUIRED if c not in traj]
    if missing:
        raise KeyError(f"trajectory lacks column '{missing[0]}'")
    t = np.asarray(traj["t"], dtype=float)
    if len(t) == 0:
        raise ValueError("trajectory is empty")
    ss = t >= t_ss
    if not ss.any():
        raise ValueError(f"run ends at t = {t[-1]:.3f} s, before t_ss = {t_ss} s")
    s_e = np.hypot(traj["x_e"], traj["z_e"])
    U_e = np.asarray(traj["U"]) - U_d
    z = np.asarray(traj["z"])
    tau_u, tau_q = np.asarray(traj["tau_u"]), np.asarray(traj["tau_q"])
    saturated = np.logical_or(np.asarray(traj["sat_u"]) > 0, np.asarray(traj["sat_q"]) > 0)
    return {
        "law": law,
        "t_ss": float(t_ss),
        "s_e_max_ss": float(np.max(s_e[ss])),
        "nu_e_max_ss": float(np.max(np.abs(traj["nu_e"][ss]))),
        "U_e_max_ss": float(np.max(np.abs(U_e[ss]))),
        "final_depth_error": float(abs(z[-1] - traj["z_F"][-1])),
        "min_depth": float(np.min(z)),
        "max_depth": float(np.max(z)),
        "tv_tau_u_ss": total_variation_rate(t[ss], tau_u[ss]),
        "tv_tau_q_ss": total_variation_rate(t[ss], tau_q[ss]),
        "energy_tau_u": _integral(t, tau_u ** 2),
        "energy_tau_q": _integral(t, tau_q ** 2),
        "iae_s_e": _integral(t, s_e),
        "saturated_fraction": float(np.mean(saturated)),
    }


def spec_failures(metrics: Mapping[str, float | str]) -> list[str]:
    """Human-readable list of SPEC §5 bounds the metrics break (empty: all met)."""
    return [f"{k} = {metrics[k]:.4g} >= {bound}" for k, bound in SPEC_BOUNDS.items()
            if not float(metrics[k]) < bound]
