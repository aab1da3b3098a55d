"""auv-evaluate: metrics, the paper's figures and an SMC vs FSMC report from bags.

usage: auv-evaluate BAG [BAG ...] --out DIR [--config FILE] [--state-topic T] [--wrench-topic T]
                    [--frames ned|enu]
Each bag gives <label>_metrics.json (label = the law recorded in the bag's metadata,
else the folder name); all bags together give metrics.json, the overlaid figures
and report.md. A bag that cannot be evaluated ends the tool with exit code 2 and a
one-line error naming the bag and the problem.

A bag of another stack (only nav_msgs/Odometry state and WrenchStamped wrench, /clock
optional) is evaluated against the path of --config: errors at the nearest path point,
tracked along the path; metrics that need the suite's guidance or controller topics are
listed under ``absent`` with the reason. On the suite's own bags, --config adds the
nearest-point errors beside the virtual-target ones (``nearest``).

Frames: state and wrench are read in the convention their frame ids name (``*_ned`` /
``*_frd``: NED / FRD, the suite's own; REP-103/105 names such as ``odom``, ``map``,
``base_link``: ENU / FLU, converted to NED / FRD on read; auv_common.frames). A frame id
that names neither, the empty one included, ends the tool with exit code 2 naming it, its
topic and ``--frames ned|enu``, which states the convention of every state and wrench frame
of the bags in place of the names.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from auv_common.config import ConfigError, load_params_file, read_params_file
from auv_common.events import parse_parameter_change
from auv_common.params3d import is_3d, load_config3
from auv_common.paths import frenet_errors, path_from_config, path_point
from auv_evaluation.against_path import side_by_side, state_wrench_evaluation
from auv_evaluation.bag import (
    GUIDANCE_TOPICS,
    TOPIC_STATE,
    TOPIC_WRENCH,
    BagError,
    read_bag,
    series,
    stalls,
    stamp_gaps,
    trajectory,
)
from auv_evaluation.evaluate3d import is_3d_bag, main3
from auv_evaluation.metrics import (
    actuator_metrics,
    compute_metrics,
    steady_window,
)
from auv_evaluation.vehicles import failures, vehicle


def bag_run_info(path: Path) -> dict[str, str]:
    """The ``auv.*`` custom_data the recorder stored in metadata.yaml (empty if none)."""
    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())
        custom = meta["rosbag2_bagfile_information"].get("custom_data") or {}
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return {}
    return {k[4:]: v for k, v in custom.items() if k.startswith("auv.")}


def _setting(info: Mapping[str, str], cfg: Mapping[str, Any] | None, name: str,
             default: float) -> float:
    """A run setting: the bag's metadata, else the config, else the paper's value."""
    if name in info:
        return float(info[name])
    return float(cfg[name]) if cfg is not None else default


def true_path_errors(traj: Mapping[str, np.ndarray], path: Any) -> dict[str, np.ndarray]:
    """A vehicle with sensors: x_e, z_e of eq. (9) at guidance's virtual target for the true
    position, as auv-offline's metrics take them (auv_evaluation.remus_loop.vehicle_errors)."""
    out = dict(traj)
    errors = [frenet_errors(path_point(path, s), x, z)
              for s, x, z in zip(traj["s"].tolist(), traj["x"].tolist(), traj["z"].tolist())]
    out["x_e"], out["z_e"] = (np.array(col) for col in zip(*errors))
    return out


