"""The paper's result figures (Figs 5-9, plus the fuzzy gains) for one or more runs.

Every figure overlays all runs: SMC dashed and drawn first (semi-transparent, so
its chattering does not hide FSMC), FSMC solid on top, other laws in between.
Uses matplotlib's object API with the Agg canvas only, so no pyplot state is touched.
"""

from __future__ import annotations

import os
import traceback
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np
from matplotlib import rc_context
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

Trajectory = Mapping[str, np.ndarray]
Row = tuple[str, Callable[[Trajectory], np.ndarray]]

DPI = 120
SIZE = (8.0, 6.0)
SIZE_ZOOM = (10.0, 6.8)
RC = {"font.size": 10, "axes.labelsize": 10, "axes.titlesize": 10, "legend.fontsize": 9,
      "xtick.labelsize": 9, "ytick.labelsize": 9, "figure.titlesize": 12,
      "path.simplify": True, "agg.path.chunksize": 20000}
STYLES = {
    "smc": {"color": "tab:red", "linestyle": "--", "linewidth": 1.0, "alpha": 0.7, "zorder": 2},
    "fsmc": {"color": "tab:blue", "linestyle": "-", "linewidth": 1.4, "alpha": 1.0, "zorder": 3},
}
OTHER_COLORS = ("tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:olive")
DRAW_RANK = {"smc": 0, "fsmc": 2}  # unknown labels rank 1: between SMC and FSMC
FILES = ("fig5_path.png", "fig6_errors.png", "fig7_speeds.png", "fig8_alpha.png",
         "fig9_inputs.png", "fig10_gains.png", "fig11_actuators.png")
NEEDS = ((), (), (), ("alpha_dot",), (), ("kappa_u", "kappa_q"),  # columns beyond the state's
         ("delta_s", "delta_r", "n"))  # a vehicle with actuators (remus100)


def _col(name: str) -> Callable[[Trajectory], np.ndarray]:
    return lambda tr: np.asarray(tr[name], dtype=float)


def _ordered(runs: Mapping[str, Trajectory]) -> list[tuple[str, Trajectory, dict]]:
    """Runs in drawing order with their line styles."""
    labels = sorted(runs, key=lambda k: DRAW_RANK.get(k.lower(), 1))
    out, n_other = [], 0
    for label in labels:
        style = STYLES.get(label.lower())
        if style is None:
            style = {"color": OTHER_COLORS[n_other % len(OTHER_COLORS)], "linestyle": "-.",
                     "linewidth": 1.1, "alpha": 0.85, "zorder": 2.5}
            n_other += 1
        out.append((label, runs[label], style))
    return out


def _spans(t: np.ndarray, flag: np.ndarray) -> list[tuple[float, float]]:
    """(start, width) of the intervals where flag is set, each sample held for one step."""
    on = np.asarray(flag) > 0
    if len(t) == 0 or not on.any():
        return []
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    te = np.append(t, t[-1] + dt)
    edges = np.diff(on.astype(np.int8), prepend=0, append=0)
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(float(te[a]), float(te[b] - te[a])) for a, b in zip(starts, ends)]


def _new_figure(size: tuple[float, float], top_in: float) -> Figure:
    """Agg figure with fixed margins (constrained layout costs ~40 % of the run time)."""
    fig = Figure(figsize=size, dpi=DPI)
    FigureCanvasAgg(fig)
    w, h = size
    fig.subplots_adjust(left=0.85 / w, right=1.0 - 0.2 / w, bottom=0.55 / h,
                        top=1.0 - top_in / h, hspace=0.14, wspace=0.22)
    return fig


def _finish(fig: Figure, axes: Sequence[Axes], title: str, path: Path) -> Path:
    """Figure-level legend above the axes (never over data), save, release."""
    handles, labels = [], []
    for ax in axes:
        ax.grid(True, alpha=0.35, linewidth=0.6)
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    h = fig.get_figheight()
    fig.suptitle(title, y=1.0 - 0.08 / h, va="top")
    if handles:
        fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 1.0 - 0.38 / h),
                   ncol=min(len(labels), 6), frameon=False)
    fig.savefig(path, dpi=DPI, pil_kwargs={"compress_level": 3})
    fig.clear()
    return path


