"""Parameterised depth paths P_P(s) in the x–z plane (z down), used by the sim and the guidance.

Each path gives a :class:`PathPoint`: position, tangent (elevation) angle
``nu_F = atan2(-z'_F, x'_F)`` with its cosine and sine, curvature
``kappa = d nu_F / d(arc length)`` and ``|r'| = sqrt(x'_F^2 + z'_F^2)``. With z down, kappa
is the *negative* of the expression printed under eq. (10); this sign makes
``nu_F_dot = kappa U_F`` hold as eq. (10) requires (docs/paper_notes.md).

One point function per path kind (:func:`tanh_point`, :func:`line_point`, :func:`sine_point`,
:func:`waypoint_point`), plain floats: the path classes call them, and so does
:func:`path_point` on a :class:`PathParams`, the form the compiled closed loop takes.
A new path kind is a point function, a branch in :func:`path_point`, a class, an entry in
:data:`PATH_TYPES` and its ``path.<type>.*`` parameters in auv_common.config.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, NamedTuple, Protocol, Sequence

import numpy as np

from auv_common.config import ConfigError, section
from auv_common.numerics import sinc, wrap_angle


class PathPoint(NamedTuple):
    x_F: float  # m
    z_F: float  # m, depth
    nu_F: float  # rad, tangent elevation angle
    kappa: float  # 1/m, d nu_F / d(arc length)
    r_norm: float  # |dP/ds|, m per unit of s
    c_F: float  # cos nu_F
    s_F: float  # sin nu_F


class Path(Protocol):
    def point(self, s: float) -> PathPoint: ...


def frenet_errors(p: PathPoint, x: float, z: float) -> tuple[float, float]:
    """Eq. (9): (x_e, z_e) of the point (x, z) in the Serret–Frenet frame at the path point p
    (x_e along the tangent, z_e along the normal, down when the path is level)."""
    dx, dz = x - p.x_F, z - p.z_F
    return dx * p.c_F - dz * p.s_F, dx * p.s_F + dz * p.c_F


def _point(x_F: float, z_F: float, dx: float, dz: float, ddx: float, ddz: float) -> PathPoint:
    """Tangent angle, its cosine and sine, and signed curvature from derivatives in s."""
    r2 = dx * dx + dz * dz
    r_norm = math.sqrt(r2)
    inv_r = 1.0 / r_norm
    kappa = -(dx * ddz - ddx * dz) * inv_r / r2
    nu_F = math.atan(-dz / dx) if dx > 0.0 else math.atan2(-dz, dx)  # atan2(-dz, dx)
    return PathPoint(x_F, z_F, nu_F, kappa, r_norm, dx * inv_r, -dz * inv_r)


def tanh_point(z0: float, a: float, s_c: float, width: float, s: float) -> PathPoint:
    """Eq. (30): x_F = s, z_F = z0 [1 + a tanh((s - s_c) / width)]."""
    inv_w = 1.0 / width
    # tanh via exp (one call; absolute error ~1e-16), its argument capped where it is 1.0
    th = 1.0 - 2.0 / (math.exp(min(2.0 * (s - s_c) * inv_w, 700.0)) + 1.0)
    sech2 = 1.0 - th * th
    dz = z0 * a * sech2 * inv_w
    ddz = -2.0 * dz * th * inv_w
    return _point(s, z0 * (1.0 + a * th), 1.0, dz, 0.0, ddz)


def line_point(x0: float, z0: float, gamma: float, s: float) -> PathPoint:
    """Straight line from (x0, z0) at elevation angle gamma (positive rising): |r'| = 1."""
    cg, sg = math.cos(gamma), math.sin(gamma)
    return _point(x0 + s * cg, z0 - s * sg, cg, -sg, 0.0, 0.0)


