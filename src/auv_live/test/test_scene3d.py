"""The 3-D scene (scene3_of, the hull's attitude): on an x-z path it is the vertical-plane
scene; on a helix the aim point lies on the tangent line at x_e + Delta from the target (the
tangent by finite differences of the path), and the drawn hull's axis is the body x axis
(scipy's rotations)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from auv_common import ros_io
from auv_common.paths import WaypointPath
from auv_common.paths3d import HelixPath, WaypointPath3, track_errors
from auv_live.scene import scene3_of, scene_of


def test_on_an_x_z_path_the_3d_scene_is_the_vertical_planes():
    w2 = WaypointPath((0.0, 40.0, 80.0), (10.0, 10.0, 16.0), 15.0)
    w3 = WaypointPath3(w2.x, (0.0,) * 3, w2.z, w2.radius)
    for s, state in ((12.0, (11.0, 10.6, 0.05, 1.4, 0.02, 0.01)),
                     (55.0, (54.5, 12.3, -0.1, 1.5, -0.03, 0.0))):
        p = w2.point(s)
        a = scene_of(w2, state, s, p.x_F, p.z_F, 10.0, 1.5)
        x, z, theta, u, w, q = state
        b = scene3_of(w3, (x, 0.0, z, 0.0, theta, 0.0, u, 0.0, w, 0.0, q, 0.0), s, p.x_F,
                      p.z_F, 10.0, 1.5)
        assert b[:10] == pytest.approx(a[:10], abs=1e-9)
        assert (b.y, b.phi, b.psi) == (0.0, 0.0, 0.0)
        assert b.y_F == pytest.approx(0.0, abs=1e-12) and b.y_aim == pytest.approx(0.0,
                                                                                   abs=1e-9)


def test_on_a_helix_the_aim_point_is_delta_ahead_on_the_tangent():
    helix = HelixPath(30.0, -0.05, 10.0, y_c=30.0, theta0=-0.5 * math.pi)
    s, h, delta = 40.0, 1e-4, 10.0
    p = helix.point(s)
    state = (p.x_F + 0.7, p.y_F - 1.1, p.z_F + 0.4, 0.02, 0.03, 0.5, 1.5, 0.1, 0.02,
             0.0, 0.0, 0.05)
    sc = scene3_of(helix, state, s, p.x_F, p.z_F, delta, 1.5)
    a, b = helix.point(s - h), helix.point(s + h)
    tangent = np.array([b.x_F - a.x_F, b.y_F - a.y_F, b.z_F - a.z_F]) / (2 * h)
    tangent /= np.linalg.norm(tangent)
    x_e = track_errors(p, *state[:3])[0]
    aim = np.array([sc.x_aim, sc.y_aim, sc.z_aim]) - np.array([p.x_F, p.y_F, p.z_F])
    assert aim == pytest.approx((x_e + delta) * tangent, abs=1e-6)
    assert sc.s_e == pytest.approx(math.dist(state[:3], (p.x_F, p.y_F, p.z_F)), rel=1e-12)
    assert sc.U_e == pytest.approx(math.sqrt(1.5**2 + 0.1**2 + 0.02**2) - 1.5, rel=1e-12)


@pytest.mark.parametrize("attitude", [(0.0, 0.2, 0.0), (0.1, -0.3, 2.0), (-0.2, 0.4, -1.0)])
def test_the_hull_marker_lies_along_the_body_x_axis(attitude):
    phi, theta, psi = attitude
    markers = ros_io.new_scene_markers(1.6, 0.19)
    sc = scene3_of(HelixPath(30.0, 0.0, 10.0), (0.0, 0.0, 10.0, phi, theta, psi, 1.5, 0.0,
                                                0.0, 0.0, 0.0, 0.0), 0.0, 30.0, 10.0, 10.0,
                   1.5)
    q = ros_io.fill_scene_markers(markers, 0, sc).markers[0].pose.orientation
    axis = Rotation.from_quat([q.x, q.y, q.z, q.w]).apply([0.0, 0.0, 1.0])
    body_x = Rotation.from_euler("ZYX", [psi, theta, phi]).apply([1.0, 0.0, 0.0])
    assert axis == pytest.approx(body_x, abs=1e-12)
