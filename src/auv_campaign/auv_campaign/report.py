"""Campaign report: campaign.json (per trial), campaign.md (rates, percentiles, worst trials), PNGs.

Success of a trial = the bounds of its scoring (auv_campaign.scoring) all met, no divergence,
and for a 3-D mission its end reached: the paper's (:data:`auv_evaluation.metrics.PAPER_BOUNDS`,
docs/paper_notes.md), the REMUS 100's (:data:`auv_evaluation.metrics.REMUS_BOUNDS`,
docs/remus100.md) or a 3-D mission's per-leg targets (docs/guidance3d.md). The most influential
parameter of a law is the sampled parameter with the largest |Spearman rank correlation| with
the scoring's primary metric (s_e_max_ss, max_cross_track) over that law's trials.
"""

from __future__ import annotations

import json
import math
import shlex
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from auv_campaign.sampling import Campaign
from auv_campaign.scoring import Scoring, scoring
from auv_evaluation.closed_loop import COMPLETE, ENDINGS
from auv_evaluation.vehicles import meets

Record = Mapping[str, Any]

PERCENTILES = (5, 25, 50, 75, 95, 99)
COLORS = {"smc": "tab:red", "fsmc": "tab:blue", "smc_bl": "tab:green", "robust": "tab:purple",
          "pid_los": "tab:orange"}
