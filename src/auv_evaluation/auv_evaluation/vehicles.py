"""The vehicles the closed loop runs, by ``plant.model``.

A vehicle is a module with the seven functions :func:`auv_evaluation.closed_loop.closed_loop`
binds (``vehicle_measure``, ``vehicle_water``, ``vehicle_vertical``, ``vehicle_step``,
``vehicle_log``, ``vehicle_finite``, ``vehicle_errors``) and a ``setup`` that builds its
parameters, initial state and random draws from a validated config; its :class:`Vehicle` adds
its log columns, metrics of its own and the bounds a run must meet.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any, Callable, Mapping, NamedTuple

import numpy as np

from auv_evaluation.metrics import PAPER_BOUNDS, REMUS_BOUNDS, spec_failures
from auv_sim_node.plant import initial_state, plant_params_from_config


class Vehicle(NamedTuple):
    module: ModuleType  # the vehicle functions
    setup: Callable[[Mapping[str, Any], int], tuple[Any, Any, np.ndarray]]  # (cfg, steps)
    columns: tuple[str, ...]  # the log columns its vehicle_log writes, after the loop's COLUMNS
    derive: Callable[[dict[str, np.ndarray], float], dict[str, np.ndarray]] | None
    # (trajectory, parameters, t_ss) -> metrics of its own (None: it has none)
    metrics: Callable[[Mapping[str, np.ndarray], Any, float], dict[str, float]] | None
    bounds: Mapping[str, float]  # what a run must meet (metrics.spec_failures)
    inclusive: bool  # bounds met at (True) or only below (False) the bound
    bounds_name: str  # what the bounds are, for reports


def _paper_setup(cfg: Mapping[str, Any], n: int) -> tuple[Any, Any, np.ndarray]:
    """The paper's vehicle (eqs. 1, 3, 31): no sensors, actuators or random draws."""
    return plant_params_from_config(cfg), initial_state(cfg), np.empty((0, 0))


def _table() -> dict[str, Callable[[], Vehicle]]:
    def paper() -> Vehicle:
        return Vehicle(importlib.import_module("auv_sim_node.plant"), _paper_setup, (), None,
                       None, PAPER_BOUNDS, False, "the paper's bounds")

    def remus100() -> Vehicle:
        from auv_evaluation import remus_loop

        return Vehicle(remus_loop, remus_loop.setup, remus_loop.COLUMNS, remus_loop.derive,
                       remus_loop.metrics, REMUS_BOUNDS, True, "the REMUS 100 targets")

    return {"paper": paper, "remus100": remus100}


def vehicle(name: str) -> Vehicle:
    """The vehicle ``name`` (a choice of ``plant.model``)."""
    table = _table()
    if name not in table:
        raise KeyError(f"plant.model {name!r}: expected one of {', '.join(map(repr, table))}")
    return table[name]()


def vehicle_names() -> tuple[str, ...]:
    return tuple(_table())


def meets(value: float, bound: float, inclusive: bool) -> bool:
    """Whether one metric meets its bound (at or below with ``inclusive``, else below)."""
    return value <= bound if inclusive else value < bound


def failures(metrics: Mapping[str, Any], name: str) -> list[str]:
    """The bounds of vehicle ``name`` that a run's metrics break (empty: all met)."""
    v = vehicle(name)
    return spec_failures(metrics, v.bounds, v.inclusive)
