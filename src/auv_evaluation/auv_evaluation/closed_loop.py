"""The in-process closed loop: plant, LOS guidance and one law, in the lockstep order.

The same cores the ROS nodes wrap, called in the order the DDS suite uses: state k ->
guidance -> controller -> plant step to k+1. :func:`closed_loop` is that loop, written
once: ``auv-offline`` runs it with a trajectory log, ``auv-campaign`` once per trial with
none (metrics are accumulated online). It runs compiled (auv_evaluation.compiled; the law's
step is bound in per law) unless ``AUV_ENGINE=python`` asks for the interpreted source.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Callable, Mapping, NamedTuple, Sequence

import numpy as np

from auv_common.config import paper_config
from auv_common.paths import PathParams, path_from_config
from auv_evaluation.compiled import bind, compiled, engine_mode, is_cached
from auv_evaluation.metrics import metrics_dict, metrics_start, metrics_update, metrics_values
from auv_evaluation.vehicles import vehicle
from auv_fsmc_controller.laws import LAW_NAMES, law_module
from auv_fsmc_controller.laws import law_applied as laws_applied
from auv_fsmc_controller.nominal import ControlOutput
from auv_los_guidance.guidance import (
    GuidanceOutput,
    GuidanceParams,
    guidance_params_from_config,
    guidance_start,
    guidance_step,
)

# The trajectory table's columns, in the order log_row writes them.
COLUMNS = ("t", "x", "z", "theta", "u", "w", "q", "s", "s_dot", "x_F", "z_F", "nu_F", "kappa",
           "x_e", "z_e", "nu_e", "nu_los", "U", "alpha", "alpha_dot", "u_d", "u_d_dot", "q_d",
           "q_d_dot", "tau_u", "tau_q", "kappa_u", "kappa_q", "sat_u", "sat_q")

RAN, COMPLETE, DIVERGED = 0, 1, 2  # how a run ended: its duration, its mission, a NaN
ENDINGS = {RAN: "ran", COMPLETE: "mission complete", DIVERGED: "diverged"}


def log_row(t: float, x: Sequence[float], g: GuidanceOutput, c: ControlOutput
            ) -> tuple[float, ...]:
    """One row of the trajectory table, in :data:`COLUMNS` order."""
    return (t, x[0], x[1], x[2], x[3], x[4], x[5], g.s, g.s_dot, g.x_F, g.z_F, g.nu_F,
            g.kappa, g.x_e, g.z_e, g.nu_e, g.nu_los, g.U, g.alpha, g.alpha_dot, g.u_d,
            g.u_d_dot, g.q_d, g.q_d_dot, c.tau_u, c.tau_q, c.kappa_u, c.kappa_q,
            1.0 if c.saturated_u else 0.0, 1.0 if c.saturated_q else 0.0)


def law_step(p: Any, st: Any, t: float, x: Sequence[float], ref: GuidanceOutput) -> Any:
    """The law's step (laws/<law>.py ``step``): :func:`engine` binds it per law."""
    raise NotImplementedError("closed_loop runs with a law bound in: use engine(law)")


def law_applied(p: Any, st: Any, tau_u: float, tau_q: float) -> Any:
    """The law's ``applied`` (laws.law_applied): :func:`engine` binds it per law."""
    raise NotImplementedError("closed_loop runs with a law bound in: use engine(law)")


def vehicle_measure(p: Any, v: Any, draws: Any, k: int) -> Any:
    """The vehicle's (x, z, theta, u, w, q) as measured at step k: bound per vehicle."""
    raise NotImplementedError("closed_loop runs with a vehicle bound in: use engine(law)")


def vehicle_water(p: Any, v: Any, draws: Any, k: int) -> Any:
    """The water track's (u_r, w_r) at step k: bound per vehicle."""
    raise NotImplementedError("closed_loop runs with a vehicle bound in: use engine(law)")


def vehicle_vertical(p: Any, v: Any) -> Any:
    """The vehicle's true (x, z, theta, u, w, q): bound per vehicle."""
    raise NotImplementedError("closed_loop runs with a vehicle bound in: use engine(law)")


def vehicle_step(p: Any, t: float, v: Any, y: Any, water: Any, tau_u: float, tau_q: float,
                 draws: Any, k: int) -> Any:
    """(the vehicle's next state, the (tau_u, tau_q) its actuators achieved) for the law's
    (tau_u, tau_q) at step k's measurement y and water track: bound per vehicle."""
    raise NotImplementedError("closed_loop runs with a vehicle bound in: use engine(law)")


def vehicle_log(p: Any, v: Any, log: np.ndarray, k: int, col: int) -> None:
    """Write the vehicle's own log columns (Vehicle.columns; none for the paper's) into row k
    from column col: bound per vehicle."""
    raise NotImplementedError("closed_loop runs with a vehicle bound in: use engine(law)")