def sine_point(z0: float, amplitude: float, wavelength: float, phase: float,
               s: float) -> PathPoint:
    """x_F = s, z_F = z0 + A sin(2 pi s / wavelength + phase)."""
    k = 2.0 * math.pi / wavelength
    arg = k * s + phase
    dz = amplitude * k * math.cos(arg)
    ddz = -amplitude * k * k * math.sin(arg)
    return _point(s, z0 + amplitude * math.sin(arg), 1.0, dz, 0.0, ddz)


class Segment(NamedTuple):
    """A straight leg (kappa = 0) or circular arc of a waypoint path, |r'| = 1."""

    s0: float  # arc length at its start [m]
    x0: float  # m
    z0: float  # m
    nu0: float  # rad, tangent angle at its start
    kappa: float  # 1/m, 0 on legs, +-1/R on arcs


def segment_point(s0: float, x0: float, z0: float, nu0: float, kappa: float,
                  s: float) -> PathPoint:
    """Point at arc length s of a constant-curvature segment (extends it beyond its ends).

    nu(s) = nu0 + kappa sigma with sigma = s - s0; integrating (cos nu, -sin nu) gives
    x = x0 + sigma cos(nu0 + kappa sigma / 2) sinc(kappa sigma / 2), z likewise with -sin:
    exact on arcs, and the line itself at kappa = 0.
    """
    sigma = s - s0
    half = 0.5 * kappa * sigma
    mid, f = nu0 + half, sigma * sinc(half)
    nu = nu0 + 2.0 * half
    return PathPoint(x0 + f * math.cos(mid), z0 - f * math.sin(mid), nu, kappa, 1.0,
                     math.cos(nu), math.sin(nu))


def segment_index(table: np.ndarray, s: float) -> int:
    """The segment of a waypoint table holding s: the last start <= s, clamped to the
    first and last segment (the table's last row only marks the end)."""
    lo, hi = 0, table.shape[0] - 2
    while lo < hi:  # binary search for the last row with table[row, 0] <= s
        mid = (lo + hi + 1) // 2
        if table[mid, 0] <= s:
            lo = mid
        else:
            hi = mid - 1
    return lo


def waypoint_point(table: np.ndarray, s: float) -> PathPoint:
    """Point at s of a waypoint path given as its segment table (rows s0, x0, z0, nu0, kappa)."""
    i = segment_index(table, s)
    return segment_point(float(table[i, 0]), float(table[i, 1]), float(table[i, 2]),
                         float(table[i, 3]), float(table[i, 4]), s)


