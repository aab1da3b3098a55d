"""auv_common.frames: which convention a frame id names, and ENU / FLU -> NED / FRD, checked
against rotation matrices built here and scipy's rotations (not the module's own algebra)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation

from auv_common import frames as fr

P = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # ENU <-> NED axes
D = np.diag([1.0, -1.0, -1.0])  # FLU <-> FRD axes


@pytest.mark.parametrize("frame_id, want", [
    ("world_ned", "ned"), ("base_link_frd", "ned"), ("odom_ned", "ned"), ("ned", "ned"),
    ("frd", "ned"), ("auv1/base_link_frd", "ned"),
    ("map", "enu"), ("odom", "enu"), ("earth", "enu"), ("world", "enu"), ("base_link", "enu"),
    ("base_footprint", "enu"), ("imu_enu", "enu"), ("body_flu", "enu"), ("/odom", "enu"),
    ("auv1/base_link", "enu"), ("enu", "enu"),
    ("", None), ("frenet", None), ("vehicle", None), ("Odom", None), ("base_link_frd_x", None),
    ("nedx", None),
])
def test_a_frame_id_names_its_convention(frame_id: str, want: str | None) -> None:
    assert fr.convention_of(frame_id) == want
    if want is None:
        with pytest.raises(fr.FrameError) as exc:
            fr.frame_convention(frame_id)
        assert exc.value.frame_id == frame_id
        assert (repr(frame_id) if frame_id else "empty") in str(exc.value)
        assert fr.frame_convention(frame_id, "enu") == "enu"  # stated: no guess needed
    else:
        assert fr.frame_convention(frame_id) == want
    other = "ned" if want == "enu" else "enu"
    assert fr.frame_convention(frame_id, other) == other  # the stated one overrides the name


def test_positions_and_body_vectors() -> None:
    p = (1.0, 2.0, 3.0)  # 1 m east, 2 m north, 3 m up
    assert fr.position_to_ned(p, "enu") == (2.0, 1.0, -3.0)
    assert tuple(P @ np.array(p)) == fr.position_to_ned(p, "enu")
    assert fr.position_to_ned(p, "ned") == p
    v = (1.5, 0.5, -0.25)  # forward, left, up in FLU
    assert fr.body_vector_to_frd(v, "enu") == (1.5, -0.5, 0.25)
    assert fr.body_vector_to_frd(v, "ned") == v


@pytest.mark.parametrize("world", fr.CONVENTIONS)
@pytest.mark.parametrize("body", fr.CONVENTIONS)
def test_attitude_matches_the_rotation_matrices(world: str, body: str) -> None:
    """R_ned_frd = P R D for every convention of either end; w >= 0 once converted."""
    rots = Rotation.random(50, random_state=3)
    for q in rots.as_quat():  # scipy's (x, y, z, w) is geometry_msgs' order
        got = fr.quaternion_to_ned_frd(tuple(q), world, body)
        want = ((P if world == "enu" else np.eye(3)) @ Rotation.from_quat(q).as_matrix()
                @ (D if body == "enu" else np.eye(3)))
        np.testing.assert_allclose(Rotation.from_quat(got).as_matrix(), want, atol=1e-14)
        assert abs(np.linalg.norm(got) - 1.0) < 1e-14
        if (world, body) == ("ned", "ned"):
            assert got == tuple(q)  # the suite's own: as it was
        else:
            assert got[3] >= 0.0


def test_a_nose_down_vehicle_comes_out_nose_down() -> None:
    """ENU / FLU vehicle heading north, pitched 0.3 rad nose down (FLU: +pitch about the
    left axis is nose down), rolled 0.1 rad right side down: NED / FRD ZYX Euler angles are
    yaw 0 (north), pitch -0.3 (nose up positive), roll +0.1 (right side down positive)."""
    heading_north = math.pi / 2  # ENU yaw from east
    flu = Rotation.from_euler("ZYX", [heading_north, 0.3, 0.1])
    forward_enu, right_enu = flu.apply([1.0, 0.0, 0.0]), flu.apply([0.0, -1.0, 0.0])
    assert forward_enu[1] > 0.9 and forward_enu[2] < -0.29  # north and down: as intended
    assert right_enu[0] > 0.9 and right_enu[2] < -0.09  # the right side east and down
    q = fr.quaternion_to_ned_frd(tuple(flu.as_quat()), "enu", "enu")
    yaw, pitch, roll = Rotation.from_quat(q).as_euler("ZYX")
    assert (yaw, pitch, roll) == pytest.approx((0.0, -0.3, 0.1), abs=1e-14)
    # the suite's pitch-only decoding of a pitch-only attitude, nose down and up
    for theta in (-0.4, 0.25):
        flu = Rotation.from_euler("ZYX", [heading_north, -theta, 0.0])
        qx, qy, qz, qw = fr.quaternion_to_ned_frd(tuple(flu.as_quat()), "enu", "enu")
        assert 2.0 * math.atan2(qy, qw) == pytest.approx(theta, abs=1e-14)
        assert abs(qx) < 1e-15 and abs(qz) < 1e-15


def test_covariance_follows_its_vectors() -> None:
    rng = np.random.default_rng(5)
    a = rng.normal(size=(6, 6))
    cov = (a @ a.T).ravel().tolist()
    for world, T3 in ((True, P), (False, D)):
        T = np.kron(np.eye(2), T3)
        got = np.array(fr.covariance_to_ned(cov, "enu", world)).reshape(6, 6)
        np.testing.assert_array_equal(got, T @ np.array(cov).reshape(6, 6) @ T.T)
    assert fr.covariance_to_ned(cov, "ned", True) == cov


def _odometry(store, world_id: str, body_id: str):
    T = store.types
    V3 = T["geometry_msgs/msg/Vector3"]
    q = Rotation.from_euler("ZYX", [0.3, -0.2, 0.1]).as_quat()
    return T["nav_msgs/msg/Odometry"](
        header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=7, nanosec=9),
                                        frame_id=world_id),
        child_frame_id=body_id,
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=-3.0),
                orientation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3])),
            covariance=np.arange(36, dtype=float)),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=V3(x=2.0, y=0.1, z=-0.2),
                                               angular=V3(x=0.01, y=0.02, z=0.03)),
            covariance=np.arange(36, dtype=float)))


def test_messages_in_place_and_frame_ids_off_the_bytes() -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    m = _odometry(store, "odom", "base_link")
    raw = store.serialize_cdr(m, "nav_msgs/msg/Odometry")
    assert fr.cdr_header_frame_ids(bytes(raw), 2) == ("odom", "base_link")
    m = store.deserialize_cdr(raw, "nav_msgs/msg/Odometry")  # its arrays are read-only views
    fr.odometry_to_ned(m, "enu", "enu")
    assert (m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z) == (
        2.0, 1.0, 3.0)
    assert (m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z) == (
        2.0, -0.1, 0.2)
    assert (m.twist.twist.angular.y, m.twist.twist.angular.z) == (-0.02, -0.03)
    assert isinstance(m.pose.covariance, np.ndarray) and m.pose.covariance[0] == 7.0  # yy
    o = m.pose.pose.orientation
    assert Rotation.from_quat([o.x, o.y, o.z, o.w]).as_euler("ZYX") == pytest.approx(
        [math.pi / 2 - 0.3, 0.2, 0.1], abs=1e-14)  # yaw from north, nose up, roll kept
    store.serialize_cdr(m, "nav_msgs/msg/Odometry")  # still a message rosbags can write
    w = store.types["geometry_msgs/msg/WrenchStamped"](
        header=store.types["std_msgs/msg/Header"](
            stamp=store.types["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id=""),
        wrench=store.types["geometry_msgs/msg/Wrench"](
            force=store.types["geometry_msgs/msg/Vector3"](x=5.0, y=6.0, z=7.0),
            torque=store.types["geometry_msgs/msg/Vector3"](x=1.0, y=2.0, z=3.0)))
    raw = store.serialize_cdr(w, "geometry_msgs/msg/WrenchStamped")
    assert fr.cdr_header_frame_ids(bytes(raw), 1) == ("",)
    fr.wrench_to_frd(w, "enu")
    assert (w.wrench.force.y, w.wrench.force.z, w.wrench.torque.y) == (-6.0, -7.0, -2.0)
    assert fr.cdr_header_frame_ids(b"\x00\x00" + bytes(raw)[2:], 1) is None  # big-endian
    assert fr.cdr_header_frame_ids(bytes(raw)[:14], 1) is None  # cut short
