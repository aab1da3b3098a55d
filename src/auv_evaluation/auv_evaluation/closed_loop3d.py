"""The in-process 3-D closed loop: the REMUS 100, 3-D guidance and one 3-D law.

The lockstep order of the 2-D loop (auv_evaluation.closed_loop): the measured state k ->
guidance3d -> the law's (tau_u, tau_q, tau_r) -> allocation (auv_fsmc_controller.actuation
allocate3) -> one period of the plant in its current (auv_sim_node.remus_sim); the law's
observers get what the allocation achieved. Written once, run compiled
(auv_evaluation.compiled) or, with ``AUV_ENGINE=python``, interpreted.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Callable, Mapping, NamedTuple

import numpy as np

from auv_common.params3d import path3_from_config
from auv_common.paths3d import Path3Params, path3_params, path_point3, track_errors
from auv_evaluation.closed_loop import COMPLETE, DIVERGED, ENDINGS, RAN
from auv_evaluation.compiled import bind, compiled, engine_mode, is_cached
from auv_evaluation.metrics import AT_LIMIT
from auv_fsmc_controller.actuation import AllocationParams, allocate3, allocation_from_config
from auv_fsmc_controller.laws3d import LAW3_NAMES, law3_module
from auv_los_guidance.guidance3d import (
    Guidance3Params,
    guidance3_params_from_config,
    guidance3_start,
    guidance3_step,
)
from auv_sim_node.remus_sim import (
    CURRENT_COLUMN,
    RemusSim,
    remus_advance,
    remus_draws,
    remus_finite,
    remus_measure,
    remus_sim_from_config,
    remus_start,
    white,
)

# The trajectory table's columns, in the order closed_loop3 writes them (true state; the
# errors at the guidance's virtual target for the true position).
COLUMNS3 = ("t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
            "s", "s_dot", "x_F", "y_F", "z_F", "chi_F", "nu_F", "x_e", "y_e", "z_e",
            "chi_e", "nu_e", "chi_los", "nu_los", "psi_ref", "theta_ref", "psi_d", "theta_d",
            "r_d", "q_d", "u_d", "alpha_hat", "beta_hat", "tau_u", "tau_q", "tau_r",
            "delta_r", "delta_s", "n", "sat_u", "sat_q", "sat_r", "kappa_r")


def law3_step(p: Any, st: Any, t: float, y: Any, ref: Any) -> Any:
    """The 3-D law's step (laws3d/<law>.py): :func:`engine3` binds it."""
    raise NotImplementedError("closed_loop3 runs with a law bound in: use engine3(law)")


def law3_applied(p: Any, st: Any, tau_u: float, tau_q: float, tau_r: float) -> Any:
    """The 3-D law's ``applied``: :func:`engine3` binds it."""
    raise NotImplementedError("closed_loop3 runs with a law bound in: use engine3(law)")


def closed_loop3(sim: RemusSim, alloc: AllocationParams, path: Path3Params,
                 guide: Guidance3Params, law: Any, law_state: Any, s0: float, v0: Any, n: int,
                 log: np.ndarray, draws: np.ndarray) -> tuple[int, int]:
    """Run up to ``n`` steps from vehicle state v0 = (state, actuators, current variation);
    return (last row k, ending). Rows 0..k go into ``log`` while it has rows. A mission
    ends at the first step whose virtual target reached the path's end; a state no longer
    finite ends the run at the last finite one."""
    g_state = guidance3_start(s0)
    s, act, gm = v0
    dt = sim.dt
    for k in range(n):
        t = k * dt
        y = remus_measure(sim, s, white(draws, k))
        g_state, g = guidance3_step(guide, path, g_state, t, y)
        law_state, c = law3_step(law, law_state, t, y, g)
        a = allocate3(alloc, y, y[6], act, c.tau_u, c.tau_q, c.tau_r, dt)  # as tuned: over ground
        if k < log.shape[0]:
            x_e, y_e, z_e = track_errors(path_point3(path, g.s), s[0], s[1], s[2])
            # three short tuples: numba takes no tuple literal this long as one
            state = (t, s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10],
                     s[11], g.s, g.s_dot)
            ref = (g.x_F, g.y_F, g.z_F, g.chi_F, g.nu_F, x_e, y_e, z_e, g.chi_e, g.nu_e,
                   g.chi_los, g.nu_los, g.psi_ref, g.theta_ref, g.psi_d, g.theta_d, g.r_d,
                   g.q_d, g.u_d, g.alpha_hat, g.beta_hat)
            out = (c.tau_u, c.tau_q, c.tau_r, act[0], act[1], act[2], 1.0 if a.sat_u else 0.0,
                   1.0 if a.sat_q else 0.0, 1.0 if a.sat_r else 0.0, c.kappa_r)
            for j in range(len(state)):
                log[k, j] = state[j]
            for j in range(len(ref)):
                log[k, len(state) + j] = ref[j]
            for j in range(len(out)):
                log[k, len(state) + len(ref) + j] = out[j]
        if k == n - 1:
            break
        if g.s >= path.s_end:
            return k, COMPLETE
        s, act, gm = remus_advance(sim, t, s, act, gm, a.cmd, draws[k, CURRENT_COLUMN])
        law_state = law3_applied(law, law_state, a.tau_u, a.tau_q, a.tau_r)
        if not remus_finite(s, act, gm):
            return k, DIVERGED
    return n - 1, RAN