def waypoint_segments(xs: Sequence[float], zs: Sequence[float], radius: float
                      ) -> tuple[Segment, ...]:
    """Legs between the waypoints joined by arcs of ``radius`` tangent to both legs.

    The arc at interior waypoint i turns by phi_i (the change of leg angle) and starts
    T_i = R tan(|phi_i| / 2) before the waypoint; s is the arc length from waypoint 0.
    Raises ConfigError naming the parameter and the waypoint when the list cannot be
    joined so: fewer than 2 points, unequal lengths, coinciding neighbours, an arc that
    does not fit its shorter leg (turn too sharp for the radius), or two arcs that
    overlap on one leg (leg shorter than its arcs). The last segment only marks the end
    (its s0 is the path's length).
    """
    px, pz, pr = "path.waypoints.x", "path.waypoints.z", "path.waypoints.radius"
    n = len(xs)
    if n != len(zs):
        raise ConfigError(f"parameters '{px}' and '{pz}' have unequal lengths {n} and "
                          f"{len(zs)}: one (x, z) per waypoint")
    if n < 2:
        raise ConfigError(f"parameter '{px}' has {n} waypoint(s): a path needs at least 2")
    if not radius > 0.0:
        raise ConfigError(f"parameter '{pr}' = {radius!r}: must be > 0")
    legs, nus = [], []
    for i in range(n - 1):
        dx, dz = xs[i + 1] - xs[i], zs[i + 1] - zs[i]
        length = math.hypot(dx, dz)
        if not length > 0.0:
            raise ConfigError(f"parameters '{px}', '{pz}': waypoints {i} and {i + 1} are equal "
                              f"({xs[i]:g}, {zs[i]:g}) m")
        legs.append(length)
        nus.append(math.atan2(-dz, dx))
    phis = [0.0] + [wrap_angle(nus[i] - nus[i - 1]) for i in range(1, n - 1)] + [0.0]
    tans = [radius * math.tan(0.5 * abs(p)) if abs(p) < math.pi else math.inf for p in phis]
    for i in range(1, n - 1):
        shorter = min(legs[i - 1], legs[i])
        if tans[i] > shorter:
            raise ConfigError(
                f"parameter '{pr}' = {radius:g}: the turn of {math.degrees(abs(phis[i])):.1f} "
                f"deg at waypoint {i} is too sharp for it (its arc starts {tans[i]:.3g} m "
                f"before the waypoint, the shorter adjacent leg is {shorter:.3g} m)")
    for i in range(n - 1):
        if tans[i] + tans[i + 1] > legs[i] * (1.0 + 1e-12):
            raise ConfigError(
                f"parameter '{pr}' = {radius:g}: the leg from waypoint {i} to {i + 1} is "
                f"{legs[i]:.3g} m, shorter than its arcs ({tans[i]:.3g} m + "
                f"{tans[i + 1]:.3g} m)")
    segs: list[Segment] = []
    s = 0.0
    for i in range(n - 1):
        c, sn = math.cos(nus[i]), -math.sin(nus[i])  # unit leg direction (dx, dz)
        if i > 0:  # the arc at waypoint i, from the end of leg i-1
            x0, z0 = xs[i] - tans[i] * math.cos(nus[i - 1]), zs[i] + tans[i] * math.sin(nus[i - 1])
            segs.append(Segment(s, x0, z0, nus[i - 1], math.copysign(1.0 / radius, phis[i])))
            s += radius * abs(phis[i])
        segs.append(Segment(s, xs[i] + tans[i] * c, zs[i] + tans[i] * sn, nus[i], 0.0))
        s += legs[i] - tans[i] - tans[i + 1]
    return tuple(segs) + (Segment(s, xs[-1], zs[-1], nus[-1], 0.0),)


# ------------------------------------------------------------------ the compiled form

TANH, LINE, SINE, WAYPOINTS = 0, 1, 2, 3  # PathParams.kind
_NO_TABLE = np.zeros((2, 5))
_NO_TABLE.flags.writeable = False  # as a waypoint table is: every path, one compiled loop


class PathParams(NamedTuple):
    """Any path as the closed loop takes it: its kind, up to four numbers, a segment table."""

    kind: int  # TANH, LINE, SINE or WAYPOINTS
    a: float  # the kind's parameters in its point function's order (unused: 0)
    b: float
    c: float
    d: float
    table: np.ndarray  # waypoints: (segments + 1, 5) rows s0, x0, z0, nu0, kappa
    s_end: float  # s at which a mission is complete (inf: the path has no end)


def path_point(p: PathParams, s: float) -> PathPoint:
    """The point at s of the path ``p`` (the kind's own point function)."""
    if p.kind == TANH:
        return tanh_point(p.a, p.b, p.c, p.d, s)
    if p.kind == LINE:
        return line_point(p.a, p.b, p.c, s)
    if p.kind == SINE:
        return sine_point(p.a, p.b, p.c, p.d, s)
    return waypoint_point(p.table, s)


# ------------------------------------------------------------------ the path classes


@dataclass(frozen=True)
class TanhDepthPath:
    """Eq. (30): x_F = s, z_F = z0 [1 + a tanh((s - s_c) / width)]."""

    z0: float = 10.0  # m
    a: float = 0.25
    s_c: float = 75.0  # m
    width: float = 15.0  # m

    def point(self, s: float) -> PathPoint:
        return tanh_point(self.z0, self.a, self.s_c, self.width, s)

    def params(self) -> PathParams:
        return PathParams(TANH, float(self.z0), float(self.a), float(self.s_c),
                          float(self.width), _NO_TABLE, math.inf)