def _time_figure(ordered: list[tuple[str, Trajectory, dict]], rows: Sequence[Row],
                 title: str, path: Path, t_zoom: float | None,
                 shade: Sequence[str | None] = (),
                 marks: Sequence[tuple[float, str]] = ()) -> Path:
    """Stacked time series, one row per quantity, optional zoom column for t >= t_zoom;
    ``marks`` (t [s], text): a dashed line each (parameters set at runtime)."""
    t_end = max(float(tr["t"][-1]) for _, tr, _ in ordered)
    t_start = min(float(tr["t"][0]) for _, tr, _ in ordered)
    zoom = t_zoom is not None and t_start < t_zoom < t_end
    fig = _new_figure(SIZE_ZOOM if zoom else SIZE, 1.0 if zoom else 0.75)
    axes = fig.subplots(len(rows), 2 if zoom else 1, sharex="col", squeeze=False,
                        gridspec_kw={"width_ratios": [2, 1]} if zoom else None)
    for i, (ylabel, fn) in enumerate(rows):
        flag = shade[i] if i < len(shade) else None
        for label, tr, style in ordered:
            t, y = np.asarray(tr["t"], dtype=float), fn(tr)
            axes[i, 0].plot(t, y, label=label.upper(), **style)
            if zoom:
                m = t >= t_zoom
                axes[i, 1].plot(t[m], y[m], **style)
            if flag is not None and flag in tr:
                spans = _spans(t, tr[flag])
                for ax in axes[i]:
                    if spans:
                        ax.broken_barh(spans, (0.0, 1.0), transform=ax.get_xaxis_transform(),
                                       facecolor=style["color"], alpha=0.25, edgecolor="none",
                                       label=f"{label.upper()} saturated", zorder=1)
        for t_mark, text in marks:
            for j, ax in enumerate(axes[i]):
                ax.axvline(t_mark, color="0.35", linestyle="--", linewidth=0.8, zorder=0)
                if i == 0 and j == 0:
                    ax.annotate(text, (t_mark, 1.0), xycoords=ax.get_xaxis_transform(),
                                xytext=(2, -2), textcoords="offset points", fontsize=7,
                                va="top", color="0.25")
        axes[i, 0].set_ylabel(ylabel)
        axes[i, 0].set_xlim(t_start, t_end)
        if zoom:
            axes[i, 1].set_xlim(t_zoom, t_end)
    axes[-1, 0].set_xlabel("t [s]")
    if zoom:
        axes[-1, 1].set_xlabel("t [s]")
        axes[0, 1].set_title(f"zoom: t ≥ {t_zoom:g} s")
        axes[0, 0].set_title("whole run")
    return _finish(fig, list(axes.flat), title, path)


def _path_figure(ordered: list[tuple[str, Trajectory, dict]], path: Path) -> Path:
    """Fig 5: x against depth z with the reference path, depth axis pointing down."""
    fig = _new_figure(SIZE, 0.75)
    ax = fig.subplots()
    ref = max((tr for _, tr, _ in ordered), key=lambda tr: float(np.ptp(tr["x_F"])))
    ax.plot(ref["x_F"], ref["z_F"], color="black", linewidth=0.8, label="reference path",
            zorder=4)
    for label, tr, style in ordered:
        ax.plot(tr["x"], tr["z"], label=label.upper(), **style)
    first = ordered[0][1]
    ax.plot(first["x"][0], first["z"][0], marker="o", color="black", markersize=5,
            linestyle="none", label="start", zorder=5)
    ax.invert_yaxis()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("depth z [m] (down positive)")
    x_end = float(max(np.max(tr["x"]) for _, tr, _ in ordered))
    ins = ax.inset_axes([0.56, 0.56, 0.41, 0.38])
    lo = x_end - 20.0
    for _, tr, style in ordered:
        m = np.asarray(tr["x"]) >= lo
        ins.plot(tr["x"][m], tr["z"][m], **style)
    m = np.asarray(ref["x_F"]) >= lo
    ins.plot(ref["x_F"][m], ref["z_F"][m], color="black", linewidth=0.8, zorder=4)
    ins.invert_yaxis()
    ins.set_title("last 20 m", fontsize=8)
    ins.tick_params(labelsize=7)
    ins.grid(True, alpha=0.35, linewidth=0.6)
    ins.ticklabel_format(axis="y", useOffset=False)
    ax.indicate_inset_zoom(ins, edgecolor="0.4")
    return _finish(fig, [ax], "Fig 5 — Spatial convergence of variable-depth path following",
                   path)