def engine3(law: str, mode: str | None = None) -> Callable[..., tuple[int, int]]:
    """:func:`closed_loop3` with the 3-D law ``law`` bound in: compiled, or as Python."""
    return _engine3(law, mode or engine_mode())


def bindings3(law: str) -> dict[str, Any]:
    """What :func:`closed_loop3` runs: the 3-D law's step and applied."""
    module = law3_module(law)
    return {"law3_step": module.step, "law3_applied": module.applied}


@functools.cache
def _engine3(law: str, mode: str) -> Callable[..., tuple[int, int]]:
    bound = bindings3(law)
    if mode == "python":
        return bind(closed_loop3, bound)
    return compiled(closed_loop3, bound)


class Setup3(NamedTuple):
    law: str
    sim: RemusSim
    alloc: AllocationParams
    path: Any  # HelixPath | WaypointPath3
    path_params: Path3Params
    guide: Guidance3Params
    law_params: Any
    s0: float
    v0: Any
    n: int
    draws: np.ndarray


def setup3(cfg: Mapping[str, Any], law: str | None = None, duration: float | None = None
           ) -> Setup3:
    """The arguments of :func:`closed_loop3` for a config of params3d.load_config3."""
    name = law or str(cfg["control3d.law"])
    dt = float(cfg["sim.dt"])
    T = float(cfg["scenario.duration"] if duration is None else duration)
    n = int(round(T / dt)) + 1
    sim = remus_sim_from_config(cfg)
    alloc = allocation_from_config(cfg)
    path = path3_from_config(cfg)
    return Setup3(name, sim, alloc, path, path3_params(path), guidance3_params_from_config(cfg),
                  law3_module(name).params_from_config(cfg, alloc.model),
                  float(cfg["guidance.s0"]), remus_start(sim, cfg), n, remus_draws(cfg, n))


def simulate3(su: Setup3, mode: str | None = None) -> tuple[dict[str, np.ndarray], str]:
    """(trajectory columns, ending) of a :class:`Setup3` run with a full log."""
    log = np.empty((su.n, len(COLUMNS3)))
    run = engine3(su.law, mode)
    k, ending = run(su.sim, su.alloc, su.path_params, su.guide, su.law_params,
                    law3_module(su.law).start(su.law_params), su.s0, su.v0, su.n, log,
                    su.draws)
    return {name: log[:k + 1, j].copy() for j, name in enumerate(COLUMNS3)}, ENDINGS[ending]


def run_mission3(cfg: Mapping[str, Any], law: str | None = None,
                 duration: float | None = None, mode: str | None = None
                 ) -> tuple[dict[str, np.ndarray], str]:
    """(trajectory columns, ending) of one 3-D run of a config of params3d.load_config3."""
    return simulate3(setup3(cfg, law, duration), mode)


# ------------------------------------------------------------------ metrics per leg

