#!/usr/bin/env python3
"""Benchmark the batched campaign engine against the scalar loop (issue 7).

Measures, in one process and one run, the cost per trial-step (one control period of one
vehicle: guidance + controller + RK4 step) of

- the scalar loop ``auv_evaluation.closed_loop.run_closed_loop`` (a few 100 s runs), and
- ``auv_campaign.batch.run_batch`` at N = 100, 1000 (100 s) and 10 000 (short run),

on draws of examples/robustness.yaml, then the wall time of 10 000 trials x 100 s (both
laws, ``--workers 2``): extrapolated, or measured with ``--full``. Scalar runs are taken
before and after the batches and the best time of each is kept, so background load on the
machine biases neither side. ``--write docs/benchmarks.md`` replaces (or appends) the
section "## Campaign engine (issue 7)" of that file and leaves the rest alone.

    .venv/bin/python scripts/bench_campaign.py [--full] [--write docs/benchmarks.md]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # bench/ is not an installed package

from auv_campaign.batch import run_batch  # noqa: E402
from auv_campaign.runner import auto_chunk_size, execute, plan_chunks  # noqa: E402
from auv_campaign.sampling import load_campaign  # noqa: E402
from auv_evaluation.closed_loop import run_closed_loop  # noqa: E402
from bench.common import cpu_model, write_section  # noqa: E402

EXAMPLE = ROOT / "examples" / "robustness.yaml"
HEADING = "## Campaign engine (issue 7)"


def scalar_us(campaign, trials, law: str) -> list[float]:
    """µs per step of single scalar runs."""
    out = []
    for k in trials:
        cfg = campaign.config(k)
        steps = round(cfg["scenario.duration"] / cfg["sim.dt"])
        t0 = time.perf_counter()
        run_closed_loop(cfg, law)
        out.append(1e6 * (time.perf_counter() - t0) / steps)
    return out


def batch_us(campaign, n: int, law: str, repeat: int = 1) -> float:
    """Best µs per trial-step of one batch of n trials."""
    cfgs = [campaign.config(k) for k in range(n)]
    steps = round(cfgs[0]["scenario.duration"] / cfgs[0]["sim.dt"])
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        run_batch(cfgs, law)
        best = min(best, time.perf_counter() - t0)
    return 1e6 * best / (n * steps)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--full", action="store_true",
                    help="also run 10 000 trials x 100 s x both laws on 2 workers (~minutes)")
    ap.add_argument("--write", type=Path, default=None, help="update this markdown file")
    args = ap.parse_args(argv)
    full = load_campaign(EXAMPLE)  # 100 s
    short = load_campaign(EXAMPLE, duration=10.0, t_ss=5.0)
    laws = ("smc", "fsmc")
    scal: dict[str, list[float]] = {law: [] for law in laws}
    res: dict[tuple[int, str], float] = {}
    log = sys.stderr
    for law in laws:
        scal[law] += scalar_us(full, range(3), law)
        print(f"scalar {law}: {min(scal[law]):.2f} µs/step", file=log, flush=True)
    for law in laws:
        res[(100, law)] = batch_us(full, 100, law)
        res[(1000, law)] = batch_us(full, 1000, law)
        res[(10000, law)] = batch_us(short, 10000, law)
        print(f"batch {law}: " + ", ".join(f"N={n}: {res[(n, law)]:.3f}" for n in
                                            (100, 1000, 10000)) + " µs/trial-step",
              file=log, flush=True)
    for law in laws:
        scal[law] += scalar_us(full, range(3, 6), law)
    best_scalar = {law: min(v) for law, v in scal.items()}
    ratio = {law: best_scalar[law] / res[(1000, law)] for law in laws}
    per_trial_step_2w = statistics.mean(res[(1000, law)] for law in laws) / 2.0
    extrap_s = 10_000 * 10_000 * 2 * per_trial_step_2w * 1e-6
    measured = None
    if args.full:
        camp = load_campaign(EXAMPLE, trials=10_000)
        chunks = plan_chunks(camp, auto_chunk_size(camp.n_trials, 2))
        t0 = time.perf_counter()
        execute(chunks, workers=2, progress=True)
        measured = time.perf_counter() - t0
        print(f"10 000 x 100 s x 2 laws on 2 workers: {measured:.1f} s", file=log)

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines = [
        HEADING, "",
        f"Measured {dt.date.today().isoformat()} on {os.cpu_count()}-core {cpu_model()}, "
        f"Python {platform.python_version()}, numpy {__import__('numpy').__version__} "
        f"(1-min load average at the end {load:.1f}: other jobs shared the machine), with",
        "", "```bash", ".venv/bin/python scripts/bench_campaign.py"
        + (" --full" if args.full else "") + " --write docs/benchmarks.md", "```", "",
        "A trial-step is one control period (10 ms) of one vehicle: LOS guidance, eq. (24) "
        "controller (FSMC: plus the fuzzy gains), one RK4 step of the plant. Draws of "
        "`examples/robustness.yaml`; scalar = `run_closed_loop` (the `auv-offline` loop), "
        "best of 6 runs of 100 s taken before and after the batches; batched = "
        "`auv_campaign.batch.run_batch`, one process, 100 s (N = 10 000: 10 s).", "",
        "| engine | trials per batch | SMC [µs/trial-step] | FSMC [µs/trial-step] |",
        "|:---|---:|---:|---:|",
        f"| scalar loop | 1 | {best_scalar['smc']:.2f} | {best_scalar['fsmc']:.2f} |",
    ]
    for n in (100, 1000, 10000):
        lines.append(f"| batched | {n:,} | {res[(n, 'smc')]:.3f} | {res[(n, 'fsmc')]:.3f} |"
                     .replace(",", " "))
    lines += [
        "",
        f"At 1000 trials the batched engine is **{ratio['smc']:.0f}×** (SMC) and "
        f"**{ratio['fsmc']:.0f}×** (FSMC) cheaper per trial-step than the scalar loop "
        f"(target ≥ 10×), at {res[(1000, 'smc')]:.2f} / {res[(1000, 'fsmc')]:.2f} µs per "
        "trial-step (target ≤ 1 µs).", "",
        f"10 000 trials × 100 s × both laws (2 · 10⁸ trial-steps) with `--workers 2`: "
        f"extrapolated {extrap_s / 60:.1f} min from the N = 1000 figures",
    ]
    if measured is not None:
        lines[-1] += (f"; measured **{measured:.0f} s ({measured / 60:.1f} min)** "
                      "with `auv-campaign`'s runner (sampling, chunks of 2000, progress bar).")
    else:
        lines[-1] += " (run with `--full` to measure it)."
    text = "\n".join(lines) + "\n"
    print(text)
    if args.write:
        write_section(args.write, HEADING, text)
        print(f"updated {args.write}", file=log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