def run_jobs(jobs: Sequence[Callable[[], object]], workers: int) -> None:
    """Run independent jobs, split over ``workers`` forked processes (POSIX; else in turn)."""
    if workers <= 1 or not hasattr(os, "fork") or len(jobs) < 2:
        for job in jobs:
            job()
        return
    children = []
    for w in range(1, min(workers, len(jobs))):
        pid = os.fork()
        if pid == 0:  # child: its share of the jobs, then leave without cleanup handlers
            code = 0
            try:
                for job in jobs[w::workers]:
                    job()
            except BaseException:  # noqa: BLE001 - any failure is reported by the exit code
                traceback.print_exc()
                code = 1
            os._exit(code)
        children.append(pid)
    try:
        for job in jobs[0::workers]:
            job()
    finally:
        failed = [pid for pid in children
                  if os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) != 0]
    if failed:
        raise RuntimeError(f"figure worker process(es) {failed} failed (traceback above)")


def make_figures(runs: Mapping[str, Mapping[str, np.ndarray]], out_dir: Path, U_d: float,
                 *, t_zoom: float | None = 60.0, workers: int | None = None,
                 marks: Mapping[str, Sequence[tuple[float, str]]] | None = None
                 ) -> list[Path]:
    """Write Figs 5-10 for the runs (label -> trajectory) into out_dir; return the PNG paths.

    Figures whose columns (:data:`NEEDS`) some run lacks are not drawn.

    ``t_zoom``: start of the right-hand zoom column of the time plots (None: no zoom).
    ``workers``: processes rendering the figures (default: up to 2, one per core).
    ``marks``: label -> (t [s], text) of each parameter set at runtime, drawn on every
    time plot.
    """
    workers = min(2, os.cpu_count() or 1) if workers is None else workers
    if not runs:
        raise ValueError("no runs to plot")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ordered = _ordered(runs)
    marked = sorted({(t, f"{label.upper()}: {text}" if len(runs) > 1 else text)
                     for label, ms in (marks or {}).items() for t, text in ms})
    f5, f6, f7, f8, f9, f10, f11 = (out_dir / name for name in FILES)
    jobs: list[Callable[[], Path]] = [  # one per figure, independent
        lambda: _path_figure(ordered, f5),
        lambda: _time_figure(ordered, [
            ("$s_e$ [m]", lambda tr: np.hypot(tr["x_e"], tr["z_e"])),
            ("$\\nu_e$ [rad]", _col("nu_e")),
            ("$U_e = U - U_d$ [m/s]", lambda tr: np.asarray(tr["U"], dtype=float) - U_d),
        ], "Fig 6 — Path-following errors", f6, t_zoom, marks=marked),
        lambda: _time_figure(ordered, [
            ("surge $u$ [m/s]", _col("u")),
            ("heave $w$ [m/s]", _col("w")),
            ("pitch rate $q$ [rad/s]", _col("q")),
        ], "Fig 7 — Linear and angular speeds", f7, t_zoom, marks=marked),
        lambda: _time_figure(ordered, [
            ("$\\alpha$ [rad]", _col("alpha")),
            ("$\\dot\\alpha$ [rad/s]", _col("alpha_dot")),
        ], "Fig 8 — Angle of attack and its derivative", f8, t_zoom,
            marks=marked),
        lambda: _time_figure(ordered, [
            ("$\\tau_u$ [N]", _col("tau_u")),
            ("$\\tau_q$ [N m]", _col("tau_q")),
        ], "Fig 9 — Control inputs (shaded: saturation active)", f9, t_zoom,
            shade=("sat_u", "sat_q"), marks=marked),
        lambda: _time_figure(ordered, [
            ("$\\kappa_u$ [m/s$^2$]", _col("kappa_u")),
            ("$\\kappa_q$ [rad/s$^2$]", _col("kappa_q")),
        ], "Switching gains $\\kappa_u$, $\\kappa_q$ (fixed for SMC, fuzzy-tuned for FSMC)",
            f10, None, marks=marked),
        lambda: _time_figure(ordered, [
            ("$\\tau_q$ asked [N m]", _col("tau_q")),
            ("stern plane $\\delta_s$ [deg]", lambda tr: np.degrees(tr["delta_s"])),
            ("rudder $\\delta_r$ [deg]", lambda tr: np.degrees(tr["delta_r"])),
            ("propeller $n$ [rad/s]", _col("n")),
        ], "Actuators: fins and propeller beside the law's pitch moment", f11, t_zoom,
            marks=marked),
    ]
    paths = [f5, f6, f7, f8, f9, f10, f11]
    # a run without the suite's guidance / controller topics (another stack's bag) has no
    # alpha_dot or kappa: Figs 8 and 10 are left out rather than drawn from nothing
    keep = [i for i, needs in enumerate(NEEDS)
            if all(c in tr for _, tr, _ in ordered for c in needs)]
    with rc_context(RC):
        run_jobs([jobs[i] for i in keep], workers)
    return [paths[i] for i in keep]
