"""Waypoint paths: legs + arcs against finite differences, geometry and an independent
integration of the tangent (scipy); bad waypoint lists named; the nearest-point searches."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_common.config import ConfigError, default_config_path, load_params_file, paper_config
from auv_common.paths import (
    WaypointPath,
    local_nearest_s,
    make_path,
    nearest_s,
    path_end,
    path_from_config,
    track_nearest_s,
)


@pytest.fixture()
def paper_cfg() -> dict:
    return paper_config()


# survey-like profile: a dive, a hold, a steep climb, a shallow leg, a surfacing (both turn
# directions, unequal legs, a steep 45 deg leg)
MISSIONS = [
    WaypointPath((0.0, 40.0, 80.0, 100.0, 160.0, 200.0), (5.0, 20.0, 20.0, 12.0, 12.0, 4.0),
                 15.0),
    WaypointPath((0.0, 50.0, 100.0, 150.0), (10.0, 10.0, 12.5, 12.5), 30.0),
    WaypointPath((0.0, 30.0, 60.0), (10.0, 40.0, 10.0), 10.0),  # 45 deg dive, 90 deg turn
    WaypointPath((0.0, 10.0), (3.0, 8.0), 5.0),  # one leg
]
H = 1e-5


def _joints(path: WaypointPath) -> list[float]:
    return [seg.s0 for seg in path.segments]


def _grid(path: WaypointPath) -> np.ndarray:
    """Dense samples over the whole mission plus both sides of every joint."""
    eps = 1e-3
    pts = list(np.linspace(-5.0, path.length + 5.0, 401))
    for sj in _joints(path):
        pts += [sj - eps, sj + eps, sj - 10 * eps, sj + 10 * eps]
    return np.array(sorted(pts))


@pytest.mark.parametrize("path", MISSIONS, ids=repr)
def test_nu_F_and_r_norm_are_fd_tangent_everywhere(path):
    """Central differences of the position, even across the joints (r is C^1 there)."""
    for s in _grid(path):
        p, pp, pm = path.point(s), path.point(s + H), path.point(s - H)
        dx, dz = (pp.x_F - pm.x_F) / (2 * H), (pp.z_F - pm.z_F) / (2 * H)
        assert p.nu_F == pytest.approx(math.atan2(-dz, dx), abs=1e-7), s
        assert p.r_norm == pytest.approx(math.hypot(dx, dz), rel=1e-7), s


@pytest.mark.parametrize("path", MISSIONS, ids=repr)
def test_kappa_is_d_nu_F_d_arclength(path):
    """kappa = d nu_F / d(arc length): one-sided differences inside the segment of s, so
    the jump of kappa at a joint (0 <-> +-1/R) is tested from both sides."""
    for s in _grid(path):
        p = path.point(s)
        fwd = (path.point(s + H).nu_F - p.nu_F) / H
        bwd = (p.nu_F - path.point(s - H).nu_F) / H
        # inside a segment both agree; at 1e-3 from a joint the nearer side is the segment's
        assert p.kappa == pytest.approx(fwd, abs=1e-7) or p.kappa == pytest.approx(bwd, abs=1e-7)
        if min(abs(s - j) for j in _joints(path)) > 2 * H:
            assert p.kappa == pytest.approx(fwd, abs=1e-7), s
            assert p.kappa == pytest.approx(bwd, abs=1e-7), s


@pytest.mark.parametrize("path", MISSIONS, ids=repr)
def test_position_and_tangent_continuous_at_every_joint(path):
    kmax = 1.0 / path.radius
    for sj in _joints(path):
        a, b = path.point(sj - 1e-9), path.point(sj + 1e-9)
        assert math.hypot(a.x_F - b.x_F, a.z_F - b.z_F) < 1e-8, sj
        assert abs(a.nu_F - b.nu_F) <= kmax * 2e-9 + 1e-12, sj
    assert path.point(0.0)[:2] == pytest.approx((path.x[0], path.z[0]), abs=1e-12)
    end = path.point(path.length)
    assert (end.x_F, end.z_F) == pytest.approx((path.x[-1], path.z[-1]), abs=1e-9)
    assert path_end(path) == path.length


@pytest.mark.parametrize("path", MISSIONS, ids=repr)
def test_kappa_is_zero_on_legs_and_one_over_R_on_arcs(path):
    ks = {round(abs(path.point(s).kappa) * path.radius, 12) for s in _grid(path)}
    assert ks <= {0.0, 1.0}
    if len(path.x) > 2:
        assert ks == {0.0, 1.0}


@pytest.mark.parametrize("path", MISSIONS, ids=repr)
def test_position_is_the_integral_of_the_tangent(path):
    """Independent reference: integrate (cos nu_F, -sin nu_F) over s with scipy from
    waypoint 0 and compare with the analytic positions over the whole mission."""
    s_eval = np.linspace(0.0, path.length, 301)
    sol = solve_ivp(lambda s, y: [math.cos(path.point(s).nu_F), -math.sin(path.point(s).nu_F)],
                    (0.0, path.length), [path.x[0], path.z[0]], t_eval=s_eval, rtol=1e-10,
                    atol=1e-10, max_step=0.5)
    ref = np.array([path.point(s)[:2] for s in s_eval])
    assert np.max(np.abs(sol.y.T - ref)) < 1e-6


@pytest.mark.parametrize("path", MISSIONS, ids=repr)
def test_geometry_legs_on_waypoint_lines_arcs_at_their_distance(path):
    """Leg points lie on the line through their waypoints; each arc's midpoint is at
    R (1 / cos(phi / 2) - 1) from its waypoint (elementary geometry of a fillet)."""
    segs = path.segments
    for j, seg in enumerate(segs[:-1]):
        mid = 0.5 * (seg.s0 + segs[j + 1].s0)
        p = path.point(mid)
        if seg.kappa == 0.0:
            i = j // 2
            ax, az, bx, bz = path.x[i], path.z[i], path.x[i + 1], path.z[i + 1]
            cross = (bx - ax) * (p.z_F - az) - (bz - az) * (p.x_F - ax)
            assert abs(cross) / math.hypot(bx - ax, bz - az) < 1e-9
        else:
            i = (j + 1) // 2
            phi = (segs[j + 1].s0 - seg.s0) / path.radius
            want = path.radius * (1.0 / math.cos(0.5 * phi) - 1.0)
            assert math.hypot(p.x_F - path.x[i], p.z_F - path.z[i]) == pytest.approx(
                want, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("x, z, radius, match", [
    ((0.0,), (5.0,), 5.0, r"'path\.waypoints\.x' has 1 waypoint\(s\): a path needs at least 2"),
    ((0.0, 10.0, 20.0), (5.0, 6.0), 5.0, r"'path\.waypoints\.x' and 'path\.waypoints\.z' have "
                                           r"unequal lengths 3 and 2"),
    ((0.0, 10.0, 10.0, 30.0), (5.0, 6.0, 6.0, 6.0), 5.0, r"waypoints 1 and 2 are equal"),
    ((0.0, 10.0, 0.0), (5.0, 5.0, 5.0), 1.0, r"'path\.waypoints\.radius' = 1: the turn of "
                                              r"180\.0 deg at waypoint 1 is too sharp"),
    ((0.0, 10.0, 20.0), (5.0, 5.0, 15.0), 30.0, r"turn of 45\.0 deg at waypoint 1 is too sharp"),
    ((0.0, 40.0, 50.0, 90.0), (5.0, 15.0, 15.0, 25.0), 50.0,
     r"the leg from waypoint 1 to 2 is 10 m, shorter than its arcs"),
])
def test_bad_waypoint_lists_name_parameter_and_waypoint(x, z, radius, match):
    with pytest.raises(ConfigError, match=match):
        WaypointPath(x, z, radius)


def test_config_arrays_validated_with_waypoint_index():
    config_path = default_config_path()
    with pytest.raises(ConfigError, match=r"'path\.waypoints\.z' waypoint 2 = nan: must be "
                                          r"finite"):
        load_params_file(config_path, {"path.waypoints.z": [10.0, 11.0, math.nan, 12.0]})
    with pytest.raises(ConfigError, match=r"'path\.waypoints\.z' waypoint 1 = -3\.0: out of "
                                          r"range"):
        load_params_file(config_path, {"path.waypoints.z": [10.0, -3.0, 12.0, 12.0]})
    with pytest.raises(ConfigError, match=r"'path\.waypoints\.x' waypoint 0 = 'a': must be a "
                                          r"number"):
        load_params_file(config_path, {"path.waypoints.x": ["a", 1.0, 2.0, 3.0]})
    with pytest.raises(ConfigError, match=r"'path\.waypoints\.x' = 3\.0: must be an array"):
        load_params_file(config_path, {"path.waypoints.x": 3.0})
    cfg = load_params_file(config_path, {"path.type": "waypoints",
                                         "path.waypoints.x": [0, 10], "path.waypoints.z": [1, 2]})
    assert cfg["path.waypoints.x"] == [0.0, 10.0] and type(cfg["path.waypoints.x"][0]) is float
    assert path_from_config(cfg) == WaypointPath((0.0, 10.0), (1.0, 2.0),
                                                 cfg["path.waypoints.radius"])
    assert make_path("waypoints", {"x": [0, 10], "z": [1, 2], "radius": 3}).length == \
        pytest.approx(math.hypot(10.0, 1.0))


def brute_force_nearest_s(path, x: float, z: float, coarse: np.ndarray,
                          coarse_pts: np.ndarray) -> float:
    """The nearest s on a 1 mm grid over the whole path, searched exhaustively: the distance
    to P(s) changes by at most |ds| (s is arc length), so every s within 1 mm-grid reach of
    the global minimum lies within one coarse step h of a coarse node no more than h farther
    away than the nearest coarse node; those nodes' neighbourhoods are searched at 1 mm."""
    h = coarse[1] - coarse[0]
    d = np.hypot(coarse_pts[:, 0] - x, coarse_pts[:, 1] - z)
    fine = np.unique(np.concatenate([
        np.clip(s_i + np.arange(-h, h + 1e-4, 1e-3), 0.0, path.length)
        for s_i in coarse[d <= d.min() + h]]))
    pts = np.array([path.point(s)[:2] for s in fine])
    return float(fine[np.argmin(np.hypot(pts[:, 0] - x, pts[:, 1] - z))])