def vehicle_finite(v: Any) -> bool:
    """Whether the vehicle state is finite: bound per vehicle."""
    raise NotImplementedError("closed_loop runs with a vehicle bound in: use engine(law)")


def vehicle_errors(p: Any, path: PathParams, g: GuidanceOutput, x: Any) -> tuple[float, float]:
    """The true (x_e, z_e) at guidance's virtual target: bound per vehicle."""
    raise NotImplementedError("closed_loop runs with a vehicle bound in: use engine(law)")


def closed_loop(plant: Any, path: PathParams, guide: GuidanceParams, law: Any,
                law_state: Any, s0: float, v0: Any, n: int, U_d: float, t_ss: float,
                log: np.ndarray, draws: np.ndarray) -> tuple[int, int, tuple[float, ...]]:
    """Run up to ``n`` steps from vehicle state v0; return (last row k, ending, metrics).

    Guidance and law see what the vehicle measures; the log's state and the metrics' depth
    and path errors are the true ones. ``draws``: the vehicle's random numbers, drawn before
    the run (row k: step k's). Rows 0..k are logged into ``log`` while it has rows (a (0,
    len(COLUMNS)) log keeps none). A mission ends at the first step whose virtual target
    reached its end; a state that is no longer finite ends the run at the last finite one.
    """
    g_state = guidance_start(s0)
    m = metrics_start(t_ss)
    v = v0
    for k in range(n):
        t = k * plant.dt
        y = vehicle_measure(plant, v, draws, k)
        x = vehicle_vertical(plant, v)
        water = vehicle_water(plant, v, draws, k)
        g_state, g = guidance_step(guide, path, g_state, t, y, water)
        law_state, c = law_step(law, law_state, t, y, g)
        x_e, z_e = vehicle_errors(plant, path, g, x)
        m = metrics_update(m, t, x[1], g.z_F, math.sqrt(x_e * x_e + z_e * z_e),
                           g.nu_e, g.U - U_d, c.tau_u, c.tau_q,
                           c.saturated_u or c.saturated_q)
        if k < log.shape[0]:
            row = log_row(t, x, g, c)
            for j in range(len(row)):
                log[k, j] = row[j]
            vehicle_log(plant, v, log, k, len(row))
        if k == n - 1:
            break
        if g.s >= path.s_end:
            return k, COMPLETE, metrics_values(m)
        v, tau_u, tau_q = vehicle_step(plant, t, v, y, water, c.tau_u, c.tau_q, draws, k)
        law_state = law_applied(law, law_state, tau_u, tau_q)
        if not vehicle_finite(v):
            return k, DIVERGED, metrics_values(m)
    return n - 1, RAN, metrics_values(m)


def engine(law: str, mode: str | None = None, vehicle_name: str = "paper"
           ) -> Callable[..., tuple[int, int, tuple]]:
    """:func:`closed_loop` with the law ``law`` and the vehicle bound in: compiled, or as
    Python (``mode`` 'compiled' / 'python'; default from ``AUV_ENGINE``)."""
    return _engine(law, mode or engine_mode(), vehicle_name)


VEHICLE_FUNCTIONS = ("vehicle_measure", "vehicle_water", "vehicle_vertical", "vehicle_step",
                     "vehicle_log", "vehicle_finite", "vehicle_errors")


def bindings(law: str, vehicle_name: str = "paper") -> dict[str, Any]:
    """What :func:`closed_loop` runs: the law's step and the vehicle's functions."""
    module = vehicle(vehicle_name).module
    return {"law_step": law_module(law).step, "law_applied": laws_applied(law),
            **{name: getattr(module, name) for name in VEHICLE_FUNCTIONS}}


@functools.cache
def _engine(law: str, mode: str, vehicle_name: str) -> Callable[..., tuple[int, int, tuple]]:
    bound = bindings(law, vehicle_name)
    if mode == "python":
        return bind(closed_loop, bound)
    return compiled(closed_loop, bound)


class Setup(NamedTuple):
    """Everything one run takes, built from a validated flat config."""

    law: str
    vehicle: str  # plant.model
    plant: Any  # the vehicle's parameters
    path: PathParams
    guide: GuidanceParams
    law_params: Any
    s0: float
    v0: Any  # the vehicle's initial state
    n: int  # steps: duration / dt + 1 rows
    U_d: float
    t_ss: float
    draws: np.ndarray  # the vehicle's random numbers, row k for step k


def setup(cfg: Mapping[str, object], law: str | None = None,
          duration: float | None = None) -> Setup:
    """The arguments of :func:`closed_loop` for a validated flat config (``law``,
    ``duration`` override controller.law and scenario.duration)."""
    name = law or str(cfg["controller.law"])
    dt = float(cfg["sim.dt"])
    T = float(cfg["scenario.duration"] if duration is None else duration)
    n = int(round(T / dt)) + 1
    model = str(cfg["plant.model"])
    plant, v0, draws = vehicle(model).setup(cfg, n)
    return Setup(name, model, plant, path_from_config(cfg).params(),
                 guidance_params_from_config(cfg, name),
                 law_module(name).params_from_config(cfg), float(cfg["guidance.s0"]),
                 v0, n, float(cfg["guidance.U_d"]), float(cfg["scenario.t_ss"]), draws)


