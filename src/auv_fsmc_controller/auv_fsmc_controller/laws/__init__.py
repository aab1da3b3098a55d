"""The dynamics laws, one module each, chosen by name (``controller.law``).

A law module defines ``Params`` and ``State`` (NamedTuples of floats), ``params_from_config(
cfg)``, ``start(p) -> State`` and ``step(p, state, t, x, ref) -> (State, ControlOutput)``:
eq. (24) through :mod:`auv_fsmc_controller.nominal` with its own robustifying term. The
node, ``auv-offline`` and ``auv-campaign`` all run it from here. A new law is a module in
this package and its name in the ``controller.law`` choices of auv_common.config (its
parameters beside it there); docs/extending.md walks through one.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from auv_common.config import SCHEMA

LAW_NAMES: tuple[str, ...] = SCHEMA["controller.law"].choices


def law_module(name: str) -> ModuleType:
    """The module of the law ``name``; ValueError naming controller.law for another name."""
    if name not in LAW_NAMES:
        raise ValueError(f"controller.law: unknown law {name!r}; allowed: {list(LAW_NAMES)}")
    return importlib.import_module(f"{__name__}.{name}")
