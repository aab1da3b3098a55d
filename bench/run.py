"""The suite's benchmarks (issue 6), run by ``scripts/bench.sh``.

1. in-process step cost against a forward-Euler peer measured in the same run;
2. the bare DDS ring (the floor) against the real lockstep suite, and overhead variants;
3. scaling of 10 s / 100 s / 1000 s runs, in-process and over DDS, with peak RSS per node;
4. recorder throughput (lossless msg/s, against the SingleThreadedExecutor in the same run)
   and the evaluator's time for the 100 s bag;
5. the live view (issue 13): lockstep with scene_node + live_bridge + one Foxglove client
   against the suite alone, interleaved, with every process's CPU inside the timed loop
   (its own section of docs/benchmarks.md).

Every figure is a median of repeated runs (the spread is printed); every ratio is against a
baseline measured in this run. ``--quick`` runs tiny sizes to check that everything works
(figures are then meaningless and targets are not judged). The full run writes its section
of docs/benchmarks.md (``--md``) and leaves the other sections (the campaign's) alone.
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench import bag_io, dds_lockstep, dds_ring, live, step_cost  # noqa: E402
from bench.common import (  # noqa: E402
    ROOT,
    Results,
    elapsed,
    fmt,
    git_revision,
    load_average,
    log,
    machine_info,
    median,
    remove_tree,
    spread,
    temp_workdir,
    write_section,
)

REMUS_CONFIG = ROOT / "examples" / "remus" / "variable_depth.yaml"
HEADING = "## Suite (issue 6)"
S1, S2, S3, S4 = ("1. In-process step cost", "2. DDS floor and lockstep",
                  "3. Scaling with run length", "4. Bags")
LIVE_HEADING, S5 = "## Live view (issue 13)", "5. Live view: lockstep with a Foxglove client"


@dataclass(frozen=True)
class Sizes:
    step_duration: float  # s per closed-loop run
    step_repeats: int
    parts_number: int
    parts_repeats: int
    peer_steps: int
    ring_repeats: int
    suite_duration: float
    suite_repeats: int
    variants: bool  # run the overhead variants
    inproc: tuple[tuple[float, int], ...]  # (duration s, repeats)
    dds: tuple[tuple[float, int], ...]
    flood_rates: tuple[float, ...]  # msg/s
    flood_seconds: float
    eval_repeats: int
    live_duration: float = 20.0  # s per lockstep run of the live comparison
    live_repeats: int = 5


FULL = Sizes(100.0, 5, 20000, 5, 10000, 3, 20.0, 3, True,
             ((10.0, 5), (100.0, 5), (1000.0, 3)), ((10.0, 3), (100.0, 2), (1000.0, 1)),
             (5000.0, 10000.0, 15000.0, 20000.0, 30000.0), 2.0, 3)
QUICK = Sizes(2.0, 2, 500, 2, 500, 1, 2.0, 1, False,
              ((1.0, 1), (2.0, 1)), ((1.0, 1), (2.0, 1)), (2000.0,), 0.25, 1,
              live_duration=2.0, live_repeats=1)


def _ok(quick: bool, cond: bool) -> bool | None:
    return None if quick else bool(cond)


# ------------------------------------------------------------------ 1. step cost


def bench_step_cost(res: Results, z: Sizes, quick: bool) -> None:
    log(f"\n== {S1}")
    # interleaved, one repeat of each at a time, so that drift of this VM hits all alike
    peer, floor, loops = [], [], {"fsmc": {"cpu_us": []}, "smc": {"cpu_us": []}}
    step_cost.euler_peer_step(z.peer_steps, 1)  # warm-up runs, discarded
    for law in loops:
        step_cost.closed_loop_step(law, min(z.step_duration, 10.0), 1)
    for _ in range(z.step_repeats):
        peer += step_cost.euler_peer_step(z.peer_steps, 1)
        floor += step_cost.euler_peer_step(z.peer_steps, 1, style="float")
        for law, out in loops.items():
            out["cpu_us"] += step_cost.closed_loop_step(law, z.step_duration, 1)["cpu_us"]
    res.add(S1, "baseline: forward-Euler vertical-plane peer (numpy style)", median(peer),
            "µs/step", noise=spread(peer))
    res.add(S1, "  the same peer in plain floats (Python floor of a step)", median(floor),
            "µs/step", noise=spread(floor))
    for law in ("fsmc", "smc"):
        cpu = loops[law]["cpu_us"]
        res.add(S1, f"closed-loop step, {law} (RK4 + guidance + controller + log row)",
                median(cpu), "µs/step", noise=spread(cpu),
                note="compiled (auv_evaluation.compiled), 100 s run with its log, per step")
    pairs = [a / b for a, b in zip(loops["fsmc"]["cpu_us"], floor)]
    res.add(S1, "ratio fsmc closed-loop step / plain-float Euler peer (per interleaved pair)",
            median(pairs), "x", target="<= 4", ok=_ok(quick, median(pairs) <= 4.0),
            noise=spread(pairs))
    parts = step_cost.parts(z.parts_number, z.parts_repeats)
    over = median(parts.pop("call_overhead_us"))
    labels = {"rhs_us": "plant right-hand side eq. (1)+(3)",
              "plant_step_us": "plant step: RK4 (4 right-hand sides) + saturation (sim_node)",
              "path_point_us": "path point, eq. (30)",
              "guidance_us": "LOS guidance update (los_guidance_node)",
              "controller_fsmc_us": "FSMC update (fsmc_controller_node)"}
    for key, label in labels.items():
        v = [x - over for x in parts[key]]
        res.add(S1, f"  per message, as Python: {label}", median(v), "µs/call",
                noise=spread(v))
    res.raw["step_cost"] = {"peer": peer, "float_peer": floor, "loops": loops, "parts": parts}
    for line in step_cost.profile_top(duration=min(z.step_duration, 20.0)):
        res.note(S1, line)


# ------------------------------------------------------------------ 2. DDS


def bench_dds(res: Results, z: Sizes, quick: bool, work: Path) -> None:
    log(f"\n== {S2}")
    rings, suites = [], []
    steps = int(round(z.suite_duration / dds_lockstep.DT))
    for i in range(max(z.ring_repeats, z.suite_repeats)):  # interleaved: drift hits both
        if i < z.ring_repeats:
            # like for like: as many round trips as the suite's steps, timed from the first
            r = dds_ring.run_ring(work, steps, warmup=0, name=f"ring{i}")
            if not r.ok:
                raise RuntimeError(r.error)
            rings.append(r)
            log(f"  ring {i}: {r.step_ms:.3f} ms/step")
        if i < z.suite_repeats:
            s = dds_lockstep.run_suite(work, z.suite_duration, name=f"suite{i}")
            if not s.ok:
                raise RuntimeError(s.error)
            suites.append(s)
            log(f"  suite {i}: {s.step_ms:.3f} ms/step")
    floor = median(r.step_ms for r in rings)
    step = median(s.step_ms for s in suites)
    res.add(S2, "floor: bare 3-process ring, same topics / types / QoS / executor", floor,
            "ms/step", noise=spread([r.step_ms for r in rings]),
            note=f"median round trip {fmt(median(x for r in rings for x in r.rtt_ms))} ms")
    res.add(S2, "lockstep suite, 100 Hz control (sim + guidance + FSMC)", step, "ms/step",
            noise=spread([s.step_ms for s in suites]))
    res.add(S2, "ratio lockstep step / floor", step / floor, "x", target="<= 1.3",
            ok=_ok(quick, step / floor <= 1.3))
    rtf = [s.rtf for s in suites]
    res.add(S2, "lockstep real-time factor", median(rtf), "x real time", noise=spread(rtf),
            note=f"the floor alone allows {fmt(10.0 / floor)}x")
    # the REMUS 100 (6-DOF, sensors, actuators, allocation) beside a paper run, interleaved
    remus, paper = [], []
    for i in range(z.suite_repeats):
        for runs, kw in ((paper, {}), (remus, {"law": "robust", "params_file": REMUS_CONFIG})):
            s = dds_lockstep.run_suite(work, z.suite_duration, name=f"pair{i}_{len(runs)}"
                                       f"_{'remus' if kw else 'paper'}", **kw)
            if not s.ok:
                raise RuntimeError(s.error)
            runs.append(s)
    res.add(S2, "REMUS 100 lockstep step (robust, examples/remus/variable_depth.yaml)",
            median(s.step_ms for s in remus), "ms/step",
            noise=spread([s.step_ms for s in remus]))
    r_rtf, p_rtf = [s.rtf for s in remus], [s.rtf for s in paper]
    res.add(S2, "REMUS 100 lockstep real-time factor", median(r_rtf), "x real time",
            noise=spread(r_rtf), target=">= 5", ok=_ok(quick, median(r_rtf) >= 5.0),
            note=f"paper's in the same pairs {fmt(median(p_rtf))}x; ratio "
                 f"{fmt(median(r_rtf) / median(p_rtf))}")
    res.raw["dds"] = {"ring_ms": [r.step_ms for r in rings],
                      "suite_ms": [s.step_ms for s in suites]}
    if not z.variants:
        return
    log("  overhead variants (1 run each, ratio to the floor above)")
    variants = [("ring, SingleThreadedExecutor", {"executor": "single"}),
                ("ring, SingleThreadedExecutor with executor.spin()",
                 {"executor": "single", "spin": "spin"}),
                ("ring, new messages built every step (the nodes fill theirs in place)",
                 {"fresh": True}),
                ("ring, no use_sim_time (no /clock subscriptions)", {"sim_time": False}),
                ("ring, QoS depth 10 instead of 1000", {"depth": 10})]
    for label, kw in variants:
        r = dds_ring.run_ring(work, steps, warmup=0, name="var_" + "_".join(map(str, kw)),
                              **kw)
        if r.ok:
            res.add(S2, f"  {label}", r.step_ms, "ms/step", note=f"{r.step_ms / floor:.2f}x floor")
        else:
            res.add(S2, f"  {label}", None, "ms/step", note="failed: " + r.error[:200])
    os.environ["AUV_EXECUTOR"] = "single"
    try:
        s = dds_lockstep.run_suite(work, z.suite_duration, name="suite_single")
    finally:
        os.environ.pop("AUV_EXECUTOR", None)
    if s.ok:
        res.add(S2, "  lockstep suite with AUV_EXECUTOR=single (the old default)", s.step_ms,
                "ms/step", note=f"{s.step_ms / step:.2f}x the suite on EventsExecutor")


# ------------------------------------------------------------------ 3. scaling


def _flat(series: list[tuple[float, int]]) -> float:
    """VmRSS growth [MB] from 20 % of a run to its end (after start-up allocations)."""
    if len(series) < 3:
        return math.nan
    t_end = series[-1][0]
    start = [kb for t, kb in series if t >= 0.2 * t_end]
    return (series[-1][1] - start[0]) / 1024.0 if start else math.nan


def bench_scaling(res: Results, z: Sizes, quick: bool, work: Path) -> Path | None:
    log(f"\n== {S3}")
    inproc = step_cost.inprocess_scaling(tuple(d for d, _ in z.inproc), dict(z.inproc))
    walls = {d: median(v["wall_s"]) for d, v in inproc.items()}
    for d, v in inproc.items():
        res.add(S3, f"in-process {d:g} s: wall time", walls[d], "s", noise=spread(v["wall_s"]),
                note=f"peak RSS {v['maxrss_kb'] / 1024:.0f} MB (log of the run "
                     f"{step_cost.log_bytes(d) / 2**20:.1f} MB, preallocated)")
    (d_mid, _), (d_long, _) = z.inproc[-2], z.inproc[-1]
    k = d_long / d_mid
    ratio = walls[d_long] / walls[d_mid]
    res.add(S3, f"in-process {d_long:g} s / {d_mid:g} s wall", ratio, "x",
            target=f"<= {1.1 * k:g}", ok=_ok(quick, ratio <= 1.1 * k))
    runs: dict[float, list] = {}
    bag100 = None
    for d, repeats in z.dds:
        runs[d] = []
        for i in range(repeats):
            bag = work / f"bag_{d:g}_{i}"
            s = dds_lockstep.run_suite(work, d, record=bag, name=f"scale_{d:g}_{i}")
            if not s.ok:
                raise RuntimeError(s.error)
            runs[d].append(s)
            log(f"  DDS {d:g} s run {i}: loop {s.loop_wall:.1f} s")
            if i == 0 and bag100 is None and d == z.dds[-2][0]:
                bag100 = bag
            elif bag != bag100:
                remove_tree(bag)
    for d, rs in runs.items():
        loops = [s.loop_wall for s in rs]
        rss = ", ".join(f"{n} {median(s.rss_mb[n] for s in rs):.0f}" for n in rs[0].rss_mb)
        res.add(S3, f"DDS lockstep {d:g} s (recorded): loop wall time", median(loops), "s",
                noise=spread(loops), note=f"peak RSS [MB]: {rss}")
    (d_mid, _), (d_long, _) = z.dds[-2], z.dds[-1]
    ratio = median(s.loop_wall for s in runs[d_long]) / median(s.loop_wall for s in runs[d_mid])
    k = d_long / d_mid
    res.add(S3, f"DDS {d_long:g} s / {d_mid:g} s loop wall", ratio, "x",
            target=f"<= {1.1 * k:g}", ok=_ok(quick, ratio <= 1.1 * k))
    long_run, mid_run = runs[d_long][0], runs[d_mid][0]
    for node, peak in long_run.rss_mb.items():
        growth = _flat(long_run.rss_series.get(node, []))
        ratio = peak / mid_run.rss_mb[node]
        res.add(S3, f"peak RSS of {node}, {d_long:g} s run / {d_mid:g} s run", ratio, "x",
                target="<= 1.1 (flat)", ok=_ok(quick, ratio <= 1.1),
                note=f"{peak:.0f} MB; VmRSS growth over the last 80 % of the run "
                     f"{fmt(growth)} MB")
    res.raw["scaling"] = {"inproc": inproc, "dds": {
        d: [{"loop_s": s.loop_wall, "rss_mb": s.rss_mb, "cpu_s": s.cpu_s} for s in rs]
        for d, rs in runs.items()}}
    return bag100


# ------------------------------------------------------------------ 4. bags


def bench_bags(res: Results, z: Sizes, quick: bool, work: Path, bag: Path | None,
               suite_rtf: float | None) -> None:
    log(f"\n== {S4}")
    found = {}
    for executor in ("events", "single"):
        os.environ["AUV_EXECUTOR"] = executor
        try:
            out = []
            for rate in z.flood_rates:
                f = bag_io.flood(work, rate, int(rate * z.flood_seconds),
                                 name=f"flood_{executor}_{rate:g}")
                out.append(f)
                log(f"  recorder ({executor}) at {f.rate_sent:.0f} msg/s: "
                    f"{f.recorded}/{f.sent} recorded" + (f" {f.error[:200]}" if f.error else ""))
        finally:
            os.environ.pop("AUV_EXECUTOR", None)
        found[executor] = out
    best = bag_io.max_lossless(found["events"])
    base = bag_io.max_lossless(found["single"])
    demand = 9 * 100 * suite_rtf if suite_rtf else None
    tested = ", ".join(f"{f.rate_sent:.0f}: {f.lost} lost" for f in found["events"])
    res.add(S4, "recorder: highest rate with no loss at it or below (EventsExecutor)", best,
            "msg/s",
            target=f">= lockstep demand {fmt(demand)} msg/s" if demand else "",
            ok=_ok(quick, best is not None and demand is not None and best >= demand),
            note=f"tested {tested}")
    tested = ", ".join(f"{f.rate_sent:.0f}: {f.lost} lost" for f in found["single"])
    res.add(S4, "  baseline: the same recorder on SingleThreadedExecutor", base, "msg/s",
            note=f"tested {tested}")
    if bag is None:
        return
    d = z.dds[-2][0]
    t_ss = None if d > 60.0 else d / 2  # the paper's t_ss = 60 s needs a longer run
    with_fig = bag_io.evaluator_seconds(bag, work / "eval_fig", z.eval_repeats, t_ss=t_ss)
    no_fig = bag_io.evaluator_seconds(bag, work / "eval_nofig", z.eval_repeats, figures=False,
                                      t_ss=t_ss)
    size = sum(p.stat().st_size for p in bag.rglob("*") if p.is_file()) / 2**20
    res.add(S4, f"auv-evaluate of the {d:g} s bag, figures included", median(with_fig),
            "s", target="< 2 s", ok=_ok(quick, median(with_fig) < 2.0), noise=spread(with_fig),
            note=f"bag {size:.1f} MB; process start and imports included")
    res.add(S4, "  the same with --no-figures", median(no_fig), "s", noise=spread(no_fig))


# ------------------------------------------------------------------ 5. live view


SUITE_NODES = ("sim_node", "los_guidance_node", "fsmc_controller_node")
LIVE_PROCS = ("scene_node", "live_bridge", "live_client")
LIVE_LABELS = {
    "alone": "baseline: lockstep suite alone",
    "scene": "the suite with scene_node (its scene publisher, as with --record)",
    "layout": "with scene_node + live_bridge + 1 client showing the layout",
    "all": "  the same, the client subscribed to every channel",
    "uncapped": "  the layout with the bridge's rate cap off (live.max_rate 0)",
}


def bench_live(res: Results, z: Sizes, quick: bool, work: Path) -> None:
    log(f"\n== {S5}")
    sets, frames = [], []
    for i in range(z.live_repeats):  # interleaved: drift hits every variant alike
        runs, got = live.run_set(work, z.live_duration, i)
        sets.append(runs)
        frames.append(got)
        log("  " + ", ".join(f"{k} RTF {r.rtf:.2f}" for k, r in runs.items()))
    for key, label in LIVE_LABELS.items():
        rtf = [s[key].rtf for s in sets]
        res.add(S5, f"{label}: real-time factor", median(rtf), "x real time",
                noise=spread(rtf))
    # the target: the live node and one client against the suite without them; the
    # suite publishes its scene (scene_node, also started by --record) in both
    for key, base, target in (("layout", "scene", ">= 0.9"), ("layout", "alone", ""),
                              ("all", "scene", ""), ("uncapped", "scene", ""),
                              ("scene", "alone", "")):
        ratio = [s[key].rtf / s[base].rtf for s in sets]
        res.add(S5, f"ratio RTF {key} / {base} (per set)", median(ratio), "x", target=target,
                noise=spread(ratio), ok=_ok(quick, median(ratio) >= 0.9) if target else None)
    for key in ("scene", *live.VARIANTS):  # where the CPU goes, inside the timed loop
        for proc in LIVE_PROCS if key != "scene" else LIVE_PROCS[:1]:
            cores = [s[key].loop_cores.get(proc, math.nan) for s in sets]
            res.add(S5, f"  {key}: {proc} CPU in the loop", median(cores), "cores",
                    noise=spread(cores))
        if key != "scene":
            rate = [sum(f[key].values()) / s[key].loop_wall for s, f in zip(sets, frames)]
            res.add(S5, f"  {key}: frames the client received per wall s of the loop",
                    median(rate), "frames/s", noise=spread(rate),
                    note="counted by the client, not decoded")
    for key in LIVE_LABELS:  # the extra DDS readers' cost on the suite's own writers
        per_step = [sum(s[key].loop_cores.get(n, math.nan) for n in SUITE_NODES)
                    * s[key].loop_wall / s[key].steps * 1e3 for s in sets]
        res.add(S5, f"suite nodes' CPU per lockstep step, {key}", median(per_step), "ms",
                noise=spread(per_step))
    busy = [s[k].loop_cores.get(dds_lockstep.MACHINE, math.nan) for s in sets for k in s]
    res.note(S5, "layout topics: " + ", ".join(live.layout_topics()))
    res.note(S5, "the target is judged against 'scene': the issue compares the suite with and "
                 "without the live node and its client, and the scene topics are the suite's "
                 "own (scene_node runs with --record too); 'layout / alone' also charges "
                 "scene_node to the view")
    res.note(S5, "the client receives and counts every frame but does not decode payloads: "
                 "a Foxglove client decodes on the user's machine. It runs on this machine's "
                 "cores here, a real one does not: scene_node and live_bridge are what stays "
                 "on the machine of the suite")
    res.note(S5, "live.max_rate (default 30 Hz per topic, wall time): capped topics are read "
                 "by a best-effort depth-1 reader polled when due, so messages over the cap "
                 "never reach Python; 'uncapped' reads and forwards every message")
    res.note(S5, f"whole machine busy during the loops: {fmt(median(busy))} of {os.cpu_count()} "
                 f"cores (median; {spread(busy)}): other engineers' jobs share this machine")
    res.raw["live"] = [{k: {"rtf": r.rtf, "loop_cores": r.loop_cores, "frames": f.get(k)}
                        for k, r in s.items()} for s, f in zip(sets, frames)]


# ------------------------------------------------------------------ report


def markdown(res: Results, quick: bool, command: str, wall_s: float,
             heading: str = HEADING, sections: tuple[str, ...] = (S1, S2, S3, S4)) -> str:
    info = machine_info()
    lines = [heading, "",
             f"Measured {dt.datetime.now().strftime('%Y-%m-%d %H:%M')} on {info['nproc']}-core "
             f"{info['cpu']}, {info['memory']}, Linux {info['kernel']}, Python "
             f"{info['python']}, rclpy {info['rclpy']}, {info['rmw']}, commit "
             f"{git_revision()}; load average at the end {load_average()}. Whole run "
             f"{wall_s / 60:.1f} min.", "", "```bash", command, "```", "",
             "Medians of repeated runs, spread as min..max (n). CPU time per step in-process; "
             "wall time over DDS, timed by sim_node's own log lines (start-up, discovery and "
             "the 0.5 s settle excluded). Every ratio is against a baseline measured in this "
             "same run. Figures on this shared 2-core VM drift by up to ±30 % between runs "
             "hours apart, ratios much less.", ""]
    if quick:
        lines += ["**--quick run: tiny sizes, figures not meaningful, targets not judged.**", ""]
    for section in sections:
        figs = [f for f in res.figures if f.section == section]
        if not figs:
            continue
        lines += [f"### {section}", "", "| figure | value | target | | spread | note |",
                  "|:---|---:|:---|:---:|:---|:---|"]
        for f in figs:
            label = f.label.replace("  ", "&nbsp;&nbsp;", 1) if f.label.startswith("  ") \
                else f.label
            value = f"{fmt(f.value)} {f.unit}".strip()
            lines.append(f"| {label} | {value} | {f.target} | {f.verdict} | {f.noise} | "
                         f"{f.note.replace('|', '/')} |")
        for note in res.notes.get(section, []):
            lines.append(f"- {note}")
        lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="bench.sh", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny sizes: check that it runs")
    ap.add_argument("--md", type=Path, default=None,
                    help="markdown file to update (default: docs/benchmarks.md for a full run, "
                         "none for --quick)")
    ap.add_argument("--json", type=Path, default=None, help="also dump every raw figure here")
    ap.add_argument("--keep", type=Path, default=None, help="keep the work folder here")
    ap.add_argument("--only", nargs="+", choices=("step", "dds", "scaling", "bags", "live"),
                    default=("step", "dds", "scaling", "bags", "live"))
    args = ap.parse_args(argv)
    z = QUICK if args.quick else FULL
    md = args.md if args.md is not None else (None if args.quick else
                                              ROOT / "docs" / "benchmarks.md")
    work = temp_workdir(args.keep)
    res = Results()
    t0 = time.monotonic()
    log(f"bench: {'quick' if args.quick else 'full'} run, work folder {work}")
    try:
        if "step" in args.only:
            bench_step_cost(res, z, args.quick)
        if "dds" in args.only:
            bench_dds(res, z, args.quick, work)
        bag = bench_scaling(res, z, args.quick, work) if "scaling" in args.only else None
        if "bags" in args.only:
            rtf = next((f.value for f in res.figures if f.label == "lockstep real-time factor"),
                       None)
            bench_bags(res, z, args.quick, work, bag, rtf)
        if "live" in args.only:
            bench_live(res, z, args.quick, work)
    finally:
        if args.keep is None:
            remove_tree(work)
    log(f"\nbench: done in {elapsed(t0)}")
    missed = [f.label for f in res.figures if f.passed is False]
    log("targets missed: " + ("; ".join(missed) if missed else "none"))
    command = "./scripts/bench.sh" + (" --quick" if args.quick else "") + (
        f" --only {' '.join(args.only)}" if len(args.only) < 5 else "")
    if md is not None:
        wall = time.monotonic() - t0
        if set(args.only) - {"live"}:
            write_section(md, HEADING, markdown(res, args.quick, command, wall))
        if "live" in args.only:
            write_section(md, LIVE_HEADING, markdown(res, args.quick, command, wall,
                                                     LIVE_HEADING, (S5,)))
        log(f"bench: wrote {md}")
    if args.json is not None:
        res.dump(args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