def evaluate_bag(path: Path, t_ss: float | None = None, U_d: float | None = None,
                 recover: bool = False, cfg: Mapping[str, Any] | None = None,
                 rename: Mapping[str, str] | None = None, frames: str | None = None
                 ) -> tuple[str, dict[str, Any], dict]:
    """(label, metrics + run facts, trajectory) of one bag; raises BagError.

    ``cfg`` (a validated flat config) gives the path for bags without the suite's
    guidance topics and adds the nearest-point errors to the suite's own bags. ``frames``
    ("ned" / "enu") states the convention of the state and wrench frames (read_bag).
    """
    info = bag_run_info(path)
    contents = read_bag(path, recover, require=False, rename=rename, frames=frames)
    label = info.get("controller.law", path.stem if path.is_file() else path.name)
    t_ss = _setting(info, cfg, "scenario.t_ss", 60.0) if t_ss is None else t_ss
    U_d = _setting(info, cfg, "guidance.U_d", 2.0) if U_d is None else U_d
    missing = [t for t in (TOPIC_STATE, TOPIC_WRENCH, *GUIDANCE_TOPICS) if not contents.rows[t]]
    try:
        if missing and (missing[0] in (TOPIC_STATE, TOPIC_WRENCH) or cfg is None):
            hint = ("; a bag with only state and wrench needs --config FILE (its path)"
                    if cfg is None and missing[0] not in (TOPIC_STATE, TOPIC_WRENCH) else
                    "; --state-topic / --wrench-topic name another stack's topics")
            raise BagError(f"{path}: topic {missing[0]} missing or empty{hint}")
        if missing:
            metrics, traj = _evaluate_state_wrench(contents, cfg, t_ss, U_d, label)
        else:
            traj = trajectory(contents)
            t_ss, clamped = steady_window(t_ss, float(traj["t"][-1]))
            run_path = path_from_config(cfg) if cfg is not None else None
            sensed = "delta_s" in traj  # a vehicle with sensors and actuators (remus100)
            if sensed and run_path is not None:
                traj = true_path_errors(traj, run_path.params())
            metrics = compute_metrics(traj, label, t_ss, U_d)
            if clamped:
                metrics["t_ss_clamped"] = clamped
            if sensed:
                metrics["path_errors"] = ("true (eq. 9 at the virtual target, --config's path)"
                                          if cfg is not None else "guidance's, from the "
                                          "measured state (--config FILE gives the true ones)")
            if run_path is not None:
                metrics["nearest"] = side_by_side(traj, run_path, float(cfg["guidance.s0"]),
                                                  t_ss, U_d)
    except ValueError as exc:
        raise BagError(f"{path}: {exc}") from None
    if "delta_s" in traj:  # a vehicle with actuators: its limits from its coefficient file
        from auv_vehicles import coefficients_from_config, load_coefficients

        c = (coefficients_from_config(cfg) if cfg is not None and "remus.coefficients" in cfg
             else load_coefficients())
        metrics["actuators"] = actuator_metrics(traj, t_ss, c["delta_max_s"], c["fin_rate_max"])
    dt = _setting(info, cfg, "sim.dt", 0.01)
    if "absent" in metrics:  # another stack: its own state period
        dt = float(np.median(np.diff(traj["t"])))
    model = str(info.get("plant.model") or ("remus100" if "delta_s" in traj else "paper"))
    v = vehicle(model)  # its bounds: the paper's, or the REMUS 100 targets (fins included)
    metrics["spec_failures"] = failures({**metrics, **metrics.get("actuators", {})}, model)
    metrics["spec"] = {"name": v.bounds_name, "bounds": dict(v.bounds),
                       "inclusive": v.inclusive}
    metrics["bag"] = str(path)
    metrics["samples"] = int(len(traj["t"]))
    metrics["t_end"] = float(traj["t"][-1])
    metrics["gaps"] = stamp_gaps(traj["t"], dt)
    metrics["final_status"] = contents.status[-1] if contents.status else "unknown"
    metrics["events"] = len(contents.events)
    metrics["parameter_changes"] = parameter_changes(contents.events)
    metrics["stalls"] = stalls(contents)
    metrics["recovered"] = contents.recovered
    return label, metrics, traj


def parameter_changes(lines: list[str]) -> list[dict[str, Any]]:
    """The parameter changes a run's nodes applied (their /suite/events lines), in order:
    t [s] of the first step that used the new value, node, name, value and old (as written)."""
    out = []
    for c in map(parse_parameter_change, lines):
        if c is not None:
            out.append({"t": c.t_ns * 1e-9, "node": c.node, "name": c.name, "value": c.value,
                        "old": c.old})
    return out


