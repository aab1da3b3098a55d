"""In-process costs: the closed-loop step (RK4 plant + LOS guidance + FSMC + log row, the
compiled loop of auv-offline), the nodes' per-message parts (Python), and the wall time /
peak RSS of 10 s, 100 s and 1000 s in-process runs.

Times are CPU time of this process (``time.process_time``) unless marked wall: on a 2-core
machine shared with other work, CPU time is the less noisy measure of what a step costs.
Every figure is the median of repeated runs; the spread is reported as the noise.
"""

from __future__ import annotations

import json
import math
import time
import timeit
from pathlib import Path

from bench.common import median, run_python

# ------------------------------------------------------------------ closed loop


def _cfg(duration: float | None = None):
    from auv_common.config import default_config_path, load_params_file

    overrides = {} if duration is None else {"scenario.duration": float(duration)}
    return load_params_file(default_config_path(), overrides)


def closed_loop_step(law: str, duration: float, repeats: int) -> dict[str, list[float]]:
    """µs per closed-loop step (CPU and wall) of run_closed_loop, one value per repeat."""
    from auv_evaluation.closed_loop import run_closed_loop

    cfg = _cfg(duration)
    n = int(round(duration / float(cfg["sim.dt"]))) + 1
    run_closed_loop(cfg, law, duration=min(duration, 1.0))  # warm caches and imports
    cpu, wall = [], []
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        traj = run_closed_loop(cfg, law)
        c1, w1 = time.process_time(), time.perf_counter()
        if len(traj["t"]) != n:
            raise RuntimeError(f"{law}: run ended early at {len(traj['t'])} of {n} steps")
        cpu.append((c1 - c0) / n * 1e6)
        wall.append((w1 - w0) / n * 1e6)
    return {"cpu_us": cpu, "wall_us": wall, "steps": n}


def _timeit_us(stmt, number: int, repeats: int) -> list[float]:
    t = timeit.Timer(stmt, timer=time.process_time)
    return [v / number * 1e6 for v in t.repeat(repeat=repeats, number=number)]


def parts(number: int, repeats: int) -> dict[str, list[float]]:
    """µs per call of what each node runs per message, as Python (the nodes do not compile),
    at a state from the middle of the paper run."""
    from auv_common.paths import path_from_config
    from auv_evaluation.closed_loop import run_closed_loop
    from auv_fsmc_controller.controller import controller_from_config
    from auv_los_guidance.guidance import guidance_from_config
    from auv_sim_node.plant import derivative, disturbance, plant_params_from_config, plant_step

    cfg = _cfg()
    traj = run_closed_loop(cfg, "fsmc", duration=20.0)
    k = len(traj["t"]) // 2
    y = tuple(float(traj[c][k]) for c in ("x", "z", "theta", "u", "w", "q"))
    tau_u, tau_q = float(traj["tau_u"][k]), float(traj["tau_q"][k])
    p = plant_params_from_config(cfg)
    tau_E = disturbance(p, 10.0)
    theta, u, w, q = y[2:]
    guidance = guidance_from_config(cfg)
    controller = controller_from_config(cfg, "fsmc")
    counter = iter(range(10**9))
    path = path_from_config(cfg)

    def guide():
        guidance.update(next(counter) * 0.01, y)

    g = guidance.update(0.0, y)
    counter_c = iter(range(10**9))

    def control():
        controller.update(next(counter_c) * 0.01, y, g)

    out = {
        "rhs_us": _timeit_us(lambda: derivative(p.c, theta, u, w, q, tau_u, tau_q, tau_E),
                             number, repeats),
        "plant_step_us": _timeit_us(lambda: plant_step(p, 10.0, y, tau_u, tau_q), number,
                                    repeats),
        "path_point_us": _timeit_us(lambda: path.point(75.0), number, repeats),
        "guidance_us": _timeit_us(guide, number, repeats),
        "controller_fsmc_us": _timeit_us(control, number, repeats),
    }
    # the call overhead of the lambda / closure wrappers, to subtract
    noop = _timeit_us(lambda: None, number, repeats)
    out["call_overhead_us"] = noop
    return out


# ------------------------------------------------------------------ baseline peer


def _peer_setup():
    from auv_common.vehicle import Coefficients

    cfg = _cfg()
    c = Coefficients.from_mapping({k.split(".", 1)[1]: v for k, v in cfg.items()
                                   if k.startswith("plant.")})
    return c, float(cfg["sim.dt"])