@dataclass(frozen=True)
class LinePath:
    """Straight line from (x0, z0) at elevation angle gamma (positive rising): |r'| = 1."""

    x0: float = 0.0  # m
    z0: float = 10.0  # m
    gamma: float = 0.0  # rad

    def point(self, s: float) -> PathPoint:
        return line_point(self.x0, self.z0, self.gamma, s)

    def params(self) -> PathParams:
        return PathParams(LINE, float(self.x0), float(self.z0), float(self.gamma), 0.0,
                          _NO_TABLE, math.inf)


@dataclass(frozen=True)
class SineDepthPath:
    """x_F = s, z_F = z0 + A sin(2 pi s / wavelength + phase)."""

    z0: float = 10.0  # m
    amplitude: float = 2.0  # m
    wavelength: float = 60.0  # m
    phase: float = 0.0  # rad

    def point(self, s: float) -> PathPoint:
        return sine_point(self.z0, self.amplitude, self.wavelength, self.phase, s)

    def params(self) -> PathParams:
        return PathParams(SINE, float(self.z0), float(self.amplitude), float(self.wavelength),
                          float(self.phase), _NO_TABLE, math.inf)


@dataclass(frozen=True)
class WaypointPath:
    """Waypoints (x, z) joined by straight legs and arcs of ``radius``: s = arc length.

    nu_F is continuous, kappa is 0 on legs and +-1/radius on arcs, |r'| = 1. The mission
    ends at the last waypoint, s = :attr:`length`; beyond the ends the first and last
    legs are extended (defined, but a run stops at the end: :func:`path_end`).
    """

    x: tuple[float, ...]  # m
    z: tuple[float, ...]  # m, depth
    radius: float  # m, arc radius at every interior waypoint
    segments: tuple[Segment, ...] = field(init=False, repr=False, compare=False)
    table: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", tuple(float(v) for v in self.x))
        object.__setattr__(self, "z", tuple(float(v) for v in self.z))
        segs = waypoint_segments(self.x, self.z, float(self.radius))
        object.__setattr__(self, "segments", segs)
        object.__setattr__(self, "table", segment_table(segs))

    @property
    def length(self) -> float:
        """Arc length from the first to the last waypoint [m]."""
        return self.segments[-1].s0

    def point(self, s: float) -> PathPoint:
        return waypoint_point(self.table, s)

    def params(self) -> PathParams:
        return PathParams(WAYPOINTS, 0.0, 0.0, 0.0, 0.0, self.table, self.length)


def segment_table(segments: Sequence[tuple[float, ...]]) -> np.ndarray:
    """The segments of a waypoint path as a read-only float table, a row each."""
    table = np.array(segments, dtype=float)
    table.flags.writeable = False
    return table


def path_end(path: Path) -> float:
    """The s at which a mission on ``path`` is complete (inf: the path has no end)."""
    return float(getattr(path, "length", math.inf))


def last_waypoint(path: Path) -> int:
    """The index of the last waypoint of ``path`` (-1: not a waypoint path)."""
    return len(getattr(path, "x", ())) - 1


def nearest_s(path: Path, x: float, z: float, s_lo: float, s_hi: float,
              step: float = 0.25) -> float:
    """The path parameter in [s_lo, s_hi] whose point is nearest to (x, z).

    A grid search refined by golden-section search; used to resume the virtual
    target after a guidance restart and to start :func:`track_nearest_s`. A path
    with an end (waypoints) is searched up to its end only.
    """
    s_hi = min(s_hi, path_end(path))
    s_lo = min(s_lo, s_hi)

    def d2(s: float) -> float:
        p = path.point(s)
        return (p.x_F - x) ** 2 + (p.z_F - z) ** 2

    return grid_minimum(d2, s_lo, s_hi, step)


