"""What one trial of a campaign runs and how it is judged, by the kind of its base config.

A 2-D config (auv_common.config) runs auv-offline's closed loop and meets its vehicle's bounds
after t_ss (auv_evaluation.vehicles); a 3-D mission (auv_common.params3d) runs auv-mission3d's
loop and meets the per-leg targets of auv_evaluation.mission3d, and must end its mission. The
report reads its columns, labels and failure modes from here.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, NamedTuple

from auv_common.config import SCHEMA
from auv_common.params3d import LAWS3, is_3d

Record = Mapping[str, Any]


class Scoring(NamedTuple):
    kind: str  # "2d" | "3d"
    law_sets: Mapping[str, tuple[str, ...]]  # the campaign file's ``law`` choices
    run: Callable[[Mapping[str, Any], str], tuple[dict[str, Any], float, str]]
    metrics: tuple[str, ...]  # a trial record's metric columns
    bounds: Mapping[str, float]  # what a trial must meet
    inclusive: bool  # met at (True) or only below (False) the bound
    bounds_name: str
    bound_labels: Mapping[str, str]
    primary: tuple[str, str]  # (metric, label): sensitivity, histogram, scatter
    percentiles: tuple[tuple[str, str], ...]  # (metric, label) per percentile table
    worst_columns: tuple[tuple[str, str], ...]  # the worst-trial tables' metrics
    lost: tuple[str, float, str]  # (metric, limit, meaning): at or beyond it, lost control
    saturation: str  # the metric the 'lost control' row gives the median of
    must_complete: bool  # a trial that does not end its mission fails
    tool: str  # the command that runs one draw outside the campaign


LAWS2 = SCHEMA["controller.law"].choices
LAW_SETS2 = {"both": ("smc", "fsmc"), "all": ("smc", "fsmc", "robust"),
             **{law: (law,) for law in LAWS2}}
LAW_SETS3 = {"all": LAWS3, **{law: (law,) for law in LAWS3}}
ALL_LAW_SETS = tuple(dict.fromkeys((*LAW_SETS2, *LAW_SETS3)))

_BOUND_LABELS = {"s_e_max_ss": "s_e < 0.05 m", "nu_e_max_ss": "\\|ν_e\\| < 0.01 rad",
                 "U_e_max_ss": "\\|U_e\\| < 0.05 m/s", "final_depth_error": "final depth < 0.05 m",
                 "stern_plane_at_limit_fraction": "stern plane never at its limit",
                 "delta_s_rate_median_of_limit": "median stern-plane rate ≤ 20 % of its limit",
                 "max_cross_track": "cross-track < 0.1 m", "max_depth_error": "depth < 0.1 m",
                 "fins_at_limit_fraction": "fins never at their limits"}


def _scoring2(model: str) -> Scoring:
    from auv_evaluation.closed_loop import run_metrics
    from auv_evaluation.metrics import METRIC_ARRAYS
    from auv_evaluation.vehicles import vehicle

    v = vehicle(model)
    return Scoring(
        "2d", LAW_SETS2, run_metrics,
        tuple(dict.fromkeys(("t_ss", *METRIC_ARRAYS, *v.bounds))), v.bounds, v.inclusive,
        v.bounds_name, _BOUND_LABELS, ("s_e_max_ss", "max s_e, t ≥ t_ss [m]"),
        (("s_e_max_ss", "max s_e, t ≥ t_ss [m]"),
         ("tv_tau_u_ss", "total variation rate of τ_u, t ≥ t_ss [N/s]"),
         ("tv_tau_q_ss", "total variation rate of τ_q, t ≥ t_ss [N·m/s]")),
        (("s_e_max_ss", "max s_e [m]"), ("nu_e_max_ss", "max \\|ν_e\\| [rad]"),
         ("U_e_max_ss", "max \\|U_e\\| [m/s]"), ("final_depth_error", "final depth err [m]")),
        ("nu_e_max_ss", 0.5, "max \\|ν_e\\| after t_ss ≥ 0.5 rad (the vehicle pitched away "
         "from the path or tumbled)"), "saturated_fraction", False, "auv-offline")


def _scoring3() -> Scoring:
    from auv_evaluation.mission3d import BOUNDS3, METRICS3, run_metrics3

    return Scoring(
        "3d", LAW_SETS3, run_metrics3, METRICS3, BOUNDS3, True,
        "the 3-D mission's targets on every leg", _BOUND_LABELS,
        ("max_cross_track", "max cross-track on a leg [m]"),
        (("max_cross_track", "max cross-track on a leg [m]"),
         ("max_depth_error", "max depth error on a leg [m]"),
         ("max_rudder", "largest rudder angle on a leg [rad]"),
         ("max_stern", "largest stern-plane angle on a leg [rad]")),
        (("max_cross_track", "max cross-track [m]"), ("max_depth_error", "max depth err [m]"),
         ("fins_at_limit_fraction", "fins at limit"), ("legs_scored", "legs scored")),
        ("max_cross_track", 20.0, "max cross-track on a leg ≥ 20 m (the ALOS look-ahead: off "
         "the path rather than tracking it), or the mission not ended"),
        "fins_at_limit_fraction", True, "auv-mission3d")


def scoring(base: Mapping[str, Any]) -> Scoring:
    """The scoring of a validated base config: 3-D when it holds a 3-D mission."""
    return _scoring3() if is_3d(base) else _scoring2(str(base["plant.model"]))
