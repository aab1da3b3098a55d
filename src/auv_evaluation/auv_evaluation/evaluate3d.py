"""auv-evaluate for a 3-D mission (a params file with path3d.*, docs/guidance3d.md).

The bag's 6-DOF states (the true ones where the sim recorded them, /auv/state_true, else the
state topic of another stack), the virtual target's s (/guidance/virtual_target), the fins
and the propeller (/auv/actuators); y_e and z_e of the true position at the target's s, as
the in-process log has them; scored leg by leg with auv-mission3d's own functions
(closed_loop3d.leg_metrics, path_metrics): a suite bag's metrics are auv-mission3d's for the
same run. A bag of another stack (state, optional actuators) gets s as the nearest point of
the path, tracked along it from guidance.s0 (it must start within a few metres of the path's
start), and the errors at that point (auv_common.paths3d.track_errors); what it lacks is
listed under ``absent``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from auv_common import frames as fr
from auv_common.params3d import path3_from_config
from auv_common.paths3d import nearest_s3, path3_params, path_point3, track_errors
from auv_evaluation.bag import (
    STATE6,
    TOPIC_ACTUATORS,
    TOPIC_HORIZONTAL_ERROR,
    TOPIC_STATE,
    TOPIC_STATE_TRUE,
    TOPIC_VIRTUAL_TARGET,
    BagError,
    read_bag,
    read_state6,
)
from auv_evaluation.mission3d import score, worst_leg
from auv_sim_node.remus_sim import remus_sim_from_config

FIN_METRICS = ("max_rudder", "max_stern", "rudder_at_limit", "stern_at_limit",
               "fins_at_limit_fraction")
SEARCH_BACK, SEARCH_AHEAD = 2.0, 5.0  # m of s around the last nearest point, plus the travel


def _column(rows: Mapping[int, tuple[float, ...]], stamps: list[int], i: int) -> np.ndarray:
    return np.array([rows[k][i] if k in rows else math.nan for k in stamps], dtype=float)


def tracked_nearest(path: Any, t: np.ndarray, xyz: np.ndarray, s0: float, speed: float
                    ) -> np.ndarray:
    """s of the nearest path point to each position, searched from the last one's back
    SEARCH_BACK m to ahead the distance ``speed`` [m/s] covers plus SEARCH_AHEAD m."""
    s = np.empty(len(t))
    last = float(s0)
    for i, (x, y, z) in enumerate(xyz):
        dt = t[i] - t[i - 1] if i else 0.0
        last = nearest_s3(path, x, y, z, max(0.0, last - SEARCH_BACK),
                          last + speed * dt + SEARCH_AHEAD)
        s[i] = last
    return s


def trajectory3(bag: Path, cfg: Mapping[str, Any], path: Any,
                rename: Mapping[str, str] | None = None, frames: fr.Convention | None = None
                ) -> tuple[dict[str, np.ndarray], dict[str, str], str]:
    """(trajectory columns, what is absent with why, the last /sim/status) of a 3-D
    mission's bag on ``path`` (the 3-D path of ``cfg``)."""
    contents = read_bag(bag, require=False, rename=rename, frames=frames)
    suite = bool(contents.rows[TOPIC_HORIZONTAL_ERROR])
    topic = TOPIC_STATE_TRUE if contents.rows[TOPIC_STATE_TRUE] else TOPIC_STATE
    own = {v: k for k, v in (rename or {}).items()}.get(topic, topic)
    stamps_ns, X = read_state6(bag, own, frames)
    if len(stamps_ns) < 2:
        raise BagError(f"{bag}: topic {own} has {len(stamps_ns)} distinct stamp(s)")
    stamps = stamps_ns.tolist()
    t0 = 0 if suite else stamps[0]  # another stack may stamp wall time
    traj: dict[str, np.ndarray] = {"t": (stamps_ns - t0) * 1e-9}
    traj.update({name: X[:, j] for j, name in enumerate(STATE6)})
    absent: dict[str, str] = {}
    if suite:
        rows = contents.rows
        traj["s"] = _column(rows[TOPIC_VIRTUAL_TARGET], stamps, 1)
    else:
        traj["s"] = tracked_nearest(path, traj["t"], X[:, :3], float(cfg["guidance.s0"]),
                                    2.0 * float(cfg["guidance.U_d"]))
        absent["virtual target"] = "another stack's bag: s is the nearest path point's"
    # y_e, z_e of the true position at the target (as the in-process log has them)
    pp = path3_params(path)
    errs = np.array([track_errors(path_point3(pp, s), x, y, z) if math.isfinite(s)
                     else (math.nan,) * 3
                     for s, x, y, z in zip(traj["s"], traj["x"], traj["y"], traj["z"])])
    traj["y_e"], traj["z_e"] = errs[:, 1], errs[:, 2]
    act = contents.rows[TOPIC_ACTUATORS]
    if act:
        for i, name in enumerate(("delta_r", "delta_s", "n")):
            traj[name] = _column(act, stamps, i)
    else:
        for name in ("delta_r", "delta_s", "n"):
            traj[name] = np.full(len(stamps), math.nan)
        absent["fins"] = f"no {TOPIC_ACTUATORS} (sensor_msgs/JointState rudder, stern_plane, " \
                         "propeller)"
    return traj, absent, (contents.status[-1:] or ["unknown"])[0]


