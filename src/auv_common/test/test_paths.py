"""Paths: tangent angle, curvature and |r'| against finite differences; the curvature sign
(docs/paper_notes.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.config import paper_config
from auv_common.paths import (
    LinePath,
    PathPoint,
    SineDepthPath,
    TanhDepthPath,
    make_path,
    path_from_config,
)


@pytest.fixture()
def paper_cfg() -> dict:
    return paper_config()


PATHS = [
    TanhDepthPath(),  # eq. (30), the paper's scenario
    TanhDepthPath(z0=10.0, a=0.25, s_c=75.0, width=15.0),
    TanhDepthPath(z0=5.0, a=-0.4, s_c=20.0, width=3.0),
    TanhDepthPath(z0=20.0, a=0.1, s_c=0.0, width=50.0),
    LinePath(),
    LinePath(x0=1.0, z0=5.0, gamma=0.3),
    LinePath(x0=0.0, z0=10.0, gamma=-1.2),
    SineDepthPath(),
    SineDepthPath(z0=10.0, amplitude=2.0, wavelength=80.0, phase=0.0),
    SineDepthPath(z0=5.0, amplitude=3.0, wavelength=20.0, phase=1.0),
    SineDepthPath(z0=0.0, amplitude=0.5, wavelength=10.0, phase=-2.0),
]
S_VALUES = np.linspace(-40.0, 190.0, 47)
H = 1e-4  # central differences: truncation ~h^2 * |f'''|, roundoff ~1e-16 |f| / h


def _ids(p):
    return repr(p)


def _fd_derivs(path, s, h=H):
    pp, pm = path.point(s + h), path.point(s - h)
    dx = (pp.x_F - pm.x_F) / (2 * h)
    dz = (pp.z_F - pm.z_F) / (2 * h)
    return dx, dz


@pytest.mark.parametrize("path", PATHS, ids=_ids)
def test_nu_F_is_fd_tangent_angle(path):
    for s in S_VALUES:
        dx, dz = _fd_derivs(path, s)
        assert path.point(s).nu_F == pytest.approx(math.atan2(-dz, dx), abs=1e-8)


@pytest.mark.parametrize("path", PATHS, ids=_ids)
def test_r_norm_is_fd_speed(path):
    for s in S_VALUES:
        dx, dz = _fd_derivs(path, s)
        assert path.point(s).r_norm == pytest.approx(math.hypot(dx, dz), rel=1e-8)


@pytest.mark.parametrize("path", PATHS, ids=_ids)
def test_kappa_is_d_nu_F_d_arclength(path):
    """kappa = d nu_F / d(arc length) = (d nu_F / ds) / |r'| (docs/paper_notes.md)."""
    h = 1e-4
    for s in S_VALUES:
        p = path.point(s)
        dnu = (path.point(s + h).nu_F - path.point(s - h).nu_F) / (2 * h)
        assert p.kappa == pytest.approx(dnu / p.r_norm, rel=1e-6, abs=1e-9)


def test_paths_have_nonzero_curvature_somewhere():
    """The FD checks above are not vacuous: the curved paths really bend both ways."""
    for path in PATHS:
        kappas = [path.point(s).kappa for s in S_VALUES]
        if isinstance(path, LinePath):
            assert kappas == [0.0] * len(kappas)
        else:
            assert max(kappas) > 1e-4 and min(kappas) < -1e-4


def test_tanh_kappa_is_negative_of_printed_formula():
    """docs/paper_notes.md: with z down, kappa = -(x'z'' - x''z')/|r'|^3 (the paper prints + )."""
    p30 = TanhDepthPath(z0=10.0, a=0.25, s_c=75.0, width=15.0)
    for s in np.linspace(0.0, 150.0, 31):
        u = (s - 75.0) / 15.0
        sech2 = 1.0 / math.cosh(u) ** 2
        x1, x2 = 1.0, 0.0
        z1 = 10.0 * 0.25 * sech2 / 15.0
        z2 = -2.0 * 10.0 * 0.25 * sech2 * math.tanh(u) / 15.0 ** 2
        printed = (x1 * z2 - x2 * z1) / (x1 * x1 + z1 * z1) ** 1.5
        assert p30.point(s).kappa == pytest.approx(-printed, rel=1e-12, abs=1e-15)
    # and the sign is really different there: before the step centre the path bends
    # towards deeper water (z'' > 0), so the printed formula is positive, kappa negative.
    assert p30.point(60.0).kappa < 0.0


def test_tanh_path_eq30_values():
    p = TanhDepthPath(z0=10.0, a=0.25, s_c=75.0, width=15.0).point(90.0)
    assert isinstance(p, PathPoint)
    assert p.x_F == 90.0
    assert p.z_F == pytest.approx(10.0 * (1.0 + 0.25 * math.tanh(1.0)), rel=1e-15)
    # diving path: depth increasing with s, so the elevation angle is negative
    assert p.nu_F < 0.0
    far = TanhDepthPath().point(1e4)
    assert far.z_F == pytest.approx(12.5) and far.nu_F == pytest.approx(0.0, abs=1e-12)


def test_line_path_geometry():
    g = 0.3
    p = LinePath(x0=1.0, z0=5.0, gamma=g).point(4.0)
    assert (p.x_F, p.z_F) == pytest.approx((1.0 + 4.0 * math.cos(g), 5.0 - 4.0 * math.sin(g)))
    assert p.nu_F == pytest.approx(g)  # gamma > 0 rises (depth decreases)
    assert p.r_norm == pytest.approx(1.0)
    assert p.kappa == 0.0


def test_sine_path_values():
    path = SineDepthPath(z0=10.0, amplitude=2.0, wavelength=80.0, phase=0.0)
    assert path.point(20.0).z_F == pytest.approx(12.0)
    assert path.point(20.0).nu_F == pytest.approx(0.0, abs=1e-15)
    # at the deepest point the path bends up (z'' < 0): nu_F increases with s
    assert path.point(20.0).kappa > 0.0


def test_make_path_unknown_type_raises_naming_it():
    with pytest.raises(ValueError, match="spiral"):
        make_path("spiral", {})
    with pytest.raises(ValueError, match="path.type"):
        make_path("Tanh", {})


def test_make_path_builds_each_type():
    assert make_path("tanh", {"z0": 1, "a": 2, "s_c": 3, "width": 4}) == TanhDepthPath(1, 2, 3, 4)
    assert make_path("line", {"x0": 1, "z0": 2, "gamma": 0.1}) == LinePath(1, 2, 0.1)
    assert make_path("sine", {"z0": 1, "amplitude": 2, "wavelength": 3, "phase": 4}) == \
        SineDepthPath(1, 2, 3, 4)


def test_path_from_config_picks_the_selected_type(paper_cfg):
    assert path_from_config(paper_cfg) == TanhDepthPath(10.0, 0.25, 75.0, 15.0)
    paper_cfg["path.type"] = "line"
    assert path_from_config(paper_cfg) == LinePath(0.0, 10.0, paper_cfg["path.line.gamma"])
    paper_cfg["path.type"] = "sine"
    assert path_from_config(paper_cfg) == SineDepthPath(
        10.0, 2.0, paper_cfg["path.sine.wavelength"], 0.0)
