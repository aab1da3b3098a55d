"""Errors against the path itself (nearest point), for bags of any stack. No ROS runtime.

A bag from another controller has the vehicle state and the wrench, not the suite's
virtual target. The errors are then taken at the path point nearest the vehicle, found by
:func:`auv_common.paths.track_nearest_s` (each sample's search starts at the previous
sample's s, so it follows the path instead of jumping to another part of it):
s_e = |p - P(s*)|, nu_e = theta - alpha - nu_F(s*) (wrapped), U_e = U - U_d. There x_e = 0
(the nearest point is the orthogonal projection), so eq. (9) gives z_e = the signed distance.
On the suite's own bags the same columns are computed beside the virtual-target ones.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from auv_common.numerics import wrap_angle
from auv_common.paths import Path, frenet_errors, nearest_s, path_end, track_nearest_s
from auv_evaluation.metrics import (
    METRIC_ARRAYS,
    METRIC_KEYS,
    metrics_start,
    metrics_update,
    metrics_values,
)

# Why a metric or figure is missing from a bag that has only state and wrench.
ABSENT_WITHOUT_GUIDANCE = {
    "s_e (virtual target, eq. 9)": "needs /guidance/frenet_error and /guidance/virtual_target "
                                   "(the suite's LOS guidance); s_e is taken at the nearest "
                                   "path point instead",
    "saturated_fraction": "needs /controller/gains (the suite controller's saturation bits)",
    "fig8_alpha.png": "needs alpha_dot from /guidance/feedforward",
    "fig10_gains.png": "needs kappa_u, kappa_q from /controller/gains",
}
SEARCH_SPAN = 100.0  # m of s either side of guidance.s0 for the first sample's global search


def nearest_columns(path: Path, x: np.ndarray, z: np.ndarray, theta: np.ndarray,
                    alpha: np.ndarray, s_guess: float) -> dict[str, np.ndarray]:
    """Nearest-point columns s, x_F, z_F, nu_F, x_e, z_e, nu_e of a track (x, z, theta, alpha).

    The first sample is searched over s_guess +- SEARCH_SPAN (up to a mission's end), the
    others from the previous sample's s.
    """
    if len(x) == 0:
        raise ValueError("no samples")
    lo = s_guess - SEARCH_SPAN
    if math.isfinite(path_end(path)):
        lo = max(lo, 0.0)
    s0 = nearest_s(path, float(x[0]), float(z[0]), lo, s_guess + SEARCH_SPAN)
    s = track_nearest_s(path, x.tolist(), z.tolist(), s0)
    cols: dict[str, list[float]] = {k: [] for k in ("x_F", "z_F", "nu_F", "x_e", "z_e", "nu_e")}
    for sk, xk, zk, th, al in zip(s, x.tolist(), z.tolist(), theta.tolist(), alpha.tolist()):
        p = path.point(sk)
        x_e, z_e = frenet_errors(p, xk, zk)  # eq. (9)
        for name, v in (("x_F", p.x_F), ("z_F", p.z_F), ("nu_F", p.nu_F), ("x_e", x_e),
                        ("z_e", z_e), ("nu_e", wrap_angle(th - al - p.nu_F))):
            cols[name].append(v)
    out = {"s": np.array(s)}
    out.update({k: np.array(v) for k, v in cols.items()})
    return out


def zoh(t_src: np.ndarray, y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """y sampled at times t holding the latest t_src <= t (NaN before the first)."""
    i = np.searchsorted(t_src, t, side="right") - 1
    out = y[np.clip(i, 0, len(y) - 1)].astype(float)
    out[i < 0] = np.nan
    return out


def _metrics(m) -> dict[str, float]:
    return dict(zip(METRIC_ARRAYS, metrics_values(m)))


def input_metrics(t: np.ndarray, tau_u: np.ndarray, tau_q: np.ndarray, t_ss: float,
                  t_end: float) -> dict[str, float]:
    """Total variation per second (t >= t_ss) and energy of the wrench's own samples.

    Energy is the left-rectangle integral of tau^2 with each sample held until the next
    (the last one until t_end, the last state), as the suite's metrics do; the total
    variation is over the wrench samples from t_ss on.
    """
    m = metrics_start(t_ss)
    for tk, u, q in zip(t.tolist(), tau_u.tolist(), tau_q.tolist()):
        m = metrics_update(m, tk, 0.0, 0.0, 0.0, 0.0, 0.0, u, q, False)
    tv = _metrics(m)
    held = _metrics(metrics_update(m, max(t_end, m.t), 0.0, 0.0, 0.0, 0.0, 0.0, m.tau_u,
                                   m.tau_q, False))
    return {"tv_tau_u_ss": tv["tv_tau_u_ss"], "tv_tau_q_ss": tv["tv_tau_q_ss"],
            "energy_tau_u": held["energy_tau_u"], "energy_tau_q": held["energy_tau_q"]}


def path_metrics(traj: Mapping[str, np.ndarray], t_ss: float, U_d: float) -> dict[str, float]:
    """Error metrics of the nearest-point columns (keys as in METRIC_KEYS)."""
    cols = [np.asarray(traj[k], dtype=float).tolist()
            for k in ("t", "z", "z_F", "x_e", "z_e", "nu_e", "U")]
    t = cols[0]
    if not t or not t[-1] >= t_ss:
        raise ValueError(f"run ends at t = {t[-1] if t else math.nan:.3f} s, "
                         f"before t_ss = {t_ss} s")
    m = metrics_start(t_ss)
    for tk, z, z_F, x_e, z_e, nu_e, U in zip(*cols):
        m = metrics_update(m, tk, z, z_F, math.sqrt(x_e * x_e + z_e * z_e), nu_e, U - U_d,
                           0.0, 0.0, False)
    out = _metrics(m)
    return {k: out[k] for k in ("s_e_max_ss", "nu_e_max_ss", "U_e_max_ss", "final_depth_error",
                                "min_depth", "max_depth", "iae_s_e")}


def state_wrench_evaluation(state_t: np.ndarray, state: np.ndarray, wrench_t: np.ndarray,
                            wrench: np.ndarray, path: Path, s_guess: float, t_ss: float,
                            U_d: float, law: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """(metrics, trajectory) of a run known only by its states and wrenches.

    ``state_t`` [s] and rows (x, z, theta, u, w, q); ``wrench_t`` [s] and rows (tau_u,
    tau_q), each sorted, on one time base. The trajectory holds the state columns, the
    nearest-point columns and the wrench held at the state times (figures 5, 6, 7, 9).
    """
    x, z, theta, u, w, q = (state[:, i] for i in range(6))
    traj: dict[str, np.ndarray] = {"t": state_t, "x": x, "z": z, "theta": theta, "u": u,
                                   "w": w, "q": q, "U": np.hypot(u, w),
                                   "alpha": np.arctan2(w, u)}
    traj.update(nearest_columns(path, x, z, theta, traj["alpha"], s_guess))
    traj["tau_u"] = zoh(wrench_t, wrench[:, 0], state_t)
    traj["tau_q"] = zoh(wrench_t, wrench[:, 1], state_t)
    metrics: dict[str, Any] = {"law": law, "t_ss": float(t_ss)}
    metrics.update(path_metrics(traj, t_ss, U_d))
    metrics.update(input_metrics(wrench_t, wrench[:, 0], wrench[:, 1], t_ss,
                                 float(state_t[-1])))
    metrics["saturated_fraction"] = None
    metrics = {k: metrics[k] for k in METRIC_KEYS}
    metrics["s_e_from"] = "nearest path point (tracked along the path)"
    metrics["absent"] = dict(ABSENT_WITHOUT_GUIDANCE)
    return metrics, traj


def side_by_side(traj: Mapping[str, np.ndarray], path: Path, s_guess: float, t_ss: float,
                 U_d: float, on_target: float = 1e-3) -> dict[str, Any]:
    """Nearest-point metrics of a suite trajectory beside its virtual-target ones.

    ``agreement``: the largest |s_e(target) - s_e(nearest)| over the samples where the
    virtual target sits on the nearest point (|x_e| < ``on_target`` m and
    |s(target) - s(nearest)| |r'| < ``on_target``), and over all samples;
    ``s_e_nearest_minus_target_max`` (<= 0 up to rounding: the nearest point is never
    farther) over the samples whose target is not past a mission's end.
    """
    near = nearest_columns(path, np.asarray(traj["x"]), np.asarray(traj["z"]),
                           np.asarray(traj["theta"]), np.asarray(traj["alpha"]), s_guess)
    mixed = dict(traj)
    mixed.update(near)
    out: dict[str, Any] = {"s_e_from": "nearest path point (tracked along the path)"}
    out.update(path_metrics(mixed, t_ss, U_d))
    se_target = np.hypot(traj["x_e"], traj["z_e"])
    se_near = np.hypot(near["x_e"], near["z_e"])
    r_norm = np.array([path.point(v).r_norm for v in np.asarray(traj["s"]).tolist()])
    on = (np.abs(traj["x_e"]) < on_target) & (np.abs(traj["s"] - near["s"]) * r_norm < on_target)
    diff = np.abs(se_target - se_near)
    out["s_e_diff_max"] = float(np.max(diff))
    out["s_e_diff_max_on_target"] = float(np.max(diff[on])) if on.any() else None
    out["samples_on_target"] = int(np.count_nonzero(on))
    inside = np.asarray(traj["s"]) <= path_end(path)  # a mission's last target may pass its end
    out["s_e_nearest_minus_target_max"] = float(np.max((se_near - se_target)[inside]))
    return out
