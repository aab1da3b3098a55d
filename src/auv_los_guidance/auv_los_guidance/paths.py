"""Parameterised depth paths P_P(s) in the x–z plane (z down).

Each path returns a :class:`PathPoint` holding position, tangent (elevation)
angle ``nu_F = atan2(-z'_F, x'_F)``, curvature ``kappa = d nu_F / d(arc length)``
and ``|r'| = sqrt(x'_F^2 + z'_F^2)``. With z down, kappa is the *negative* of
the expression printed under eq. (10); this sign makes ``nu_F_dot = kappa U_F``
hold as eq. (10) requires.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, NamedTuple, Protocol


class PathPoint(NamedTuple):
    x_F: float  # m
    z_F: float  # m, depth
    nu_F: float  # rad, tangent elevation angle
    kappa: float  # 1/m, d nu_F / d(arc length)
    r_norm: float  # |dP/ds|, m per unit of s


class Path(Protocol):
    def point(self, s: float) -> PathPoint: ...


def _point(x_F: float, z_F: float, dx: float, dz: float, ddx: float, ddz: float) -> PathPoint:
    """Tangent angle and signed curvature from first and second derivatives in s."""
    r2 = dx * dx + dz * dz
    r_norm = math.sqrt(r2)
    kappa = -(dx * ddz - ddx * dz) / (r2 * r_norm)
    return PathPoint(x_F, z_F, math.atan2(-dz, dx), kappa, r_norm)


@dataclass(frozen=True)
class TanhDepthPath:
    """Eq. (30): x_F = s, z_F = z0 [1 + a tanh((s - s_c) / width)]."""

    z0: float = 10.0  # m
    a: float = 0.25
    s_c: float = 75.0  # m
    width: float = 15.0  # m

    def point(self, s: float) -> PathPoint:
        z0, a, width = self.z0, self.a, self.width
        th = math.tanh((s - self.s_c) / width)
        sech2 = 1.0 - th * th
        dz = z0 * a * sech2 / width
        ddz = -2.0 * z0 * a * sech2 * th / (width * width)
        return _point(s, z0 * (1.0 + a * th), 1.0, dz, 0.0, ddz)


@dataclass(frozen=True)
class LinePath:
    """Straight line from (x0, z0) at elevation angle gamma (positive rising): |r'| = 1."""

    x0: float = 0.0  # m
    z0: float = 10.0  # m
    gamma: float = 0.0  # rad

    def point(self, s: float) -> PathPoint:
        cg, sg = math.cos(self.gamma), math.sin(self.gamma)
        return _point(self.x0 + s * cg, self.z0 - s * sg, cg, -sg, 0.0, 0.0)


@dataclass(frozen=True)
class SineDepthPath:
    """x_F = s, z_F = z0 + A sin(2 pi s / wavelength + phase)."""

    z0: float = 10.0  # m
    amplitude: float = 2.0  # m
    wavelength: float = 60.0  # m
    phase: float = 0.0  # rad

    def point(self, s: float) -> PathPoint:
        k = 2.0 * math.pi / self.wavelength
        arg = k * s + self.phase
        dz = self.amplitude * k * math.cos(arg)
        ddz = -self.amplitude * k * k * math.sin(arg)
        return _point(s, self.z0 + self.amplitude * math.sin(arg), 1.0, dz, 0.0, ddz)


def nearest_s(path: Path, x: float, z: float, s_lo: float, s_hi: float,
              step: float = 0.25) -> float:
    """The path parameter in [s_lo, s_hi] whose point is nearest to (x, z).

    A grid search refined by golden-section search; used to resume the virtual
    target after a guidance restart.
    """
    def d2(s: float) -> float:
        p = path.point(s)
        return (p.x_F - x) ** 2 + (p.z_F - z) ** 2

    n = max(2, int((s_hi - s_lo) / step) + 1)
    grid = [s_lo + (s_hi - s_lo) * i / (n - 1) for i in range(n)]
    best = min(range(n), key=lambda i: d2(grid[i]))
    a, b = grid[max(best - 1, 0)], grid[min(best + 1, n - 1)]
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(40):
        c, d = b - ratio * (b - a), a + ratio * (b - a)
        if d2(c) < d2(d):
            b = d
        else:
            a = c
    return 0.5 * (a + b)


PATH_TYPES = {"tanh": TanhDepthPath, "line": LinePath, "sine": SineDepthPath}


def make_path(path_type: str, params: Mapping[str, float]) -> Path:
    """Build a path of ``path_type`` ('tanh', 'line', 'sine') from its parameters."""
    try:
        cls = PATH_TYPES[path_type]
    except KeyError:
        raise ValueError(f"path.type: unknown path type {path_type!r}; "
                         f"allowed: {sorted(PATH_TYPES)}") from None
    return cls(**{k: float(v) for k, v in params.items()})


def path_from_config(cfg: Mapping[str, object]) -> Path:
    """The path selected by ``path.type`` in a validated flat config."""
    path_type = str(cfg["path.type"])
    prefix = f"path.{path_type}."
    return make_path(path_type, {k[len(prefix):]: v for k, v in cfg.items()
                                 if k.startswith(prefix)})