def evaluate_bag3(bag: Path, cfg: Mapping[str, Any], label: str,
                  rename: Mapping[str, str] | None = None,
                  frames: fr.Convention | None = None) -> tuple[dict[str, Any], dict]:
    """(metrics, trajectory) of one 3-D mission's bag: per leg and the worst leg."""
    path = path3_from_config(cfg)
    traj, absent, status = trajectory3(bag, cfg, path, rename, frames)
    model = remus_sim_from_config(cfg).model  # the fins' limits
    legs = score(traj, path, float(cfg["mission3d.leg_settle"]), model.delta_max_r,
                 model.delta_max_s)
    worst = worst_leg(legs)
    if "fins" in absent:  # no fin angles: nothing said of them
        for m in (*legs, worst):
            m.update({k: None for k in FIN_METRICS if k in m})
    metrics: dict[str, Any] = {"law": label, "bag": str(bag), "samples": int(len(traj["t"])),
                               "t_end": float(traj["t"][-1]), "final_status": status,
                               "legs": legs, "worst_leg": worst}
    if absent:
        metrics["absent"] = absent
    return metrics, traj


def is_3d_bag(bag: Path) -> bool:
    """Whether a suite bag holds messages of a 3-D mission's guidance (by its metadata)."""
    import yaml

    try:
        info = yaml.safe_load((Path(bag) / "metadata.yaml").read_text())
        topics = info["rosbag2_bagfile_information"]["topics_with_message_count"]
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return False
    return any(t.get("topic_metadata", {}).get("name") == TOPIC_HORIZONTAL_ERROR
               and t.get("message_count", 0) > 0 for t in topics)


def report3(results: list[dict[str, Any]], figures: list[str], out: Path) -> Path:
    """report.md: per run its per-leg table (auv-mission3d's) and notes; the figures."""
    from auv_evaluation.mission3d import table

    lines = ["# 3-D mission: path following from bags", ""]
    for m in results:
        lines += [table({**m, "ending": m["final_status"]}), "",
                  f"{m['law']}: {m['bag']}, {m['samples']} samples to t = {m['t_end']:.2f} s"
                  + ("; absent: " + "; ".join(f"{k} ({v})" for k, v in m["absent"].items())
                     if "absent" in m else ""), ""]
    lines += [f"![{f}]({f})" for f in figures]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def main3(bags: list[Path], out: Path, cfg: Mapping[str, Any], figures: bool,
          rename: Mapping[str, str], frames: fr.Convention | None) -> list[dict[str, Any]]:
    """auv-evaluate on 3-D missions: <label>_metrics.json, metrics.json, figures, report.md
    in ``out``; the metrics of each bag (label: the law of its metadata, else its folder)."""
    import json

    from auv_evaluation.evaluate import bag_run_info
    from auv_evaluation.figures3d import figures3

    results, trajs = [], {}
    for bag in bags:
        label = bag_run_info(bag).get("control3d.law") or Path(bag).name
        while label in trajs:
            label += "'"
        metrics, traj = evaluate_bag3(bag, cfg, label, rename, frames)
        results.append(metrics)
        trajs[label] = traj
    out.mkdir(parents=True, exist_ok=True)
    for m in results:
        (out / f"{m['law']}_metrics.json").write_text(json.dumps(m, indent=2) + "\n")
    (out / "metrics.json").write_text(json.dumps(results, indent=2) + "\n")
    if figures:
        model = remus_sim_from_config(cfg).model
        names = figures3(trajs, path3_from_config(cfg), out,
                         (model.delta_max_r, model.delta_max_s))
        report3(results, names, out)
    return results
