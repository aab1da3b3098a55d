"""Coefficient files: a flat YAML mapping of name -> number, checked against the packaged set.

The packaged ``remus100.yaml`` is the schema: it names every coefficient of
:mod:`auv_vehicles.remus100` once, each with its source. Another file must give the same names,
each a finite number.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import yaml

from auv_common.config import REMUS_SCALED

TIED = {"N_vdot": "Y_rdot", "M_wdot": "Z_qdot"}  # scaled with the coefficient they equal

DEFAULT_COEFFICIENTS = Path(__file__).with_name("remus100.yaml")


def _read(path: Path) -> dict[str, object]:
    with path.open(encoding="utf-8") as f:
        data = yaml.safe_load(f)
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a mapping of coefficient names to numbers")
    return data


def load_coefficients(path: str | Path | None = None) -> dict[str, float]:
    """The coefficients of ``path`` (default: the packaged REMUS 100 file) as floats.

    Raises ValueError naming the file and the key for a missing, non-numeric or non-finite
    value, and naming every key the packaged file does not have.
    """
    path = DEFAULT_COEFFICIENTS if path is None else Path(path)
    data = _read(path)
    names = data.keys() if path == DEFAULT_COEFFICIENTS else _read(DEFAULT_COEFFICIENTS).keys()
    unknown = sorted(str(k) for k in data.keys() - names)
    if unknown:
        raise ValueError(f"{path}: unknown coefficient(s) {', '.join(unknown)}")
    out: dict[str, float] = {}
    for key in names:
        if key not in data:
            raise ValueError(f"{path}: coefficient {key!r} is missing")
        value = data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{path}: coefficient {key!r} is not a number: {value!r}")
        if not math.isfinite(value):
            raise ValueError(f"{path}: coefficient {key!r} is not finite: {value!r}")
        out[str(key)] = float(value)
    return out


def coefficients_from_config(cfg: Mapping[str, Any]) -> dict[str, float]:
    """The coefficient file a validated flat config names in ``remus.coefficients`` ('': the
    packaged one)."""
    return load_coefficients(str(cfg["remus.coefficients"]) or None)


def scaled_coefficients(coeffs: Mapping[str, float], scale: Mapping[str, float]
                        ) -> dict[str, float]:
    """``coeffs`` with each name of ``scale`` (of REMUS_SCALED) times its factor, and each
    TIED coefficient times its partner's."""
    unknown = sorted(set(scale) - set(REMUS_SCALED))
    if unknown:
        raise ValueError(f"coefficient(s) {', '.join(unknown)} cannot be scaled")
    out = dict(coeffs)
    for name, factor in scale.items():
        out[name] = coeffs[name] * factor
    for name, partner in TIED.items():
        out[name] = coeffs[name] * scale.get(partner, 1.0)
    return out


def true_coefficients_from_config(cfg: Mapping[str, Any]) -> dict[str, float]:
    """The true plant's coefficients: the file's, scaled by ``plant.scale.*``."""
    return scaled_coefficients(coefficients_from_config(cfg),
                               {name: float(cfg[f"plant.scale.{name}"]) for name in REMUS_SCALED})
