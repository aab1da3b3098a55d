#!/usr/bin/env python3
"""Benchmark the campaign engine against a baseline commit's, side by side (issue 21).

Runs, on this machine and in one run (bench/campaign.py):

- ``auv-campaign examples/robustness.yaml --trials 10000 --law all --workers 2`` (sampling
  and report included) for the baseline commit (default 45b0f3d, the last numpy batch
  engine: a git worktree of it, run with this venv) and for this tree, alternating;
- the engines' own µs per trial-step at 100, 1000 and 10 000 trials (one process);
- the floor: the operations and ``math`` calls one trial-step makes times their cost here;
- each node's start to its first published message (bench/node_start.py) and the wall time
  of ``auv-offline --law fsmc``, both trees alternating;

then prints the figures and, with ``--write``, replaces the section "## Campaign engine" of
docs/benchmarks.md (the rest of the file is left alone).

    .venv/bin/python scripts/bench_campaign.py [--baseline 45b0f3d] [--repeats 2] \\
        [--write docs/benchmarks.md]
"""

from __future__ import annotations

import argparse
import datetime as dt
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # bench/ is not an installed package

from bench import campaign as cb  # noqa: E402
from bench import node_start  # noqa: E402
from bench.common import CONFIG, cpu_model, median, write_section  # noqa: E402

HEADING = "## Campaign engine (issue 21)"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", default="45b0f3d", help="commit of the engine to compare")
    ap.add_argument("--repeats", type=int, default=2, help="runs of the full command, each")
    ap.add_argument("--start-repeats", type=int, default=5,
                    help="node starts and auv-offline runs per node and tree")
    ap.add_argument("--write", type=Path, default=None, help="docs/benchmarks.md to update")
    args = ap.parse_args()
    log = lambda text: print(text, flush=True)  # noqa: E731
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True).stdout.strip()
    lines = [HEADING, "", f"{dt.date.today()}, {cpu_model()}, Python "
             f"{platform.python_version()}; this tree {head} against {args.baseline} "
             "(its numpy batch engine), both with this venv. Command: "
             "`.venv/bin/python scripts/bench_campaign.py --write docs/benchmarks.md`.", ""]
    with cb.Worktree(args.baseline) as base:
        env = base.env()
        log(f"== full command ({' '.join(cb.FULL)}), {args.repeats} x each, alternating")
        full = cb.full_command(env, args.repeats, log)
        log("== µs per trial-step, one process, all laws")
        rates = cb.per_trial_step(env, log)
        log("== node start to first message")
        with tempfile.TemporaryDirectory(prefix="auv_bench_start_") as tmp:
            trees = {"baseline": (base.dir / CONFIG.relative_to(ROOT), env),
                     "this": (CONFIG, None)}
            starts = node_start.compare(Path(tmp), trees, [base.dir / "src", ROOT / "src"],
                                        args.start_repeats, log)
        log("== auv-offline")
        offline = cb.offline_walls(env, args.start_repeats, log)
    walls = {k: median([r["wall_s"] for r in v]) for k, v in full.items()}
    ratio = walls["baseline"] / walls["this"]
    lines += ["| `auv-campaign examples/robustness.yaml --trials 10000 --law all --workers 2` "
              "| baseline | this tree | ratio |", "|:---|---:|---:|---:|"]
    for key, label in (("wall_s", "wall time, sampling and report included [s]"),
                       ("engine_s", "of which the runs (the CLI's figure) [s]"),
                       ("peak_mb", "peak RSS of a process [MB]")):
        b, t = (median([r[key] for r in full[k]]) for k in ("baseline", "this"))
        lines.append(f"| {label} | {b:.1f} | {t:.1f} | {b / t:.2f}x |")
    lines += ["", f"Each figure the median of {args.repeats} runs (all: "
              + "; ".join(f"{k} " + ", ".join(f"{r['wall_s']:.1f}" for r in v) + " s"
                          for k, v in full.items()) + f"). **Speed-up {ratio:.2f}x** (target "
              "5x).", "", "| trials (duration) | baseline µs per trial-step | this tree | "
              "ratio |", "|:---|---:|---:|---:|"]
    for n, duration in cb.SIZES:
        b, t = rates["baseline"][n], rates["this"][n]
        lines.append(f"| {n} ({duration:g} s) | {b:.3f} | {t:.3f} | {b / t:.2f}x |")
    costs = cb.op_costs_ns()
    lines += ["", "The floor: what one trial-step computes (counted by running the loop's "
              "source as Python), times each operation's cost here (compiled, independent "
              "arguments: a throughput):", "",
              "| law | adds | multiplies | divisions | math calls | floor [ns] | measured, "
              "the loop alone [ns] |", "|:---|---:|---:|---:|:---|---:|---:|"]
    for law in ("smc", "fsmc", "robust"):
        counts = cb.operation_counts(law)
        floor = cb.floor_ns(counts, costs)
        calls = ", ".join(f"{k} {v:.1f}" for k, v in sorted(counts.items())
                          if k not in ("add", "mul", "div") and v > 0)
        lines.append(f"| {law} | {counts.get('add', 0):.0f} | {counts.get('mul', 0):.0f} | "
                     f"{counts.get('div', 0):.1f} | {calls} | {sum(floor.values()):.0f} | "
                     f"{cb.measured_ns(law):.0f} |")
    lines += ["", "Costs [ns]: " + ", ".join(f"{k} {v:.2f}" for k, v in sorted(costs.items()))
              + ".", ""]
    lines += ["Start-up (medians of "
              f"{args.start_repeats}, alternating; bench/node_start.py says what is timed):", "",
              "| | baseline [s] | this tree [s] | this − baseline [s] |", "|:---|---:|---:|---:|"]
    for exe in node_start.NODES:
        b, t = median(starts["baseline"][exe]), median(starts["this"][exe])
        lines.append(f"| {exe}: start to first published message | {b:.3f} | {t:.3f} | "
                     f"{t - b:+.3f} |")
    b, t = median(offline["baseline"]), median(offline["this"])
    lines += [f"| `auv-offline --law fsmc` (100 s run), wall | {b:.3f} | {t:.3f} | {t - b:+.3f} |",
              "", "All start-up samples [s]: " + "; ".join(
                  f"{name} {exe} " + ", ".join(f"{v:.2f}" for v in vals)
                  for name, per in starts.items() for exe, vals in per.items()) + ".", ""]
    text = "\n".join(lines)
    print("\n" + text)
    if args.write:
        write_section(args.write, HEADING, text)
        print(f"wrote {args.write}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