def simulate(su: Setup, log: np.ndarray, mode: str | None = None
             ) -> tuple[int, int, tuple[float, ...]]:
    """Run a :class:`Setup` (see :func:`closed_loop`)."""
    run = engine(su.law, mode, su.vehicle)
    return run(su.plant, su.path, su.guide, su.law_params,
               law_module(su.law).start(su.law_params), su.s0, su.v0, su.n, su.U_d, su.t_ss,
               log, su.draws)


def run_closed_loop(cfg: Mapping[str, object], law: str | None = None,
                    duration: float | None = None, mode: str | None = None
                    ) -> dict[str, np.ndarray]:
    """Simulate the scenario of a validated flat config; return the trajectory columns.

    A mission (a path with an end) stops at the first step whose virtual target has
    reached the end, as sim_node does.
    """
    return _logged(setup(cfg, law, duration), mode)[0]


def _logged(su: Setup, mode: str | None) -> tuple[dict[str, np.ndarray], int, int, tuple]:
    """(trajectory columns, its vehicle's included, with what the vehicle derives; last row k,
    ending, metric values) of a :class:`Setup` run with a full log."""
    v = vehicle(su.vehicle)
    names = COLUMNS + v.columns
    log = np.empty((su.n, len(names)))
    k, ending, values = simulate(su, log, mode)
    traj = {name: log[:k + 1, i] for i, name in enumerate(names)}
    return (v.derive(traj, su.plant.dt) if v.derive is not None else traj), k, ending, values


def run_metrics(cfg: Mapping[str, object], law: str | None = None,
                duration: float | None = None, mode: str | None = None
                ) -> tuple[dict[str, Any], float, str]:
    """(metrics, time of the last row [s], ending) of one run, with no trajectory kept (a
    vehicle with metrics of its own, Vehicle.metrics, logs the run for them and adds them)."""
    su = setup(cfg, law, duration)
    v = vehicle(su.vehicle)
    if v.metrics is None:
        k, ending, values = simulate(su, np.empty((0, len(COLUMNS))), mode)
        return metrics_dict(values, su.law, su.t_ss), k * su.plant.dt, ENDINGS[ending]
    traj, k, ending, values = _logged(su, mode)  # metrics of its own: from its log
    m = metrics_dict(values, su.law, su.t_ss)
    m.update(v.metrics(traj, su.plant, su.t_ss))
    return m, k * su.plant.dt, ENDINGS[ending]


def _compile_one(cfg: Mapping[str, object], law: str) -> None:
    run_metrics(cfg, law, duration=1.0, mode="compiled")
    run_closed_loop(cfg, law, duration=1.0, mode="compiled")


def warm(configs: Sequence[Mapping[str, object]] = (), laws: Sequence[str] = LAW_NAMES,
         report: Callable[[str], None] | None = None, workers: int = 1) -> list[str]:
    """Compile the loop of each law, for the paper's scenario and for each validated flat
    config of ``configs`` (its ``plant.model``), that the disk cache does not hold yet (1 s:
    every argument type a run passes), in up to ``workers`` processes (each law's code has a
    cache folder of its own); the '<vehicle> <law>' pairs compiled."""
    todo = [(cfg, law) for cfg in (paper_config(), *configs) for law in laws
            if not is_cached(closed_loop, bindings(law, str(cfg["plant.model"])))]
    names = [f"{cfg['plant.model']} {law}" for cfg, law in todo]
    for name in names if report is not None else ():
        report(name)
    if workers > 1 and len(todo) > 1:
        import multiprocessing

        with multiprocessing.get_context("spawn").Pool(min(workers, len(todo))) as pool:
            pool.starmap(_compile_one, todo, chunksize=1)
    else:
        for cfg, law in todo:
            _compile_one(cfg, law)
    return names


if __name__ == "__main__":  # python -m auv_evaluation.closed_loop [PARAMS_FILE ...]: setup_venv.sh
    import os
    import sys
    import time

    from auv_common.config import load_params_file
    from auv_evaluation import closed_loop  # the importable module: its workers import it

    t0 = time.perf_counter()
    extra = [load_params_file(f) for f in sys.argv[1:]]
    done = closed_loop.warm(extra, report=lambda which: print(
        f"setup: compiling the closed loop for {which} (once per change of its sources)",
        file=sys.stderr), workers=os.cpu_count() or 1)
    if done:
        print(f"setup: compiled {len(done)} loop(s) in {time.perf_counter() - t0:.0f} s",
              file=sys.stderr)