def grid_minimum(f: Callable[[float], float], s_lo: float, s_hi: float, step: float) -> float:
    """The s in [s_lo, s_hi] minimising ``f``: the best point of a grid of about ``step``,
    refined by golden-section search between its neighbours."""
    n = max(2, int((s_hi - s_lo) / step) + 1)
    grid = [s_lo + (s_hi - s_lo) * i / (n - 1) for i in range(n)]
    best = min(range(n), key=lambda i: f(grid[i]))
    a, b = grid[max(best - 1, 0)], grid[min(best + 1, n - 1)]
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(40):
        c, d = b - ratio * (b - a), a + ratio * (b - a)
        if f(c) < f(d):
            b = d
        else:
            a = c
    return 0.5 * (a + b)


def local_nearest_s(path: Path, x: float, z: float, s_guess: float, reach: float,
                    tol: float = 1e-10) -> float:
    """The nearest path point to (x, z) searched from ``s_guess``, within +-``reach`` of it.

    Newton's method on d(s) = |P(s) - p|^2 / 2 with d'' ~ |r'|^2 (1 - kappa n.(p - P))
    (the |r'|' term dropped), each step clipped to the window; Gauss-Newton where the
    vehicle is beyond the centre of curvature. A path with an end is not searched past it.
    """
    lo, hi = s_guess - reach, min(s_guess + reach, path_end(path))
    s = min(max(s_guess, lo), hi)
    for _ in range(30):
        p = path.point(s)
        along, z_e = frenet_errors(p, x, z)  # (p - P) . t and (p - P) . -dt/dnu
        curv = 1.0 + p.kappa * z_e
        step = along / (p.r_norm * (curv if curv > 0.1 else 1.0))
        s_new = min(max(s + step, lo), hi)
        if abs(s_new - s) <= tol * max(1.0, abs(s)):
            return s_new
        s = s_new
    return s


def track_nearest_s(path: Path, xs: Sequence[float], zs: Sequence[float], s_start: float,
                    reach: float = 0.0) -> list[float]:
    """Nearest path parameter of each sample, each search starting at the previous one's.

    Follows the path along the track (it does not jump to another part of the path that
    happens to pass close, as a global search per sample would). The window of each
    search is the distance moved since the previous sample plus ``reach`` + 1 m.
    """
    out: list[float] = []
    s, px, pz = s_start, None, None
    for x, z in zip(xs, zs):
        moved = 0.0 if px is None else math.hypot(x - px, z - pz)
        s = local_nearest_s(path, x, z, s, moved + reach + 1.0)
        out.append(s)
        px, pz = x, z
    return out


PATH_TYPES = {"tanh": TanhDepthPath, "line": LinePath, "sine": SineDepthPath,
              "waypoints": WaypointPath}


def make_path(path_type: str, params: Mapping[str, object]) -> Path:
    """Build a path of ``path_type`` ('tanh', 'line', 'sine', 'waypoints') from its parameters.

    Raises ConfigError (a ValueError) naming the parameter for a waypoint list that
    cannot be joined (see :func:`waypoint_segments`).
    """
    try:
        cls = PATH_TYPES[path_type]
    except KeyError:
        raise ValueError(f"path.type: unknown path type {path_type!r}; "
                         f"allowed: {sorted(PATH_TYPES)}") from None
    return cls(**{k: (tuple(float(x) for x in v) if isinstance(v, (list, tuple)) else float(v))
                  for k, v in params.items()})


def path_from_config(cfg: Mapping[str, object]) -> Path:
    """The path selected by ``path.type`` in a validated flat config."""
    path_type = str(cfg["path.type"])
    return make_path(path_type, section(cfg, f"path.{path_type}"))