def leg_line_errors(traj: Mapping[str, np.ndarray], path: Any, s_lo: float, s_hi: float,
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(cross-track, depth) errors [m] of the true positions against the straight line of
    the path between s_lo and s_hi: horizontal distance to it (right positive) and depth
    below it, measured against the line itself, not the guidance's target."""
    a, b = path.point(s_lo), path.point(s_hi)
    dx, dy = b.x_F - a.x_F, b.y_F - a.y_F
    length = math.hypot(dx, dy)
    ux, uy = dx / length, dy / length
    ex, ey = traj["x"] - a.x_F, traj["y"] - a.y_F
    along = ex * ux + ey * uy
    cross = ux * ey - uy * ex
    depth = a.z_F + (b.z_F - a.z_F) * np.clip(along / length, 0.0, 1.0)
    return cross, traj["z"] - depth


def window_metrics(traj: Mapping[str, np.ndarray], window: np.ndarray, cross: np.ndarray,
                   depth: np.ndarray, delta_max_r: float, delta_max_s: float
                   ) -> dict[str, float]:
    """Over the rows of ``window``: max and rms |cross-track| and |depth error|, the fins'
    largest angles and the share of steps at their limits."""
    t = traj["t"][window]
    dr, ds = np.abs(traj["delta_r"][window]), np.abs(traj["delta_s"][window])
    return {"scored": float(t[-1] - t[0]), "t_start": float(t[0]),
            "max_cross_track": float(np.max(np.abs(cross[window]))),
            "max_depth_error": float(np.max(np.abs(depth[window]))),
            "rms_cross_track": float(np.sqrt(np.mean(cross[window] ** 2))),
            "rms_depth_error": float(np.sqrt(np.mean(depth[window] ** 2))),
            "max_rudder": float(np.max(dr)), "max_stern": float(np.max(ds)),
            "rudder_at_limit": float(np.mean(dr >= AT_LIMIT * delta_max_r)),
            "stern_at_limit": float(np.mean(ds >= AT_LIMIT * delta_max_s))}


def leg_metrics(traj: Mapping[str, np.ndarray], path: Any, legs: tuple, settle: float,
                delta_max_r: float, delta_max_s: float) -> list[dict[str, float]]:
    """Per straight leg (s_start, s_end): the window from ``settle`` s after the virtual
    target entered the leg to when it left it; max |cross-track| and max |depth error|
    against the leg's line, the fins' largest angles and steps at their limits there."""
    out = []
    t, s = traj["t"], traj["s"]
    for i, (s_lo, s_hi) in enumerate(legs):
        inside = np.nonzero(s >= s_lo)[0]
        window = (t >= t[inside[0]] + settle) & (s <= s_hi) if inside.size else None
        if window is None or not window.any():
            out.append({"leg": i, "scored": 0.0})
            continue
        cross, depth = leg_line_errors(traj, path, s_lo, s_hi)
        out.append({"leg": i, **window_metrics(traj, window, cross, depth, delta_max_r,
                                               delta_max_s)})
    return out


def path_metrics(traj: Mapping[str, np.ndarray], settle: float, delta_max_r: float,
                 delta_max_s: float) -> list[dict[str, float]]:
    """A path without straight legs (a helix) as one leg from t = ``settle`` s to the end,
    its errors the path-tangential ones at the virtual target: y_e across, z_e below."""
    window = traj["t"] >= settle
    if not window.any():
        return [{"leg": 0, "scored": 0.0}]
    return [{"leg": 0, **window_metrics(traj, window, traj["y_e"], traj["z_e"], delta_max_r,
                                        delta_max_s)}]


def warm3(cfg: Mapping[str, Any], report: Callable[[str], None] | None = None) -> list[str]:
    """Compile the 3-D loop of each 3-D law the disk cache does not hold yet (a 1 s run of
    ``cfg``, a config of params3d.load_config3); the laws compiled."""
    todo = [law for law in LAW3_NAMES if not is_cached(closed_loop3, bindings3(law))]
    for law in todo:
        if report is not None:
            report(law)
        run_mission3(cfg, law, duration=1.0, mode="compiled")
    return todo


if __name__ == "__main__":  # python -m auv_evaluation.closed_loop3d PARAMS_FILE: setup_venv.sh
    import sys
    import time

    from auv_common.params3d import load_config3

    t0 = time.perf_counter()
    done = warm3(load_config3(sys.argv[1]), report=lambda law: print(
        f"setup: compiling the 3-D closed loop for remus100 {law} (once per change of its "
        "sources)", file=sys.stderr))
    if done:
        print(f"setup: compiled {len(done)} 3-D loop(s) in {time.perf_counter() - t0:.0f} s",
              file=sys.stderr)
