"""Vehicle coefficient sets shared by the plant (true values) and the controller (nominal)."""

from __future__ import annotations

from typing import Mapping, NamedTuple


class Coefficients(NamedTuple):
    """Hydrodynamic coefficients of eq. (3) (true plant) or eq. (5) (nominal)."""

    m11: float  # kg
    m22: float  # kg
    m33: float  # kg m^2
    d11: float  # kg/s
    d22: float  # kg/s
    d33: float  # kg m^2/s
    du2: float  # kg/m
    du3: float  # kg s/m^2
    dw2: float  # kg/m
    dw3: float  # kg s/m^2
    dq2: float  # kg m^2
    dq3: float  # kg m^2 s
    B: float  # N, buoyancy
    l_cb: float  # m, metacentric height

    @classmethod
    def from_mapping(cls, values: Mapping[str, float]) -> Coefficients:
        """Build from a mapping holding every field name (as floats)."""
        return cls(*(float(values[name]) for name in cls._fields))
