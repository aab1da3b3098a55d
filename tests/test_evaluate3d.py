"""auv-evaluate on a 3-D mission's bag from another stack: only nav_msgs/Odometry under its
own topic name, in REP-103 frames (ENU / FLU, converted here with scipy's rotations, not the
suite's frames module), wall-clock stamps. The trajectory is the in-process 3-D loop's
(one lawnmower leg); the tracked nearest path point is checked against a brute-force search
over the densely sampled path, and the leg's metrics against auv-mission3d's of the run."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation

from auv_common.params3d import load_config3, path3_from_config
from auv_evaluation.evaluate import main as evaluate_main
from auv_evaluation.evaluate3d import tracked_nearest
from auv_evaluation.mission3d import run
from dds_helpers import ROOT

LAWNMOWER = ROOT / "examples" / "remus" / "lawnmower.yaml"
ONE_LEG = {"path3d.lawnmower.legs": 2, "path3d.lawnmower.leg_length": 50.0,
           "path3d.lawnmower.depths": [10.0, 12.0]}
T0_NS = 1_700_000_000_000_000_000
P_ENU_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
D_FLU_FRD = np.diag([1.0, -1.0, -1.0])


@pytest.fixture(scope="module")
def mission():
    cfg = load_config3(LAWNMOWER, ONE_LEG)
    traj, result = run(cfg, "robust")
    assert result["ending"] == "mission complete"
    return cfg, traj, result


def write_enu_bag(path, traj, step: int = 1) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    V3 = T["geometry_msgs/msg/Vector3"]
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conn = writer.add_connection("/other/odom", "nav_msgs/msg/Odometry", typestore=store)
    for k in range(0, len(traj["t"]), step):
        R = Rotation.from_euler("ZYX", [traj["psi"][k], traj["theta"][k], traj["phi"][k]])
        q = Rotation.from_matrix(P_ENU_NED @ R.as_matrix() @ D_FLU_FRD).as_quat()
        pos = P_ENU_NED @ np.array([traj["x"][k], traj["y"][k], traj["z"][k]])
        lin = D_FLU_FRD @ np.array([traj["u"][k], traj["v"][k], traj["w"][k]])
        ang = D_FLU_FRD @ np.array([traj["p"][k], traj["q"][k], traj["r"][k]])
        t_ns = T0_NS + int(round(traj["t"][k] * 1e9))
        sec, nsec = divmod(t_ns, 1_000_000_000)
        msg = T["nav_msgs/msg/Odometry"](
            header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
                sec=sec, nanosec=nsec), frame_id="odom"), child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](
                pose=T["geometry_msgs/msg/Pose"](
                    position=T["geometry_msgs/msg/Point"](*map(float, pos)),
                    orientation=T["geometry_msgs/msg/Quaternion"](*map(float, q))),
                covariance=np.zeros(36)),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](linear=V3(*map(float, lin)),
                                                   angular=V3(*map(float, ang))),
                covariance=np.zeros(36)))
        writer.write(conn, t_ns + 300_000, store.serialize_cdr(msg, "nav_msgs/msg/Odometry"))
    writer.close()


def test_the_tracked_nearest_point_is_the_brute_force_one(mission):
    cfg, traj, _ = mission
    path = path3_from_config(cfg)
    k = slice(None, None, 50)
    xyz = np.column_stack([traj["x"][k], traj["y"][k], traj["z"][k]])
    s = tracked_nearest(path, traj["t"][k], xyz, 0.0, 3.0)
    grid = np.arange(0.0, path.length, 0.002)
    pts = np.array([(p.x_F, p.y_F, p.z_F) for p in map(path.point, grid)])
    for si, q in zip(s, xyz):
        d = np.linalg.norm(pts - q, axis=1)
        assert abs(si - grid[np.argmin(d)]) < 0.01, (si, q)
        here = path.point(si)
        assert np.linalg.norm([here.x_F - q[0], here.y_F - q[1], here.z_F - q[2]]) \
            <= d.min() + 1e-6


def test_another_stacks_3d_bag_is_scored_leg_by_leg(mission, tmp_path, capsys):
    cfg, traj, result = mission
    bag = tmp_path / "other"
    write_enu_bag(bag, traj)
    config = tmp_path / "two_legs.yaml"
    doc = yaml.safe_load(LAWNMOWER.read_text())
    doc["/**"]["ros__parameters"]["path3d"]["lawnmower"].update(
        legs=2, leg_length=50.0, depths=[10.0, 12.0])
    config.write_text(yaml.safe_dump(doc))
    out = tmp_path / "eval"
    assert evaluate_main([str(bag), "--out", str(out), "--config", str(config),
                          "--state-topic", "/other/odom"]) == 0, capsys.readouterr().err
    (got,) = json.loads((out / "metrics.json").read_text())
    assert set(got["absent"]) == {"virtual target", "fins"}
    assert len(got["legs"]) == len(result["legs"]) == 2
    for leg, want in zip(got["legs"], result["legs"]):
        assert want["scored"] > 5.0
        # the window starts where the nearest point, not the virtual target, enters the leg
        assert leg["t_start"] == pytest.approx(want["t_start"], abs=1.0)
        for key in ("max_cross_track", "max_depth_error", "rms_cross_track",
                    "rms_depth_error"):
            assert leg[key] == pytest.approx(want[key], rel=0.05, abs=2e-3), key
        assert leg["max_rudder"] is None and leg["rudder_at_limit"] is None
    assert got["worst_leg"]["fins_at_limit_fraction"] is None
    assert "— | — | — |" in (out / "report.md").read_text()
