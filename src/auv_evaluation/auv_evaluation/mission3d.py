"""auv-mission3d: run a 3-D mission in-process for one or more 3-D laws; metrics per leg.

Prints a table per law (the straight legs of a lawnmower, each from mission3d.leg_settle s
after its turn: max and rms cross-track and depth error against the leg's line, the fins'
largest angles and steps at their limits; a helix as one leg from mission3d.leg_settle s,
its errors y_e and z_e at the virtual target) and writes JSON, the trajectories (CSV) and a
figure into --out. docs/guidance3d.md holds the measured tables and their commands.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from auv_common.config import ConfigError
from auv_common.exits import Exit
from auv_common.params3d import LAWS3, load_config3
from auv_common.paths3d import WaypointPath3, lawnmower_legs
from auv_evaluation.closed_loop3d import leg_metrics, path_metrics, setup3, simulate3
from auv_evaluation.figures3d import figures3
from auv_evaluation.offline import set_overrides

# A mission's scalar metrics (the worst scored leg's, docs/guidance3d.md) and the targets a
# run meets at or below them: every straight leg from mission3d.leg_settle s after its turn.
METRICS3 = ("max_cross_track", "max_depth_error", "rms_cross_track", "rms_depth_error",
            "max_rudder", "max_stern", "fins_at_limit_fraction", "legs_scored")
BOUNDS3 = {"max_cross_track": 0.10, "max_depth_error": 0.10, "fins_at_limit_fraction": 0.0}


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="auv-mission3d", description=__doc__)
    ap.add_argument("config", type=Path, help="3-D params file (examples/remus/lawnmower.yaml)")
    ap.add_argument("--law", default=None,
                    help=f"comma-separated 3-D laws ({', '.join(LAWS3)}; default "
                         "control3d.law)")
    ap.add_argument("--duration", type=float, default=None, help="override scenario.duration")
    ap.add_argument("--out", type=Path, default=None, help="folder for JSON, CSV, figure")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override one dotted parameter (repeatable)")
    ap.add_argument("--no-figures", action="store_true")
    return ap


def legs_of(path: Any) -> tuple[tuple[float, float], ...]:
    """The scored straight legs: a lawnmower's survey legs, else every waypoint leg (none
    for a helix)."""
    if not isinstance(path, WaypointPath3):
        return ()
    try:
        return lawnmower_legs(path)
    except ValueError:
        return tuple(path.leg_interval(i) for i in range(len(path.x) - 1))


def worst_leg(legs: list[dict[str, float]]) -> dict[str, float]:
    """The :data:`METRICS3` of a run's per-leg metrics (closed_loop3d.leg_metrics): each the
    worst over the scored legs (inf where no leg was scored)."""
    scored = [m for m in legs if m.get("scored", 0.0) > 0.0]
    worst = {k: max((m[k] for m in scored), default=float("inf")) for k in (
        "max_cross_track", "max_depth_error", "rms_cross_track", "rms_depth_error",
        "max_rudder", "max_stern")}
    worst["fins_at_limit_fraction"] = max((max(m["rudder_at_limit"], m["stern_at_limit"])
                                           for m in scored), default=float("inf"))
    worst["legs_scored"] = float(len(scored))
    return worst


def score(traj: dict[str, np.ndarray], path: Any, settle: float, delta_max_r: float,
          delta_max_s: float) -> list[dict[str, float]]:
    """The per-leg metrics of a trajectory on ``path``: its straight legs (closed_loop3d.
    leg_metrics), or a path without any (a helix) as one leg (path_metrics)."""
    legs = legs_of(path)
    if legs:
        return leg_metrics(traj, path, legs, settle, delta_max_r, delta_max_s)
    return path_metrics(traj, settle, delta_max_r, delta_max_s)


def run(cfg: dict, law: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """(trajectory, result: ending, per-leg metrics, worst leg) of one law."""
    su = setup3(cfg, law)
    traj, ending = simulate3(su)
    legs = score(traj, su.path, float(cfg["mission3d.leg_settle"]), su.sim.model.delta_max_r,
                 su.sim.model.delta_max_s)
    z = np.abs(traj["z"] - traj["z_F"])
    return traj, {"law": law, "ending": ending, "t_end": float(traj["t"][-1]), "legs": legs,
                  "worst_leg": worst_leg(legs), "max_y_e": float(np.max(np.abs(traj["y_e"]))),
                  "max_depth_error_anywhere": float(np.max(z))}


def run_metrics3(cfg: dict, law: str) -> tuple[dict[str, float], float, str]:
    """(metrics, time of the last row [s], ending) of one 3-D mission: auv-campaign's run."""
    _, result = run(cfg, law)
    return result["worst_leg"], result["t_end"], result["ending"]


def table(result: dict[str, Any]) -> str:
    """The per-leg markdown table of one law."""
    lines = [f"law {result['law']}: {result['ending']} at t = {result['t_end']:.2f} s",
             "| leg | from t [s] | scored [s] | max cross-track [m] | max depth err [m] | "
             "rms cross [m] | rms depth [m] | max rudder [deg] | max stern [deg] | at limit |",
             "|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|"]
    for m in result["legs"]:
        if not m.get("scored"):
            lines.append(f"| {m['leg']} | not reached | | | | | | | | |")
            continue
        lines.append(
            f"| {m['leg']} | {m['t_start']:.1f} | {m['scored']:.1f} | "
            f"{m['max_cross_track']:.4f} | {m['max_depth_error']:.4f} | "
            f"{m['rms_cross_track']:.4f} | {m['rms_depth_error']:.4f} | "
            + (f"{np.degrees(m['max_rudder']):.2f} | {np.degrees(m['max_stern']):.2f} | "
               f"{max(m['rudder_at_limit'], m['stern_at_limit']):.1%} |"
               if m["max_rudder"] is not None else "— | — | — |"))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        overrides, _ = set_overrides(args.set)
        if args.duration is not None:
            overrides["scenario.duration"] = args.duration
        cfg = load_config3(args.config, overrides)
        laws = args.law.split(",") if args.law else [str(cfg["control3d.law"])]
        for law in laws:
            if law not in LAWS3:
                raise ConfigError(f"--law: unknown 3-D law {law!r}; allowed: {list(LAWS3)}")
    except ConfigError as exc:
        print(f"auv-mission3d: {exc}", file=sys.stderr)
        return Exit.BAD_CONFIG
    results, trajs = [], {}
    for law in laws:
        traj, result = run(cfg, law)
        trajs[law] = traj
        results.append(result)
        print(table(result) + "\n")
    print(json.dumps([{k: r[k] for k in ("law", "ending", "t_end", "worst_leg")}
                      for r in results], indent=2))
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "mission3d.json").write_text(json.dumps(results, indent=2) + "\n")
        for law, tr in trajs.items():
            names = list(tr)
            np.savetxt(args.out / f"trajectory_{law}.csv", np.column_stack([tr[k] for k in names]),
                       delimiter=",", header=",".join(names), comments="")
        if not args.no_figures:
            su = setup3(cfg, laws[0], duration=0.0)
            figures3(trajs, su.path, args.out, (su.sim.model.delta_max_r,
                                                su.sim.model.delta_max_s))
    return Exit.OK


if __name__ == "__main__":
    sys.exit(main())
