"""The figures of a 3-D mission, in-process (auv-mission3d) or from bags (auv-evaluate): the
track in 3-D, the top view, depth and the cross- and vertical-track errors, the fins and the
propeller. Trajectories are the column dicts of closed_loop3d (t, x, y, z, s, y_e, z_e,
delta_r, delta_s, n)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

FIGURES3 = ("track3d.png", "mission3d.png", "actuators3d.png")


def path_samples(path: Any, trajs: Mapping[str, Mapping[str, np.ndarray]], step: float = 0.5
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(s, (n, 3) points) of the path from s = 0 to the largest s the runs reached."""
    s_max = max(float(np.nanmax(tr["s"])) for tr in trajs.values())
    s = np.arange(0.0, max(s_max, step) + step, step)
    pts = [path.point(float(v)) for v in s]
    return s, np.array([(p.x_F, p.y_F, p.z_F) for p in pts])


def figures3(trajs: Mapping[str, Mapping[str, np.ndarray]], path: Any, out: Path,
             fin_limits: tuple[float, float] | None = None) -> list[str]:
    """Write :data:`FIGURES3` into ``out``; their file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s_path, pts = path_samples(path, trajs)
    fig = plt.figure(figsize=(9, 7))
    ax = fig.add_subplot(projection="3d")
    ax.plot(pts[:, 1], pts[:, 0], pts[:, 2], "k--", lw=1, label="path")
    for law, tr in trajs.items():
        ax.plot(tr["y"], tr["x"], tr["z"], lw=1, label=law)
    ax.set(xlabel="east [m]", ylabel="north [m]", zlabel="depth [m]", title="track")
    ax.invert_zaxis()
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / FIGURES3[0], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    ax[0, 0].plot(pts[:, 1], pts[:, 0], "k--", lw=1, label="path")
    for law, tr in trajs.items():
        ax[0, 0].plot(tr["y"], tr["x"], lw=1, label=law)
        ax[0, 1].plot(tr["t"], tr["z"], lw=1, label=law)
        ax[1, 0].plot(tr["t"], tr["y_e"], lw=1, label=law)
        ax[1, 1].plot(tr["t"], tr["z_e"], lw=1, label=law)
    first = next(iter(trajs.values()))
    z_at_s = np.interp(first["s"], s_path, pts[:, 2])
    ax[0, 1].plot(first["t"], z_at_s, "k--", lw=1, label="path at s")
    ax[0, 0].set(xlabel="east [m]", ylabel="north [m]", title="top view")
    ax[0, 0].set_aspect("equal", adjustable="datalim")
    ax[0, 1].set(xlabel="t [s]", ylabel="depth [m]", title="depth")
    ax[0, 1].invert_yaxis()
    ax[1, 0].set(xlabel="t [s]", ylabel="y_e [m]", title="cross-track error")
    ax[1, 1].set(xlabel="t [s]", ylabel="z_e [m]", title="vertical-track error")
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / FIGURES3[1], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for law, tr in trajs.items():
        ax[0].plot(tr["t"], np.degrees(tr["delta_r"]), lw=1, label=law)
        ax[1].plot(tr["t"], np.degrees(tr["delta_s"]), lw=1, label=law)
        ax[2].plot(tr["t"], tr["n"] * 60.0 / (2.0 * math.pi), lw=1, label=law)
    if fin_limits is not None:
        for a, lim in zip(ax[:2], fin_limits):
            for sign in (-1.0, 1.0):
                a.axhline(sign * math.degrees(lim), color="k", ls="--", lw=0.8)
    ax[0].set(ylabel="rudder [deg]", title="fins and propeller")
    ax[1].set(ylabel="stern planes [deg]")
    ax[2].set(xlabel="t [s]", ylabel="propeller [rpm]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / FIGURES3[2], dpi=110)
    plt.close(fig)
    return list(FIGURES3)
