"""The dynamics laws, one module each, chosen by name (``controller.law``).

A law module defines ``Params`` and ``State`` (NamedTuples of floats), ``params_from_config(
cfg)``, ``start(p) -> State`` and ``step(p, state, t, x, ref) -> (State, ControlOutput)``:
eq. (24) through :mod:`auv_fsmc_controller.nominal` with its own robustifying term; a law
whose state uses the applied wrench also defines ``applied(p, state, tau_u, tau_q) -> State``
(the wrench the actuators achieved for its last output; :func:`law_applied`). The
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


def unchanged(p: object, st: object, tau_u: float, tau_q: float) -> object:
    """``applied`` of a law whose state does not use the applied wrench."""
    return st


def law_applied(name: str):  # noqa: ANN201 (a law's function)
    """The law's ``applied`` (:func:`unchanged` where it has none)."""
    return getattr(law_module(name), "applied", unchanged)
