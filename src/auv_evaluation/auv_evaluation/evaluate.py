"""auv-evaluate: metrics, the paper's figures and an SMC vs FSMC report from suite bags.

usage: auv-evaluate BAG [BAG ...] --out DIR
Each bag gives <label>_metrics.json (label = the law recorded in the bag's metadata,
else the folder name); all bags together give metrics.json, the overlaid figures
and report.md. A bag that cannot be evaluated ends the tool with exit code 2 and a
one-line error naming the bag and the problem.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import yaml

from auv_evaluation.bag import BagError, read_bag, stalls, stamp_gaps, trajectory
from auv_evaluation.metrics import compute_metrics, spec_failures


def bag_run_info(path: Path) -> dict[str, str]:
    """The ``auv.*`` custom_data the recorder stored in metadata.yaml (empty if none)."""
    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())
        custom = meta["rosbag2_bagfile_information"].get("custom_data") or {}
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return {}
    return {k[4:]: v for k, v in custom.items() if k.startswith("auv.")}


def evaluate_bag(path: Path, t_ss: float | None = None, U_d: float | None = None,
                 recover: bool = False) -> tuple[str, dict[str, Any], dict]:
    """(label, metrics + run facts, trajectory) of one bag; raises BagError."""
    info = bag_run_info(path)
    contents = read_bag(path, recover)
    traj = trajectory(contents)
    label = info.get("controller.law", path.name)
    t_ss = float(info.get("scenario.t_ss", 60.0)) if t_ss is None else t_ss
    U_d = float(info.get("guidance.U_d", 2.0)) if U_d is None else U_d
    try:
        metrics: dict[str, Any] = compute_metrics(traj, label, t_ss, U_d)
    except ValueError as exc:
        raise BagError(f"{path}: {exc}") from None
    dt = float(info.get("sim.dt", 0.01))
    metrics["spec_failures"] = spec_failures(metrics)
    metrics["bag"] = str(path)
    metrics["samples"] = int(len(traj["t"]))
    metrics["t_end"] = float(traj["t"][-1])
    metrics["gaps"] = stamp_gaps(traj["t"], dt)
    metrics["final_status"] = contents.status[-1] if contents.status else "unknown"
    metrics["events"] = len(contents.events)
    metrics["stalls"] = stalls(contents)
    metrics["recovered"] = contents.recovered
    return label, metrics, traj


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="auv-evaluate", description=__doc__.splitlines()[0])
    ap.add_argument("bags", nargs="+", type=Path, help="rosbag2 folders")
    ap.add_argument("--out", type=Path, required=True, help="output folder")
    ap.add_argument("--t-ss", type=float, default=None, help="override the steady-state start [s]")
    ap.add_argument("--no-figures", action="store_true", help="metrics only")
    ap.add_argument("--recover", action="store_true",
                    help="read damaged bags record by record, keeping their intact part")
    args = ap.parse_args(argv)
    runs: dict[str, dict] = {}
    all_metrics: list[dict[str, Any]] = []
    try:
        for path in args.bags:
            label, metrics, traj = evaluate_bag(path, args.t_ss, recover=args.recover)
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

        figures = make_figures(runs, args.out, _U_d(args.bags[0]))
        notes = [f"{m['law']}: {m['bag']}, {m['samples']} samples to t = {m['t_end']:.2f} s, "
                 f"final status '{m['final_status']}', {m['events']} fault events, "
                 f"{len(m['gaps'])} gaps" + (f" {m['gaps']}" if m["gaps"] else "")
                 + (f", stalls (t, wall s) {m['stalls']}" if m["stalls"] else "")
                 + (f"; recovered: {m['recovered']}" if m["recovered"] else "")
                 for m in all_metrics]
        report = write_report(all_metrics, figures, args.out / "report.md",
                              "SMC vs FSMC: variable-depth path following over DDS", notes)
        print(f"report: {report}")
    print(json.dumps(all_metrics, indent=2))
    return 0


def _U_d(path: Path) -> float:
    return float(bag_run_info(path).get("guidance.U_d", 2.0))


if __name__ == "__main__":
    sys.exit(main())
