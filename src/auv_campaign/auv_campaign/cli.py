"""auv-campaign: run a robustness campaign (many sampled scenarios, batched) and report it.

Examples::

    auv-campaign examples/robustness.yaml                  # the file's trials, both laws
    auv-campaign examples/robustness.yaml --trials 200 --workers 2
    auv-campaign examples/robustness.yaml --scheduler tcp://10.0.0.5:8786
    auv-campaign examples/robustness.yaml --trial 17 --law fsmc   # one draw, scalar loop
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from auv_campaign import report
from auv_campaign.runner import MAX_CHUNK, auto_chunk_size, execute, plan_chunks, trial_record
from auv_campaign.sampling import Campaign, load_campaign
from auv_campaign.scoring import ALL_LAW_SETS, scoring
from auv_common.config import ConfigError


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()}-core {cpu}, Python {platform.python_version()}"


def offline_command(campaign: Campaign, trial: int, law: str) -> str:
    """The equivalent ``auv-offline`` (``auv-mission3d`` for a 3-D mission) command line:
    base file + every override."""
    draw = campaign.draw(trial)
    sets = dict(campaign.overrides)
    sets.update(draw)
    tool = scoring(campaign.base).tool
    args = [tool, *(["--config"] if tool == "auv-offline" else []), campaign.base_path,
            "--law", law]
    for k, v in sets.items():
        args += ["--set", f"{k}={v!r}" if isinstance(v, float) else f"{k}={v}"]
    return shlex.join(args)


def rerun_trial(campaign: Campaign, trial: int) -> list[dict[str, Any]]:
    """Trial ``trial``'s draw under each law of the campaign, with the scalar loop."""
    cfg = campaign.config(trial)
    sc = scoring(cfg)
    out = []
    for law in campaign.laws:
        m, t_end, ending = sc.run(cfg, law)
        m["spec_failures"] = trial_record(trial, law, {}, m, t_end, ending, sc)["spec_failures"]
        out.append({"trial": trial, "law": law, "metrics": m,
                    "draw": campaign.draw(trial),
                    "auv_offline": offline_command(campaign, trial, law)})
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(prog="auv-campaign", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("campaign", type=Path, help="campaign YAML file")
    ap.add_argument("--trials", type=int, default=None, help="override the number of trials")
    ap.add_argument("--seed", type=int, default=None, help="override the campaign seed")
    ap.add_argument("--law", choices=ALL_LAW_SETS, default=None, help="override the law(s)")
    ap.add_argument("--duration", type=float, default=None, help="override scenario.duration")
    ap.add_argument("--t-ss", type=float, default=None,
                    help="override scenario.t_ss, the start of the steady-state window")
    ap.add_argument("--workers", type=int, default=1, help="local processes (default 1)")
    ap.add_argument("--scheduler", default=None,
                    help="Dask distributed scheduler address (needs dask[distributed])")
    ap.add_argument("--chunk-size", type=int, default=None,
                    help=f"trials per batch (default: at most {MAX_CHUNK}, one chunk per worker "
                         "and law at least)")
    ap.add_argument("--out", type=Path, default=None,
                    help="report folder (default runs/campaign-<name>-<time>)")
    ap.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    ap.add_argument("--trial", type=int, default=None,
                    help="re-run this one draw with the scalar loop and print its metrics")
    args = ap.parse_args(argv)
    try:
        if args.workers < 1:
            raise ConfigError(f"--workers must be >= 1, got {args.workers}")
        campaign = load_campaign(args.campaign, trials=args.trials, seed=args.seed,
                                 law=args.law, duration=args.duration, t_ss=args.t_ss)
        for note in campaign.notes:
            print(f"auv-campaign: {note}", file=sys.stderr)
        if args.trial is not None:
            print(json.dumps(rerun_trial(campaign, args.trial), indent=2))
            return 0
        # a Dask cluster's size is not known up front: aim at >= 8 chunks per law there
        chunk = args.chunk_size or auto_chunk_size(campaign.n_trials,
                                                   8 if args.scheduler else args.workers)
        chunks = plan_chunks(campaign, chunk)
        t0 = time.perf_counter()
        records = execute(chunks, workers=args.workers, scheduler=args.scheduler,
                          progress=not args.no_progress)
        wall = time.perf_counter() - t0
    except ConfigError as exc:
        print(f"auv-campaign: {exc}", file=sys.stderr)
        return 2
    dt = float(campaign.base["sim.dt"])
    steps = sum(round(float(r["t_end"]) / dt) for r in records)  # a mission ends early
    where = (f"Dask scheduler {args.scheduler}" if args.scheduler else
             "1 process" if args.workers == 1 else f"{args.workers} local processes")
    stamp = _dt.datetime.now()
    info = {"command": shlex.join(["auv-campaign", *argv]), "date": stamp.isoformat(" ", "seconds"),
            "machine": _machine(), "wall_s": wall, "where": where,
            "chunk_size": chunk, "runs": len(records),
            "us_per_trial_step": 1e6 * wall / max(1, steps)}
    out = args.out or Path("runs") / f"campaign-{campaign.name}-{stamp:%Y%m%d-%H%M%S}"
    out.mkdir(parents=True, exist_ok=True)
    summ = report.summary(campaign, records)
    figures = [] if args.no_plots else report.write_figures(out, campaign, records, summ)
    report.write_json(out / "campaign.json", campaign, records, info, summ)
    report.write_markdown(out / "campaign.md", campaign, records, info, figures, summ)
    print("\n".join(report.headline_table(summ, report.spec(campaign))))
    print(f"{len(records)} runs in {wall:.1f} s ({info['us_per_trial_step']:.3f} µs per "
          f"trial-step, {where})")
    print(f"report: {out / 'campaign.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