def _evaluate_state_wrench(contents, cfg: Mapping[str, Any], t_ss: float, U_d: float,
                           label: str) -> tuple[dict[str, Any], dict]:
    """Metrics and trajectory of a bag with state and wrench only, against cfg's path."""
    st, state = series(contents, TOPIC_STATE)
    wt, wrench = series(contents, TOPIC_WRENCH)
    if len(st) < 2:
        raise ValueError(f"topic {TOPIC_STATE} has {len(st)} distinct stamp(s): header stamps "
                         "not set?")
    t0 = int(st[0])  # times from the first state stamp (a stack may stamp wall time)
    t_ss, clamped = steady_window(t_ss, (int(st[-1]) - t0) * 1e-9)
    metrics, traj = state_wrench_evaluation((st - t0) * 1e-9, state, (wt - t0) * 1e-9, wrench,
                                            path_from_config(cfg), float(cfg["guidance.s0"]),
                                            t_ss, U_d, label)
    metrics["t0_stamp"] = t0 * 1e-9
    if clamped:
        metrics["t_ss_clamped"] = clamped
    return metrics, traj


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="auv-evaluate", description=__doc__.splitlines()[0])
    ap.add_argument("bags", nargs="+", type=Path, help="rosbag2 folders")
    ap.add_argument("--out", type=Path, required=True, help="output folder")
    ap.add_argument("--t-ss", type=float, default=None, help="override the steady-state start [s]")
    ap.add_argument("--no-figures", action="store_true", help="metrics only")
    ap.add_argument("--recover", action="store_true",
                    help="read damaged bags record by record, keeping their intact part")
    ap.add_argument("--config", type=Path, default=None,
                    help="ROS 2 params file whose path the run followed (needed for bags "
                         "with only state and wrench; adds nearest-point errors otherwise)")
    ap.add_argument("--state-topic", default=TOPIC_STATE,
                    help="nav_msgs/Odometry topic of the vehicle state")
    ap.add_argument("--wrench-topic", default=TOPIC_WRENCH,
                    help="geometry_msgs/WrenchStamped topic (force.x = tau_u, torque.y = tau_q)")
    ap.add_argument("--frames", choices=("ned", "enu"), default=None,
                    help="the convention of the state and wrench frames (ned: NED world, FRD "
                         "body; enu: ENU / FLU, REP-103), in place of the one their frame "
                         "ids name; needed for frame ids that name none")
    args = ap.parse_args(argv)
    rename = {args.state_topic: TOPIC_STATE, args.wrench_topic: TOPIC_WRENCH}
    cfg = None
    try:
        three_d = args.config is not None and is_3d(read_params_file(args.config))
    except ConfigError as exc:
        print(f"auv-evaluate: {exc}", file=sys.stderr)
        return 2
    if three_d or args.config is None and any(is_3d_bag(b) for b in args.bags):
        return _main3(args, rename)
    if args.config is not None:
        try:
            cfg = load_params_file(args.config)
            path_from_config(cfg)
        except ConfigError as exc:
            print(f"auv-evaluate: {exc}", file=sys.stderr)
            return 2
    runs: dict[str, dict] = {}
    all_metrics: list[dict[str, Any]] = []
    try:
        for path in args.bags:
            label, metrics, traj = evaluate_bag(path, args.t_ss, recover=args.recover, cfg=cfg,
                                                rename=rename, frames=args.frames)
            while label in runs:
                label += "'"
            metrics["law"] = label
            runs[label] = traj
            all_metrics.append(metrics)
    except BagError as exc:
        print(f"auv-evaluate: {exc}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    for m in all_metrics:
        (args.out / f"{m['law']}_metrics.json").write_text(json.dumps(m, indent=2) + "\n")
    (args.out / "metrics.json").write_text(json.dumps(all_metrics, indent=2) + "\n")
    if not args.no_figures:
        from auv_evaluation.figures import make_figures
        from auv_evaluation.report import write_report

        U_d = _setting(bag_run_info(args.bags[0]), cfg, "guidance.U_d", 2.0)
        marks = {m["law"]: [(c["t"], f"{c['name']} = {c['value']}")
                            for c in m["parameter_changes"]] for m in all_metrics}
        figures = make_figures(runs, args.out, U_d, marks=marks)
        notes = [f"{m['law']}: {m['bag']}, {m['samples']} samples to t = {m['t_end']:.2f} s, "
                 f"final status '{m['final_status']}', {m['events']} fault events, "
                 f"{len(m['gaps'])} gaps" + (f" {m['gaps']}" if m["gaps"] else "")
                 + (f", stalls (t, wall s) {m['stalls']}" if m["stalls"] else "")
                 + (f"; recovered: {m['recovered']}" if m["recovered"] else "")
                 + (f"; {m['t_ss_clamped']}" if "t_ss_clamped" in m else "")
                 + ("; parameters set at runtime (dashed lines in the figures): "
                    + "; ".join(f"{c['name']} = {c['value']} (was {c['old']}) at t = "
                                f"{c['t']:.2f} s by {c['node']}"
                                for c in m["parameter_changes"])
                    if m["parameter_changes"] else "")
                 + ("; s_e at the nearest path point; absent: "
                    + "; ".join(f"{k} ({v})" for k, v in m["absent"].items())
                    if "absent" in m else "")
                 for m in all_metrics]
        report = write_report(all_metrics, figures, args.out / "report.md",
                              "SMC vs FSMC: variable-depth path following over DDS", notes)
        print(f"report: {report}")
    print(json.dumps(all_metrics, indent=2))
    return 0


def _main3(args: argparse.Namespace, rename: Mapping[str, str]) -> int:
    """auv-evaluate on 3-D missions (auv_evaluation.evaluate3d): needs the params file."""
    if args.config is None:
        print(f"auv-evaluate: {args.bags[0]} is a 3-D mission's bag: give --config FILE, the "
              "params file of the mission (its path3d.* give the path and the legs)",
              file=sys.stderr)
        return 2
    try:
        cfg = load_config3(args.config)
        results = main3(args.bags, args.out, cfg, not args.no_figures, rename, args.frames)
    except (ConfigError, BagError) as exc:
        print(f"auv-evaluate: {exc}", file=sys.stderr)
        return 2
    if not args.no_figures:
        print(f"report: {args.out / 'report.md'}")
    print(json.dumps([{k: m[k] for k in ("law", "final_status", "t_end", "worst_leg")}
                      for m in results], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
