"""Parameterised 3-D paths P_P(s) = (x_F, y_F, z_F) in world NED (x north, y east, z down).

Each path gives a :class:`PathPoint3`: position, the two path angles of the unit tangent
t = r' / |r'| (azimuth chi_F, elevation nu_F), their rates per unit arc length, the
Frenet–Serret curvature kappa and torsion tau, |r'| and the angles' cosines and sines.
The path-tangential frame is R_p = R_z(chi_F) R_y(nu_F) (Breivik & Fossen 2005, "Principles
of guidance-based path following in 2D and 3D"; Fossen 2021, "Handbook of Marine Craft
Hydrodynamics and Motion Control", ch. 12): its x axis is t, its y axis is horizontal to the
right of t, and :func:`track_errors` gives (along-, cross-, vertical-track) error
R_p^T (p - P_P). Signs and the planar case: docs/paths3d.md.

Kinds: :class:`HelixPath`, :class:`WaypointPath3` (legs joined by circular arcs, each in the
plane of its two legs), :func:`lawnmower_path` (a survey pattern of waypoints), and
:func:`planar`, any 2-D path of auv_common.paths seen in the x–z plane (y = 0) with exactly
its 2-D values. Point functions take plain floats (and a segment table), ``math`` only, so
the compiled loop can take them later (docs/engine.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol, Sequence

import numpy as np

from auv_common.config import ConfigError
from auv_common.numerics import sinc
from auv_common.paths import Path, PathPoint, grid_minimum, path_end, segment_index, segment_table

KAPPA_MIN = 1e-12  # 1/m: below it the path counts as straight (tau = 0, no binormal)
SIN_MIN = 1e-12  # legs whose directions' cross product is below it are collinear


class PathPoint3(NamedTuple):
    x_F: float  # m, north
    y_F: float  # m, east
    z_F: float  # m, down (depth)
    chi_F: float  # rad, tangent azimuth atan2(y', x'), (-pi, pi], clockwise from north
    nu_F: float  # rad, tangent elevation atan2(-z', sqrt(x'^2 + y'^2)), positive rising
    chi_rate: float  # 1/m, d chi_F / d(arc length)
    nu_rate: float  # 1/m, d nu_F / d(arc length)
    kappa: float  # 1/m, Frenet–Serret curvature |r' x r''| / |r'|^3 >= 0
    tau: float  # 1/m, Frenet–Serret torsion (r' x r'') . r''' / |r' x r''|^2
    r_norm: float  # |dP/ds|, m per unit of s
    c_chi: float  # cos chi_F
    s_chi: float  # sin chi_F
    c_nu: float  # cos nu_F
    s_nu: float  # sin nu_F


class Path3(Protocol):
    def point(self, s: float) -> PathPoint3: ...


def track_errors(p: PathPoint3, x: float, y: float, z: float) -> tuple[float, float, float]:
    """(x_e, y_e, z_e) = R_p^T (p - P_P) with R_p = R_z(chi_F) R_y(nu_F) (Breivik & Fossen
    2005; Fossen 2021 ch. 12): along-track, cross-track (positive right of the tangent)
    and vertical-track (positive below it). On a planar path (chi_F = 0) x_e and z_e are
    the 2-D eq. (9) errors of auv_common.paths.frenet_errors and y_e = y."""
    dx, dy, dz = x - p.x_F, y - p.y_F, z - p.z_F
    h = p.c_chi * dx + p.s_chi * dy  # horizontal component along the tangent's azimuth
    return (h * p.c_nu - dz * p.s_nu, p.c_chi * dy - p.s_chi * dx, h * p.s_nu + dz * p.c_nu)


def point_from_derivatives(x: float, y: float, z: float, dx: float, dy: float, dz: float,
                           ddx: float, ddy: float, ddz: float, dddx: float, dddy: float,
                           dddz: float) -> PathPoint3:
    """The path point from the position and its first three derivatives in s.

    chi_F = atan2(y', x'), nu_F = atan2(-z', h) with h = sqrt(x'^2 + y'^2); their
    derivatives per arc length (divide the s-derivative by |r'|):
    chi_rate = (x' y'' - y' x'') / (h^2 |r'|),
    nu_rate = (z' (x' x'' + y' y'') - h^2 z'') / (h |r'|^3);
    kappa = |r' x r''| / |r'|^3, tau = (r' x r'') . r''' / |r' x r''|^2 (Frenet–Serret).
    Guards: a vertical tangent (h = 0) gives chi_F = 0 and both rates 0; kappa <= KAPPA_MIN
    gives tau = 0.
    """
    h2 = dx * dx + dy * dy
    r2 = h2 + dz * dz
    r_norm = math.sqrt(r2)
    inv_r = 1.0 / r_norm
    cx, cy, cz = dy * ddz - dz * ddy, dz * ddx - dx * ddz, dx * ddy - dy * ddx  # r' x r''
    c2 = cx * cx + cy * cy + cz * cz
    kappa = math.sqrt(c2) * inv_r * inv_r * inv_r
    tau = (cx * dddx + cy * dddy + cz * dddz) / c2 if kappa > KAPPA_MIN else 0.0
    if h2 > 0.0:
        h = math.sqrt(h2)
        inv_h = 1.0 / h
        chi_F = math.atan2(dy, dx)
        chi_rate = cz * inv_h * inv_h * inv_r
        nu_rate = (dz * (dx * ddx + dy * ddy) - h2 * ddz) * inv_h * inv_r * inv_r * inv_r
        c_chi, s_chi = dx * inv_h, dy * inv_h
    else:
        h, chi_F, chi_rate, nu_rate, c_chi, s_chi = 0.0, 0.0, 0.0, 0.0, 1.0, 0.0
    return PathPoint3(x, y, z, chi_F, math.atan2(-dz, h), chi_rate, nu_rate, kappa, tau,
                      r_norm, c_chi, s_chi, h * inv_r, -dz * inv_r)


# ------------------------------------------------------------------ helix


def helix_point(x_c: float, y_c: float, z0: float, radius: float, gamma: float,
                theta0: float, turn: float, s: float) -> PathPoint3:
    """Helix about the vertical through (x_c, y_c), s = arc length, constant nu_F = gamma.

    theta = theta0 + turn cos(gamma) s / R (theta from north towards east; turn = +1
    clockwise seen from above, -1 counter-clockwise), x_F = x_c + R cos theta,
    y_F = y_c + R sin theta, z_F = z0 - s sin(gamma). Climb per radian c = R tan gamma:
    kappa = R / (R^2 + c^2) = cos^2(gamma) / R, tau = -turn c / (R^2 + c^2).
    """
    cg, sg = math.cos(gamma), math.sin(gamma)
    w = turn * cg / radius  # d theta / ds
    th = theta0 + w * s
    ct, st = math.cos(th), math.sin(th)
    a1, a2, a3 = radius * w, radius * w * w, radius * w * w * w  # R w^n
    return point_from_derivatives(x_c + radius * ct, y_c + radius * st, z0 - s * sg,
                                  -a1 * st, a1 * ct, -sg, -a2 * ct, -a2 * st, 0.0,
                                  a3 * st, -a3 * ct, 0.0)


@dataclass(frozen=True)
class HelixPath:
    """Helix of ``radius`` about (x_c, y_c) at climb angle ``gamma`` (positive rising, so
    gamma < 0 descends), starting at angle ``theta0`` (from north towards east) and depth
    ``z0``; s = arc length, no end."""

    radius: float  # m
    gamma: float  # rad, climb angle = nu_F, |gamma| < pi / 2
    z0: float  # m, depth at s = 0
    x_c: float = 0.0  # m
    y_c: float = 0.0  # m
    theta0: float = 0.0  # rad, start point's angle about the centre
    clockwise: bool = True  # seen from above

    def __post_init__(self) -> None:
        if not (math.isfinite(self.radius) and self.radius > 0.0):
            raise ConfigError(f"parameter 'path3d.helix.radius' = {self.radius!r}: must be > 0",
                              "path3d.helix.radius")
        if not abs(self.gamma) < 0.5 * math.pi:
            raise ConfigError(f"parameter 'path3d.helix.gamma' = {self.gamma!r}: must be in "
                              f"(-pi/2, pi/2)", "path3d.helix.gamma")

    @property
    def climb_per_turn(self) -> float:
        """Height gained per full turn, 2 pi R tan gamma [m] (negative: descends)."""
        return 2.0 * math.pi * self.radius * math.tan(self.gamma)

    def point(self, s: float) -> PathPoint3:
        return helix_point(float(self.x_c), float(self.y_c), float(self.z0), float(self.radius),
                           float(self.gamma), float(self.theta0),
                           1.0 if self.clockwise else -1.0, s)


# ------------------------------------------------------------------ waypoints


class Segment3(NamedTuple):
    """A straight leg (kappa = 0) or circular arc of a 3-D waypoint path, |r'| = 1."""

    s0: float  # arc length at its start [m]
    x0: float  # m
    y0: float  # m
    z0: float  # m
    tx: float  # unit tangent at its start
    ty: float
    tz: float
    nx: float  # unit principal normal (towards the arc's centre); 0 on legs
    ny: float
    nz: float
    kappa: float  # 1/m, 0 on legs, 1/R on arcs


def segment_point3(s0: float, x0: float, y0: float, z0: float, tx: float, ty: float,
                   tz: float, nx: float, ny: float, nz: float, kappa: float,
                   s: float) -> PathPoint3:
    """Point at arc length s of a constant-curvature segment (extends it beyond its ends).

    With sigma = s - s0 and a = kappa sigma: r = r0 + t0 sin(a) / kappa
    + n0 (1 - cos a) / kappa, written sigma sinc(a) and sigma sin(a/2) sinc(a/2) (the line
    itself at kappa = 0); r' = t0 cos a + n0 sin a, r'' = kappa (n0 cos a - t0 sin a),
    r''' = -kappa^2 r'.
    """
    sigma = s - s0
    a = kappa * sigma
    f, g = sigma * sinc(a), sigma * math.sin(0.5 * a) * sinc(0.5 * a)
    ca, sa = math.cos(a), math.sin(a)
    dx, dy, dz = tx * ca + nx * sa, ty * ca + ny * sa, tz * ca + nz * sa
    k2 = -kappa * kappa
    return point_from_derivatives(
        x0 + f * tx + g * nx, y0 + f * ty + g * ny, z0 + f * tz + g * nz, dx, dy, dz,
        kappa * (nx * ca - tx * sa), kappa * (ny * ca - ty * sa), kappa * (nz * ca - tz * sa),
        k2 * dx, k2 * dy, k2 * dz)


def waypoint_point3(table: np.ndarray, s: float) -> PathPoint3:
    """Point at s of a 3-D waypoint path given as its segment table (rows: Segment3)."""
    i = segment_index(table, s)
    return segment_point3(float(table[i, 0]), float(table[i, 1]), float(table[i, 2]),
                          float(table[i, 3]), float(table[i, 4]), float(table[i, 5]),
                          float(table[i, 6]), float(table[i, 7]), float(table[i, 8]),
                          float(table[i, 9]), float(table[i, 10]), s)


def waypoint_segments3(xs: Sequence[float], ys: Sequence[float], zs: Sequence[float],
                       radius: float, prefix: str = "path3d.waypoints"
                       ) -> tuple[Segment3, ...]:
    """Legs between the waypoints joined by arcs of ``radius``, each in its legs' plane.

    At interior waypoint i the legs' unit directions u_{i-1}, u_i make the angle
    theta_i = atan2(|u_{i-1} x u_i|, u_{i-1} . u_i); the arc turns by theta_i about the
    binormal u_{i-1} x u_i, starting T_i = R tan(theta_i / 2) before the waypoint, with
    normal n = (u_i - cos(theta_i) u_{i-1}) / sin(theta_i). Rows alternate leg i (row 2 i)
    and the arc at waypoint i + 1 (row 2 i + 1); collinear legs (sin theta_i <= SIN_MIN)
    going straight on get a zero-length straight row there. The last row only marks the
    end (its s0 is the length).
    Raises ConfigError naming the parameter (``prefix``.x, .y, .z, .radius) and the
    waypoint: fewer than 2 points, unequal lengths, non-finite values, coinciding
    neighbours, a reversal (theta_i = 180 deg), an arc that does not fit its shorter leg,
    or two arcs that overlap on one leg.
    """
    px, pr = f"{prefix}.x", f"{prefix}.radius"
    n = len(xs)
    if len(ys) != n or len(zs) != n:
        raise ConfigError(f"parameters '{px}', '{prefix}.y', '{prefix}.z' have unequal lengths "
                          f"{n}, {len(ys)}, {len(zs)}: one (x, y, z) per waypoint", px)
    if n < 2:
        raise ConfigError(f"parameter '{px}' has {n} waypoint(s): a path needs at least 2", px)
    if not (math.isfinite(radius) and radius > 0.0):
        raise ConfigError(f"parameter '{pr}' = {radius!r}: must be > 0", pr)
    for axis, vals in (("x", xs), ("y", ys), ("z", zs)):
        for i, v in enumerate(vals):
            if not math.isfinite(v):
                raise ConfigError(f"parameter '{prefix}.{axis}' waypoint {i} = {v!r}: must be "
                                  f"finite", f"{prefix}.{axis}")
    legs: list[float] = []
    us: list[tuple[float, float, float]] = []
    for i in range(n - 1):
        dx, dy, dz = xs[i + 1] - xs[i], ys[i + 1] - ys[i], zs[i + 1] - zs[i]
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        if not length > 0.0:
            raise ConfigError(f"parameters '{px}', '{prefix}.y', '{prefix}.z': waypoints {i} "
                              f"and {i + 1} are equal ({xs[i]:g}, {ys[i]:g}, {zs[i]:g}) m", px)
        legs.append(length)
        us.append((dx / length, dy / length, dz / length))
    thetas, normals = [0.0], [(0.0, 0.0, 0.0)]
    for i in range(1, n - 1):
        (ax, ay, az), (bx, by, bz) = us[i - 1], us[i]
        cos_t = ax * bx + ay * by + az * bz
        wx, wy, wz = bx - cos_t * ax, by - cos_t * ay, bz - cos_t * az  # u_i off u_{i-1}
        sin_t = math.sqrt(wx * wx + wy * wy + wz * wz)
        if sin_t > SIN_MIN:
            thetas.append(math.atan2(sin_t, cos_t))
            normals.append((wx / sin_t, wy / sin_t, wz / sin_t))
        elif cos_t > 0.0:  # straight on (to rounding): no arc
            thetas.append(0.0)
            normals.append((0.0, 0.0, 0.0))
        else:
            raise ConfigError(f"parameter '{px}': the path reverses at waypoint {i} (legs "
                              f"{i - 1}-{i} and {i}-{i + 1} are collinear and opposite), no "
                              f"arc of '{pr}' = {radius:g} joins them", px)
    thetas.append(0.0)
    normals.append((0.0, 0.0, 0.0))
    tans = [radius * math.tan(0.5 * t) for t in thetas]
    for i in range(1, n - 1):
        shorter = min(legs[i - 1], legs[i])
        if tans[i] > shorter:
            raise ConfigError(
                f"parameter '{pr}' = {radius:g}: the turn of {math.degrees(thetas[i]):.1f} deg "
                f"at waypoint {i} is too sharp for it (its arc starts {tans[i]:.3g} m before "
                f"the waypoint, the shorter adjacent leg is {shorter:.3g} m)", pr)
    for i in range(n - 1):
        if tans[i] + tans[i + 1] > legs[i] * (1.0 + 1e-12):
            raise ConfigError(
                f"parameter '{pr}' = {radius:g}: the leg from waypoint {i} to {i + 1} is "
                f"{legs[i]:.3g} m, shorter than its arcs ({tans[i]:.3g} m + {tans[i + 1]:.3g} m)",
                pr)
    segs: list[Segment3] = []
    s = 0.0
    for i in range(n - 1):
        ux, uy, uz = us[i]
        if i > 0:  # the arc at waypoint i, from the end of leg i-1
            vx, vy, vz = us[i - 1]
            t = tans[i]
            ax, ay, az = normals[i]
            k = 1.0 / radius if thetas[i] > 0.0 else 0.0
            segs.append(Segment3(s, xs[i] - t * vx, ys[i] - t * vy, zs[i] - t * vz,
                                 vx, vy, vz, ax, ay, az, k))
            s += radius * thetas[i]
        t = tans[i]
        segs.append(Segment3(s, xs[i] + t * ux, ys[i] + t * uy, zs[i] + t * uz,
                             ux, uy, uz, 0.0, 0.0, 0.0, 0.0))
        s += legs[i] - tans[i] - tans[i + 1]
    ux, uy, uz = us[-1]
    return tuple(segs) + (Segment3(s, xs[-1], ys[-1], zs[-1], ux, uy, uz, 0.0, 0.0, 0.0, 0.0),)


@dataclass(frozen=True)
class WaypointPath3:
    """Waypoints (x, y, z) joined by straight legs and arcs of ``radius``: s = arc length.

    The tangent is continuous, kappa is 0 on legs and 1/radius on arcs, tau = 0, |r'| = 1.
    The mission ends at the last waypoint, s = :attr:`length` (auv_common.paths.path_end
    and last_waypoint take this path as they take a 2-D one); beyond the ends the first and
    last legs are extended. :attr:`table` holds the segments as plain floats (Segment3 rows).
    """

    x: tuple[float, ...]  # m, north
    y: tuple[float, ...]  # m, east
    z: tuple[float, ...]  # m, depth
    radius: float  # m, arc radius at every interior waypoint
    segments: tuple[Segment3, ...] = field(init=False, repr=False, compare=False)
    table: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("x", "y", "z"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))
        segs = waypoint_segments3(self.x, self.y, self.z, float(self.radius))
        object.__setattr__(self, "segments", segs)
        object.__setattr__(self, "table", segment_table(segs))

    @property
    def length(self) -> float:
        """Arc length from the first to the last waypoint [m]."""
        return self.segments[-1].s0

    def point(self, s: float) -> PathPoint3:
        return waypoint_point3(self.table, s)

    def leg_interval(self, i: int) -> tuple[float, float]:
        """(s_start, s_end) of the straight part of the leg from waypoint i to i + 1 [m]."""
        if not 0 <= i < len(self.x) - 1:
            raise IndexError(f"leg {i}: the path has legs 0..{len(self.x) - 2}")
        return self.segments[2 * i].s0, self.segments[2 * i + 1].s0


# ------------------------------------------------------------------ lawnmower survey


def lawnmower_waypoints(leg_length: float, spacing: float, legs: int,
                        depths: float | Sequence[float], turn_radius: float, x0: float = 0.0,
                        y0: float = 0.0, heading: float = 0.0
                        ) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """Waypoints (x, y, z) of a lawnmower survey: ``legs`` parallel straight legs.

    Leg k (k = 0 .. legs - 1) is ``leg_length`` long at depth depths[k mod len(depths)],
    offset k ``spacing`` to starboard of leg 0, which starts at (x0, y0) on ``heading``
    (rad, from north towards east); legs alternate direction. Between legs k and k + 1
    two waypoints lie ``turn_radius`` beyond the leg ends (at leg k's and leg k + 1's
    depth): both turns there are 90 deg, their arcs (tangent length R tan 45 deg = R)
    end exactly at the leg ends, so each leg's straight part is the full leg and the
    depth changes on the crossing and its two arcs. Feasible where every crossing
    sqrt(spacing^2 + dz^2) >= 2 turn_radius. Raises ConfigError naming the parameter.
    """
    p = "path3d.lawnmower"
    for name, v in (("leg_length", leg_length), ("spacing", spacing),
                    ("turn_radius", turn_radius)):
        if not (math.isfinite(v) and v > 0.0):
            raise ConfigError(f"parameter '{p}.{name}' = {v!r}: must be > 0", f"{p}.{name}")
    for name, v in (("x0", x0), ("y0", y0), ("heading", heading)):
        if not math.isfinite(v):
            raise ConfigError(f"parameter '{p}.{name}' = {v!r}: must be finite", f"{p}.{name}")
    if not (math.isfinite(legs) and float(legs) == int(legs) and int(legs) >= 1):
        raise ConfigError(f"parameter '{p}.legs' = {legs!r}: must be an integer >= 1",
                          f"{p}.legs")
    n_legs = int(legs)
    ds = (float(depths),) if np.ndim(depths) == 0 else tuple(float(d) for d in depths)
    if not 1 <= len(ds) <= n_legs:
        raise ConfigError(f"parameter '{p}.depths' has {len(ds)} value(s): give 1 to {n_legs} "
                          f"(one per leg, cycled)", f"{p}.depths")
    for i, d in enumerate(ds):
        if not (math.isfinite(d) and d >= 0.0):
            raise ConfigError(f"parameter '{p}.depths' value {i} = {d!r}: must be a finite "
                              f"depth >= 0", f"{p}.depths")
    depth = [ds[k % len(ds)] for k in range(n_legs)]
    for k in range(n_legs - 1):
        dz = depth[k + 1] - depth[k]
        crossing = math.sqrt(spacing * spacing + dz * dz)
        if crossing < 2.0 * turn_radius * (1.0 - 1e-12):
            raise ConfigError(
                f"parameter '{p}.spacing' = {spacing:g}: the crossing from leg {k} to {k + 1} "
                f"is {crossing:.3g} m (depth change {dz:g} m), shorter than its two turns of "
                f"'{p}.turn_radius' = {turn_radius:g} (2 R = {2.0 * turn_radius:g} m)",
                f"{p}.spacing")
    ux, uy = math.cos(heading), math.sin(heading)  # leg 0's direction
    vx, vy = -uy, ux  # to starboard (NED: z down)
    xs, ys, zs = [float(x0)], [float(y0)], [depth[0]]
    for k in range(n_legs):
        sgn = 1.0 if k % 2 == 0 else -1.0
        ox, oy = x0 + k * spacing * vx, y0 + k * spacing * vy  # leg k's line through its side
        far = leg_length if k % 2 == 0 else 0.0  # leg k ends at far along u
        ex, ey = ox + far * ux, oy + far * uy  # end of leg k
        if k == n_legs - 1:
            xs.append(ex)
            ys.append(ey)
            zs.append(depth[k])
            break
        xs.append(ex + sgn * turn_radius * ux)
        ys.append(ey + sgn * turn_radius * uy)
        zs.append(depth[k])
        xs.append(ex + spacing * vx + sgn * turn_radius * ux)
        ys.append(ey + spacing * vy + sgn * turn_radius * uy)
        zs.append(depth[k + 1])
    return tuple(xs), tuple(ys), tuple(zs)


def lawnmower_path(leg_length: float, spacing: float, legs: int,
                   depths: float | Sequence[float], turn_radius: float, x0: float = 0.0,
                   y0: float = 0.0, heading: float = 0.0) -> WaypointPath3:
    """The :func:`lawnmower_waypoints` joined by arcs of ``turn_radius``."""
    xs, ys, zs = lawnmower_waypoints(leg_length, spacing, legs, depths, turn_radius, x0, y0,
                                     heading)
    return WaypointPath3(xs, ys, zs, turn_radius)


def lawnmower_legs(path: WaypointPath3) -> tuple[tuple[float, float], ...]:
    """(s_start, s_end) of each survey leg of a :func:`lawnmower_path` (leg k is the
    waypoint leg 2 k: waypoints 2 k to 2 k + 1)."""
    n = len(path.x)
    if n % 2:
        raise ValueError(f"{n} waypoints: not a lawnmower path (2 per survey leg)")
    return tuple(path.leg_interval(2 * k) for k in range(n // 2))


# ------------------------------------------------------------------ planar paths


def planar_point(p: PathPoint) -> PathPoint3:
    """A 2-D path point as the 3-D one of the same path in the x–z plane (y = 0).

    Every value is the 2-D one itself (bit for bit): chi_F = 0, so R_z(0) R_y(nu_F) holds
    the tangent (cos nu_F, 0, -sin nu_F) for any 2-D nu_F in (-pi, pi] (a backward leg
    keeps chi_F = 0 and |nu_F| > pi/2); nu_rate = the signed 2-D kappa, kappa = |kappa|,
    tau = 0, chi_rate = 0.
    """
    return PathPoint3(p.x_F, 0.0, p.z_F, 0.0, p.nu_F, 0.0, p.kappa, abs(p.kappa), 0.0,
                      p.r_norm, 1.0, 0.0, p.c_F, p.s_F)


@dataclass(frozen=True)
class PlanarPath:
    """A 2-D path of auv_common.paths as a 3-D path in the x–z plane (y = 0)."""

    path: Path

    @property
    def length(self) -> float:
        """The 2-D path's end (inf: no end), so paths.path_end is unchanged."""
        return path_end(self.path)

    @property
    def x(self) -> tuple[float, ...]:
        """The 2-D path's waypoints' x (empty: not a waypoint path), for paths.last_waypoint."""
        return tuple(getattr(self.path, "x", ()))

    def point(self, s: float) -> PathPoint3:
        return planar_point(self.path.point(s))


def planar(path: Path) -> PlanarPath:
    """``path`` (tanh, line, sine, waypoints) seen in 3-D with exactly its 2-D values."""
    return PlanarPath(path)


# ------------------------------------------------------------------ nearest point


def nearest_s3(path: Path3, x: float, y: float, z: float, s_lo: float, s_hi: float,
               step: float = 0.25) -> float:
    """The path parameter in [s_lo, s_hi] whose point is nearest to (x, y, z).

    A grid search refined by golden-section search, as auv_common.paths.nearest_s; a path
    with an end (waypoints) is searched up to its end only.
    """
    s_hi = min(s_hi, path_end(path))
    s_lo = min(s_lo, s_hi)

    def d2(s: float) -> float:
        p = path.point(s)
        dx, dy, dz = p.x_F - x, p.y_F - y, p.z_F - z
        return dx * dx + dy * dy + dz * dz

    return grid_minimum(d2, s_lo, s_hi, step)


# ------------------------------------------------------------------ the closed loop's form

HELIX, WAYPOINTS3 = 0, 1  # Path3Params.kind


class Path3Params(NamedTuple):
    """Any 3-D path as the closed loop takes it: its kind, the helix's numbers (unused: 0),
    a segment table (Segment3 rows; a helix: one zero row) and the mission's end."""

    kind: int  # HELIX or WAYPOINTS3
    x_c: float  # helix: m
    y_c: float
    z0: float
    radius: float
    gamma: float  # rad
    theta0: float  # rad
    turn: float  # +1 clockwise seen from above, -1 counter-clockwise
    table: np.ndarray
    s_end: float  # s at which a mission is complete (inf: the path has no end)


_NO_TABLE3 = np.zeros((2, 11))
_NO_TABLE3.flags.writeable = False  # as a waypoint table is: every path, one compiled loop


def path3_params(path: HelixPath | WaypointPath3) -> Path3Params:
    """The :class:`Path3Params` of a helix or a 3-D waypoint path."""
    if isinstance(path, HelixPath):
        return Path3Params(HELIX, float(path.x_c), float(path.y_c), float(path.z0),
                           float(path.radius), float(path.gamma), float(path.theta0),
                           1.0 if path.clockwise else -1.0, _NO_TABLE3, math.inf)
    if isinstance(path, WaypointPath3):
        return Path3Params(WAYPOINTS3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                           np.ascontiguousarray(path.table, dtype=float), float(path.length))
    raise TypeError(f"no closed-loop form for a {type(path).__name__}")


def path_point3(p: Path3Params, s: float) -> PathPoint3:
    """The point at s of the path ``p`` (the kind's own point function)."""
    if p.kind == HELIX:
        return helix_point(p.x_c, p.y_c, p.z0, p.radius, p.gamma, p.theta0, p.turn, s)
    return waypoint_point3(p.table, s)