@pytest.mark.parametrize("path", MISSIONS, ids=repr)
def test_nearest_s_matches_a_dense_brute_force_search(path):
    rng = np.random.default_rng(7)
    coarse = np.linspace(0.0, path.length, 2001)
    coarse_pts = np.array([path.point(s)[:2] for s in coarse])
    for _ in range(25):
        s_true = rng.uniform(0.0, path.length)
        p = path.point(s_true)
        off = rng.uniform(-2.0, 2.0)  # along the normal, closer than any arc's centre
        x = p.x_F - off * math.sin(p.nu_F)
        z = p.z_F - off * math.cos(p.nu_F)
        brute = brute_force_nearest_s(path, x, z, coarse, coarse_pts)
        got = nearest_s(path, x, z, -10.0, path.length + 10.0)
        assert got == pytest.approx(brute, abs=2e-3)
        local = local_nearest_s(path, x, z, s_true + rng.uniform(-1.0, 1.0), 3.0)
        assert local == pytest.approx(brute, abs=2e-3)
    assert nearest_s(path, path.x[-1] + 50.0, path.z[-1], 0.0, 1e4) == pytest.approx(
        path.length, abs=1e-6)  # not past the mission's end


def test_track_follows_the_path_where_a_global_search_would_jump():
    """A hairpin whose long legs are 3 m apart, flown 1.6 m off each long leg towards the
    other (on the path near the turns): the tracked search stays on the leg being flown,
    a global nearest search per sample jumps to the other leg (1.4 m away)."""
    path = WaypointPath((0.0, 100.0, 100.0, 0.0), (10.0, 10.0, 13.0, 13.0), 1.0)
    s_true = np.linspace(0.0, path.length, 600)
    first, last = path.segments[1].s0, path.segments[-2].s0  # the long legs end / start
    pts = [path.point(s) for s in s_true]
    off = [1.6 if (s < first - 5.0 or s > last + 5.0) else 0.0 for s in s_true]
    xs = [p.x_F + o * math.sin(p.nu_F) for p, o in zip(pts, off)]
    zs = [p.z_F + o * math.cos(p.nu_F) for p, o in zip(pts, off)]
    tracked = track_nearest_s(path, xs, zs, 0.0)
    assert np.max(np.abs(np.array(tracked) - s_true)) < 1e-6
    glob = [nearest_s(path, x, z, 0.0, path.length) for x, z in zip(xs, zs)]
    assert np.max(np.abs(np.array(glob) - s_true)) > 50.0  # the global search jumps legs


def test_paper_default_path_unchanged(paper_cfg):
    assert paper_cfg["path.type"] == "tanh"
    assert path_end(path_from_config(paper_cfg)) == math.inf