RC = {"font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10, "legend.fontsize": 9}


def _finite(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _json_record(r: Record, sc: Scoring) -> dict[str, Any]:
    """A record for JSON: non-finite metrics (a run that ended before t_ss, a mission that
    scored no leg) as null (a draw is validated, so finite)."""
    out = dict(r)
    for k in sc.metrics:
        out[k] = _finite(out[k])
    return out


def figure_names(sc: Scoring) -> tuple[str, str, str]:
    """The report's PNGs: the primary metric's histogram, the other percentile metrics'
    histograms, the primary metric against the most influential parameter."""
    key = sc.primary[0]
    return (f"hist_{key}.png", "hist_chattering.png" if sc.kind == "2d" else "hist_more.png",
            f"scatter_{key}.png")


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k / n."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def _ranks(v: np.ndarray) -> np.ndarray:
    """Ranks with ties averaged (NaNs are never tied)."""
    order = np.argsort(v, kind="mergesort")
    sv = v[order]
    new = np.r_[True, sv[1:] != sv[:-1]]  # the first of each group of equal values
    starts = np.flatnonzero(new)
    ends = np.r_[starts[1:], len(v)] - 1
    r = np.empty(len(v))
    r[order] = (0.5 * (starts + ends))[np.cumsum(new) - 1]
    return r


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman rank correlation (0 when either side is constant)."""
    if len(x) < 3:
        return 0.0
    rx, ry = _ranks(np.asarray(x, float)), _ranks(np.asarray(y, float))
    sx, sy = rx.std(), ry.std()
    if sx == 0 or sy == 0:
        return 0.0
    return float(np.mean((rx - rx.mean()) * (ry - ry.mean())) / (sx * sy))


def by_law(records: Sequence[Record]) -> dict[str, list[Record]]:
    out: dict[str, list[Record]] = {}
    for r in records:
        out.setdefault(str(r["law"]), []).append(r)
    return out


def failure_mode(r: Record, sc: Scoring) -> str | None:
    """None (success), 'diverged', 'lost control' (the scoring's lost metric at or beyond its
    limit, or a mission not ended) or 'tracks, misses a bound'."""
    if r["success"]:
        return None
    if r["diverged"]:
        return "diverged"
    key, limit, _ = sc.lost
    if not float(r[key]) < limit or (sc.must_complete and r["ending"] != ENDINGS[COMPLETE]):
        return "lost control"
    return "tracks, misses a bound"


def spec(campaign: Campaign) -> Scoring:
    """The campaign's scoring: its bounds, how they are met and what they are called."""
    return scoring(campaign.base)


def summary(campaign: Campaign, records: Sequence[Record]) -> dict[str, Any]:
    """Per-law success rates, per-bound pass rates, percentiles and sensitivities."""
    out: dict[str, Any] = {}
    v = spec(campaign)
    names = campaign.random_names
    for law, recs in by_law(records).items():
        n = len(recs)
        k = sum(bool(r["success"]) for r in recs)
        lo, hi = wilson(k, n)
        se = np.array([r[v.primary[0]] for r in recs], float)
        sens = {p: spearman(np.array([r["draw"][p] for r in recs]), se) for p in names}
        out[law] = {
            "trials": n, "successes": k, "success_rate": k / n if n else 0.0,
            "success_ci95": [lo, hi],
            "bound_pass_rate": {b: float(np.mean([meets(float(r[b]), lim, v.inclusive)
                                                  for r in recs]))
                                for b, lim in v.bounds.items()},
            "diverged": int(sum(bool(r["diverged"]) for r in recs)),
            "failure_modes": {mode: sum(failure_mode(r, v) == mode for r in recs)
                              for mode in ("diverged", "lost control",
                                           "tracks, misses a bound")},
            "saturated_fraction_median_of_lost": float(np.median(
                [r[v.saturation] for r in recs if failure_mode(r, v) == "lost control"]
                or [0.0])),
            "percentiles": {m: {f"p{p}": float(v) for p, v in zip(
                PERCENTILES, np.percentile(np.array([r[m] for r in recs], float),
                                           PERCENTILES))}
                            | {"max": float(np.max([r[m] for r in recs]))}
                            for m, _ in v.percentiles},
            f"spearman_{v.primary[0]}": dict(sorted(sens.items(), key=lambda kv: -abs(kv[1]))),
        }
    return out


def severity(r: Record, bounds: Mapping[str, float]) -> float:
    """Largest metric / bound over ``bounds`` (> 1 fails, and 1 where a bound is met only
    below it; inf if diverged early or a zero bound is exceeded)."""
    return max(float(r[b]) / lim if lim > 0 else (math.inf if float(r[b]) > 0 else 0.0)
               for b, lim in bounds.items())


def reproduce_command(campaign: Campaign, trial: int, law: str) -> str:
    """The one command that re-runs a trial's draw with the scalar loop."""
    args = ["auv-campaign", campaign.source, "--trial", str(trial), "--law", law,
            "--seed", str(campaign.seed)]
    for key, opt in (("scenario.duration", "--duration"), ("scenario.t_ss", "--t-ss")):
        if key in campaign.overrides:
            args += [opt, repr(float(campaign.base[key]))]
    return shlex.join(args)


def _draw_text(campaign: Campaign, draw: Mapping[str, float], top: int | None = None) -> str:
    """Sampled parameters as deviations from the base; with ``top``, the most extreme first.

    Extremeness is |x - centre| / half-width (uniform) or / std (normal), x in the
    distribution's own units (absolute value, factor on the base, or offset from it).
    """
    items = []
    for d in campaign.parameters:
        if d.kind == "fixed":
            continue
        v, b = float(draw[d.name]), float(campaign.base[d.name])
        if d.mode == "factor" and b == 0.0:
            continue  # a zero coefficient stays zero
        x = {"abs": v, "factor": v / b if b else 0.0, "offset": v - b}[d.mode]
        centre = 0.5 * (d.a + d.b) if d.kind == "uniform" else d.a
        spread = 0.5 * (d.b - d.a) if d.kind == "uniform" else d.b
        z = abs(x - centre) / spread if spread > 0 else 0.0
        if d.mode == "factor":
            txt = f"{d.name} {100 * (x - 1):+.1f} %"
        elif d.mode == "offset":
            txt = f"{d.name} {x:+.3g}"
        else:
            txt = f"{d.name} = {v:.4g}"
        items.append((z, txt))
    if top is not None:
        items.sort(key=lambda it: -it[0])
        items = items[:top]
    return ", ".join(t for _, t in items)


def write_json(path: Path, campaign: Campaign, records: Sequence[Record],
               info: Mapping[str, Any], summ: Mapping[str, Any]) -> None:
    """campaign.json: the campaign, run info, per-law summary, one record per trial."""
    v = spec(campaign)
    doc = {
        "campaign": {"name": campaign.name, "file": campaign.source,
                     "base": campaign.base_path, "seed": campaign.seed,
                     "trials": campaign.n_trials, "laws": list(campaign.laws),
                     "overrides": campaign.overrides,
                     "parameters": {d.name: d.describe() for d in campaign.parameters},
                     "spec_bounds": dict(v.bounds), "spec_inclusive": v.inclusive,
                     "notes": list(campaign.notes)},
        "run": dict(info),
        "summary": summ,
        "trials": [_json_record(r, v) for r in records],
    }
    path.write_text(json.dumps(doc, allow_nan=False) + "\n")  # compact: the C encoder


def _fmt(v: float) -> str:
    if not math.isfinite(v):
        return "∞" if v > 0 else "—"
    return f"{v:.3g}"


def bound_label(name: str, sc: Scoring) -> str:
    """A bound's column label, with ≤ where it is met at the bound."""
    label = sc.bound_labels[name]
    return label.replace(" < ", " ≤ ") if sc.inclusive else label


def headline_table(summ: Mapping[str, Any], v: Scoring) -> list[str]:
    """Markdown rows: success rate of each law against the vehicle's bounds."""
    rows = [f"| law | trials | success (all {v.bounds_name}) | 95 % CI | "
            + " | ".join(bound_label(b, v) for b in v.bounds) + " | diverged |",
            "|:---|---:|---:|:---:|" + "---:|" * len(v.bounds) + "---:|"]
    for law, s in summ.items():
        lo, hi = s["success_ci95"]
        rows.append(f"| {law.upper()} | {s['trials']} | **{100 * s['success_rate']:.1f} %** "
                    f"| {100 * lo:.1f}–{100 * hi:.1f} % | "
                    + " | ".join(f"{100 * s['bound_pass_rate'][b]:.1f} %" for b in v.bounds)
                    + f" | {s['diverged']} |")
    return rows


def write_markdown(path: Path, campaign: Campaign, records: Sequence[Record],
                   info: Mapping[str, Any], figures: Sequence[str],
                   summ: Mapping[str, Any]) -> None:
    """campaign.md: headline rates, uncertainties, percentiles, sensitivity, worst trials."""
    laws = list(summ)
    v = spec(campaign)
    L: list[str] = [f"# Robustness campaign: {campaign.name}", ""]
    L += [f"`{info['command']}`", "",
          f"Base config `{campaign.base_path}`; {campaign.n_trials} draws × "
          f"{len(laws)} law(s) = {len(records)} runs of "
          f"{campaign.base['scenario.duration']:g} s at dt = {campaign.base['sim.dt']:g} s, "
          f"seed {campaign.seed}. Ran {info['date']} on {info['machine']}: "
          f"{info['wall_s']:.1f} s wall with {info['where']} "
          f"({info['us_per_trial_step']:.3f} µs per trial-step).", "",
          *(f"**Note:** {note}." for note in campaign.notes), *([""] if campaign.notes else []),
          f"## Success rate against {v.bounds_name}", "",
          (f"A trial succeeds when every bound holds after t_ss = "
           f"{campaign.base['scenario.t_ss']:g} s (and the state stays finite)." if v.kind == "2d"
           else f"A trial succeeds when every bound holds on every straight leg from "
           f"{campaign.base['mission3d.leg_settle']:g} s after its turn, the state stays "
           "finite and the mission reaches its end."), ""]
    L += headline_table(summ, v)
    L += ["", f"Failure modes: *lost control* = {v.lost[2]}; *tracks, misses a bound* = "
          f"follows the path but misses one of {v.bounds_name}.", "",
          f"| law | diverged | lost control (median {v.saturation}) | tracks, misses a bound |",
          "|:---|---:|---:|---:|"]
    for law, s in summ.items():
        fm = s["failure_modes"]
        L.append(f"| {law.upper()} | {fm['diverged']} | {fm['lost control']} "
                 f"({100 * s['saturated_fraction_median_of_lost']:.0f} %) | "
                 f"{fm['tracks, misses a bound']} |")
    L += ["", "## Uncertainties", "", "| parameter | base value | draw |", "|:---|---:|:---|"]
    for d in campaign.parameters:
        L.append(f"| `{d.name}` | {float(campaign.base[d.name]):.6g} | {d.describe()} |")
    if campaign.overrides:
        L += ["", "Fixed overrides: " + ", ".join(f"`{k}` = {v!r}"
                                                  for k, v in campaign.overrides.items()) + "."]
    L += ["", "## Percentiles", ""]
    for m, label in v.percentiles:
        L += [f"**{label}**", "", "| law | " + " | ".join(f"p{p}" for p in PERCENTILES)
              + " | max |", "|:---|" + "---:|" * (len(PERCENTILES) + 1)]
        for law in laws:
            pc = summ[law]["percentiles"][m]
            L.append(f"| {law.upper()} | " + " | ".join(_fmt(pc[f"p{p}"]) for p in PERCENTILES)
                     + f" | {_fmt(pc['max'])} |")
        L.append("")
    L += ["## Sensitivity", "",
          f"Spearman rank correlation of each sampled parameter with {v.primary[1]}; "
          "the eight largest in magnitude.", "",
          "| parameter | " + " | ".join(f"ρ ({law.upper()})" for law in laws) + " |",
          "|:---|" + "---:|" * len(laws)]
    rho = f"spearman_{v.primary[0]}"
    names = sorted(campaign.random_names, key=lambda p: -max(
        abs(summ[law][rho].get(p, 0.0)) for law in laws))
    for p in names[:8]:
        L.append(f"| `{p}` | " + " | ".join(f"{summ[law][rho][p]:+.3f}" for law in laws)
                 + " |")
    L += ["", "## Worst trials", "",
          f"Ranked by the largest metric / bound ratio over {v.bounds_name} "
          f"({'> 1' if v.inclusive else '≥ 1'} fails). "
          f"Each command re-runs the draw with the loop of `{v.tool}` and prints its "
          "metrics; the full draws are in `campaign.json`.", ""]
    for law, recs in by_law(records).items():
        worst = sorted(recs, key=lambda r: (-severity(r, v.bounds), r["trial"]))[:10]
        L += [f"### {law.upper()}", "",
              "| trial | worst ratio | " + " | ".join(lab for _, lab in v.worst_columns)
              + " | largest deviations of the draw | reproduce |",
              "|---:|---:|" + "---:|" * len(v.worst_columns) + ":---|:---|"]
        for r in worst:
            L.append(f"| {r['trial']} | {_fmt(severity(r, v.bounds))} | "
                     + " | ".join(_fmt(r[key]) for key, _ in v.worst_columns)
                     + f" | {_draw_text(campaign, r['draw'], 4)} | "
                     f"`{reproduce_command(campaign, r['trial'], law)}` |")
        L.append("")
        L += ["<details><summary>full draws of these trials</summary>", ""]
        for r in worst:
            L.append(f"- trial {r['trial']}: {_draw_text(campaign, r['draw'])}")
        L += ["", "</details>", ""]
    if figures:
        L += ["## Figures", ""]
        for f in figures:
            L += [f"![{f}]({f})", ""]
    path.write_text("\n".join(L) + "\n")


def _canvas(size: tuple[float, float]) -> Figure:
    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _log_bins(values: Sequence[np.ndarray], n: int = 40) -> np.ndarray:
    v = np.concatenate([a[np.isfinite(a) & (a > 0)] for a in values] or [np.array([1.0])])
    if len(v) == 0:
        v = np.array([1e-3, 1.0])
    lo, hi = np.log10(v.min()), np.log10(v.max())
    if hi - lo < 1e-6:
        lo, hi = lo - 0.5, hi + 0.5
    return np.logspace(lo, hi, n + 1)


def _metric(recs: Sequence[Record], key: str) -> np.ndarray:
    v = np.array([r[key] for r in recs], float)
    finite = v[np.isfinite(v)]
    cap = finite.max() if len(finite) else 1.0
    return np.where(np.isfinite(v), v, cap)  # diverged trials drawn at the largest value


def write_figures(out: Path, campaign: Campaign, records: Sequence[Record],
                  summ: Mapping[str, Any]) -> list[str]:
    """Histograms of the primary metric and of the other percentile metrics (the
    chattering figures in 2-D); the primary metric vs the most influential parameter."""
    groups = by_law(records)
    veh = spec(campaign)
    names = figure_names(veh)
    key0, label0 = veh.primary
    bound = veh.bounds[key0]
    axis0 = label0.replace(" [m]", "")
    with rc_context(RC):
        fig = _canvas((7.5, 4.5))
        ax = fig.add_subplot()
        vals = {law: _metric(recs, key0) for law, recs in groups.items()}
        bins = _log_bins(list(vals.values()))
        for law, v in vals.items():
            rate = 100 * summ[law]["success_rate"]
            ax.hist(v, bins=bins, histtype="stepfilled", alpha=0.45,
                    color=COLORS.get(law, "tab:gray"), edgecolor=COLORS.get(law, "tab:gray"),
                    label=f"{law.upper()} (success {rate:.1f} %)")
        ax.axvline(bound, color="k", ls="--", lw=1, label=f"the bound {bound:g} m")
        ax.set_xscale("log")
        ax.set_xlabel(f"{label0} (log scale)")
        ax.set_ylabel("trials")
        ax.set_title(f"{campaign.name}: {axis0}, {campaign.n_trials} draws")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / names[0])

        more = veh.percentiles[1:]
        fig = _canvas((5.0 * len(more), 4.2))
        for j, (key, label) in enumerate(more):
            ax = fig.add_subplot(1, len(more), j + 1)
            vals = {law: _metric(recs, key) for law, recs in groups.items()}
            bins = _log_bins(list(vals.values()))
            for law, v in vals.items():
                ax.hist(v, bins=bins, histtype="stepfilled", alpha=0.45,
                        color=COLORS.get(law, "tab:gray"), edgecolor=COLORS.get(law, "tab:gray"),
                        label=law.upper())
            ax.set_xscale("log")
            ax.set_xlabel(label.replace(", t ≥ t_ss", "") + " (log)")
            ax.set_ylabel("trials")
            ax.legend()
        fig.suptitle("Chattering after t_ss: total variation per second of the inputs"
                     if veh.kind == "2d" else "Depth error and fin angles on the legs")
        fig.tight_layout()
        fig.savefig(out / names[1])

        fig = _canvas((5.0 * max(1, len(groups)), 4.3))
        for j, (law, recs) in enumerate(groups.items()):
            ax = fig.add_subplot(1, len(groups), j + 1)
            sens = summ[law][f"spearman_{key0}"]
            if not sens:
                continue
            p = next(iter(sens))
            x = np.array([r["draw"][p] for r in recs], float)
            y = _metric(recs, key0)
            ok = np.array([bool(r["success"]) for r in recs])
            ax.scatter(x[ok], y[ok], s=6, color=COLORS.get(law, "tab:gray"), alpha=0.6,
                       label=f"meets {veh.bounds_name}")
            ax.scatter(x[~ok], y[~ok], s=10, color="k", marker="x", alpha=0.7, label="fails")
            ax.axhline(bound, color="k", ls="--", lw=1)
            ax.set_yscale("log")
            ax.set_xlabel(f"{p} (Spearman ρ = {sens[p]:+.2f})")
            ax.set_ylabel(label0)
            ax.set_title(f"{law.upper()}: {axis0.split(',')[0]} vs its most influential "
                         "parameter")
            ax.legend(loc="best")
        fig.tight_layout()
        fig.savefig(out / names[2])
    return list(names)
