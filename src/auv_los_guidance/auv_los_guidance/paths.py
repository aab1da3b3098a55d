"""Parameterised depth paths P_P(s) in the x–z plane (z down).

Each path returns a :class:`PathPoint` holding position, tangent (elevation)
angle ``nu_F = atan2(-z'_F, x'_F)``, curvature ``kappa = d nu_F / d(arc length)``
and ``|r'| = sqrt(x'_F^2 + z'_F^2)``. With z down, kappa is the *negative* of
the expression printed under eq. (10); this sign makes ``nu_F_dot = kappa U_F``
hold as eq. (10) requires.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Mapping, NamedTuple, Protocol, Sequence

from auv_common.config import ConfigError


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


def sinc(a: float) -> float:
    """sin(a) / a, with its series near 0."""
    return 1.0 - a * a / 6.0 if abs(a) < 1e-4 else math.sin(a) / a


class Segment(NamedTuple):
    """A straight leg (kappa = 0) or circular arc of a waypoint path, |r'| = 1."""

    s0: float  # arc length at its start [m]
    x0: float  # m
    z0: float  # m
    nu0: float  # rad, tangent angle at its start
    kappa: float  # 1/m, 0 on legs, +-1/R on arcs


def segment_point(seg: Segment, s: float) -> PathPoint:
    """Point at arc length s of a constant-curvature segment (extends it beyond its ends).

    nu(s) = nu0 + kappa sigma with sigma = s - s0; integrating (cos nu, -sin nu) gives
    x = x0 + sigma cos(nu0 + kappa sigma / 2) sinc(kappa sigma / 2), z likewise with -sin:
    exact on arcs, and the line itself at kappa = 0.
    """
    sigma = s - seg.s0
    half = 0.5 * seg.kappa * sigma
    mid, f = seg.nu0 + half, sigma * sinc(half)
    return PathPoint(seg.x0 + f * math.cos(mid), seg.z0 - f * math.sin(mid),
                     seg.nu0 + 2.0 * half, seg.kappa, 1.0)


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def waypoint_segments(xs: Sequence[float], zs: Sequence[float], radius: float
                      ) -> tuple[Segment, ...]:
    """Legs between the waypoints joined by arcs of ``radius`` tangent to both legs.

    The arc at interior waypoint i turns by phi_i (the change of leg angle) and starts
    T_i = R tan(|phi_i| / 2) before the waypoint; s is the arc length from waypoint 0.
    Raises ConfigError naming the parameter and the waypoint when the list cannot be
    joined so: fewer than 2 points, unequal lengths, coinciding neighbours, an arc that
    does not fit its shorter leg (turn too sharp for the radius), or two arcs that
    overlap on one leg (leg shorter than its arcs).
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
    phis = [0.0] + [_wrap(nus[i] - nus[i - 1]) for i in range(1, n - 1)] + [0.0]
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
    starts: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", tuple(float(v) for v in self.x))
        object.__setattr__(self, "z", tuple(float(v) for v in self.z))
        segs = waypoint_segments(self.x, self.z, float(self.radius))
        object.__setattr__(self, "segments", segs)
        object.__setattr__(self, "starts", tuple(seg.s0 for seg in segs))

    @property
    def length(self) -> float:
        """Arc length from the first to the last waypoint [m]."""
        return self.starts[-1]

    def point(self, s: float) -> PathPoint:
        i = bisect.bisect_right(self.starts, s) - 1
        return segment_point(self.segments[min(max(i, 0), len(self.segments) - 2)], s)


def path_end(path: Path) -> float:
    """The s at which a mission on ``path`` is complete (inf: the path has no end)."""
    return float(getattr(path, "length", math.inf))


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
        c, sn = math.cos(p.nu_F), math.sin(p.nu_F)
        ex, ez = x - p.x_F, z - p.z_F
        along = ex * c - ez * sn  # (p - P) . t, eq. (9)'s x_e
        normal = -ex * sn - ez * c  # (p - P) . dt/dnu
        curv = 1.0 - p.kappa * normal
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
    prefix = f"path.{path_type}."
    return make_path(path_type, {k[len(prefix):]: v for k, v in cfg.items()
                                 if k.startswith(prefix)})