def euler_peer_step(steps: int, repeats: int, style: str = "numpy") -> list[float]:
    """CPU µs per step of a forward-Euler vertical-plane peer, the in-run baseline.

    Same plant coefficients (eq. 1, no disturbance), a PD pitch law towards a LOS pitch
    command on a straight depth line, a log row per step. ``style="numpy"`` is written the
    way simple peers usually are (state vector, M⁻¹ matrix product, numpy per step, like
    Fossen's simulator): this is the ~12 µs/step peer the issue names. ``style="float"`` is
    the same loop in plain floats: the floor of one Python step with no RK4 and no guidance.
    """
    import numpy as np

    c, dt = _peer_setup()
    cpu = []
    if style == "numpy":
        m_inv = np.linalg.inv(np.diag([c.m11, c.m22, c.m33]))
        d = np.diag([c.d11, c.d22, c.d33])
        log = np.zeros((steps, 9))
        for _ in range(repeats):
            eta, nu = np.array([2.0, 11.0, 0.0]), np.array([1.5, 0.0, 0.0])
            c0 = time.process_time()
            for k in range(steps):
                th = eta[2]
                th_d = -np.arctan2(8.0 - eta[1], 10.0)
                tau = np.array([200.0 * (2.0 - nu[0]), 0.0,
                                -4000.0 * (th - th_d) - 8000.0 * nu[2]])
                u, w, q = nu
                cor = np.array([c.m33 * w * q, -c.m11 * u * q, (c.m11 - c.m22) * u * w])
                g = np.array([0.0, 0.0, c.B * c.l_cb * np.sin(th)])
                nu_dot = m_inv @ (tau + cor - d @ nu - g)
                j = np.array([[np.cos(th), np.sin(th), 0.0],
                              [-np.sin(th), np.cos(th), 0.0], [0.0, 0.0, 1.0]])
                eta = eta + dt * (j @ nu)
                nu = nu + dt * nu_dot
                log[k] = (k * dt, *eta, *nu, tau[0], tau[2])
            cpu.append((time.process_time() - c0) / steps * 1e6)
        return cpu
    log_rows = [[0.0] * 9 for _ in range(steps)]
    for _ in range(repeats):
        x, z, th, u, w, q = 2.0, 11.0, 0.0, 1.5, 0.0, 0.0
        c0 = time.process_time()
        for k in range(steps):
            th_d = -math.atan2(8.0 - z, 10.0)
            tau_q = -4000.0 * (th - th_d) - 8000.0 * q
            tau_u = 200.0 * (2.0 - u)
            ct, st = math.cos(th), math.sin(th)
            du = (tau_u + c.m33 * w * q - c.d11 * u) / c.m11
            dw = (-c.m11 * u * q - c.d22 * w) / c.m22
            dq = (tau_q + (c.m11 - c.m22) * u * w - c.d33 * q - c.B * c.l_cb * st) / c.m33
            x += dt * (u * ct + w * st)
            z += dt * (-u * st + w * ct)
            th += dt * q
            u += dt * du
            w += dt * dw
            q += dt * dq
            row = log_rows[k]
            row[0], row[1], row[2], row[3], row[4] = k * dt, x, z, th, u
            row[5], row[6], row[7], row[8] = w, q, tau_u, tau_q
        cpu.append((time.process_time() - c0) / steps * 1e6)
    return cpu


def profile_top(law: str = "fsmc", duration: float = 20.0, top: int = 8) -> list[str]:
    """cProfile of the closed loop run as Python (what the nodes run, message by message):
    the functions with the largest own time."""
    import cProfile
    import pstats

    from auv_evaluation.closed_loop import run_closed_loop

    cfg = _cfg(duration)
    prof = cProfile.Profile()
    prof.runcall(run_closed_loop, cfg, law, None, "python")
    stats = pstats.Stats(prof)
    total = stats.total_tt
    rows = sorted(stats.stats.items(), key=lambda kv: kv[1][2], reverse=True)[:top]
    out = []
    for (file, line, func), (_, ncalls, tottime, _cum, _) in rows:
        where = f"{Path(file).parent.name}/{Path(file).name}:{line}" if line else file
        out.append(f"{func} ({where}): {100 * tottime / total:.0f} % own time, {ncalls} calls")
    return out


# ------------------------------------------------------------------ scaling (in-process)

_SCALING_CHILD = r"""
import json, resource, sys, time
from auv_common.config import default_config_path, load_params_file
from auv_evaluation.closed_loop import run_closed_loop
duration, repeats = float(sys.argv[1]), int(sys.argv[2])
cfg = load_params_file(default_config_path(), {"scenario.duration": duration})
run_closed_loop(cfg, "fsmc", duration=0.5)
base_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
wall, cpu = [], []
for _ in range(repeats):
    w0, c0 = time.perf_counter(), time.process_time()
    traj = run_closed_loop(cfg, "fsmc")
    wall.append(time.perf_counter() - w0)
    cpu.append(time.process_time() - c0)
    n = len(traj["t"])
    del traj
print(json.dumps({"wall_s": wall, "cpu_s": cpu, "steps": n, "base_kb": base_kb,
                  "maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}))
"""


def inprocess_scaling(durations: tuple[float, ...], repeats: dict[float, int]) -> dict:
    """Per duration, in a fresh python each: wall/CPU per run, peak RSS, RSS before the loop."""
    out = {}
    for d in durations:
        data, _ = run_python(_SCALING_CHILD, d, repeats[d])
        out[d] = data
    return out


def log_bytes(duration: float) -> int:
    """Size of the preallocated in-process log for a run of ``duration`` s."""
    from auv_evaluation.closed_loop import COLUMNS

    n = int(round(duration / 0.01)) + 1
    return n * len(COLUMNS) * 8


if __name__ == "__main__":  # pragma: no cover - manual check
    print(json.dumps({k: median(v) for k, v in parts(20000, 5).items()}, indent=1))
    print(json.dumps({k: median(v) if isinstance(v, list) else v
                      for k, v in closed_loop_step("fsmc", 100.0, 5).items()}, indent=1))
