"""auv-evaluate on a bag from another stack: only Odometry + WrenchStamped under its own
topic names, wall-clock stamps, wrench at its own rate, no /clock. The bag is written here
with rosbags from a PD depth loop on its own tiny plant (not the suite's nodes or cores);
its metrics are checked against an independent computation (scipy root finding on the
analytic nearest-point condition of eq. (30)). The bag is written both ways, as a REP-103
stack records it (frames odom -> base_link, ENU / FLU) and in NED / FRD (odom_ned ->
base_link_frd), and both must give the same metrics: auv-evaluate converts on read."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from auv_common.config import default_config_path
from auv_evaluation.evaluate import main as evaluate_main

T0_NS = 1_700_000_000_123_000_000  # wall-clock stamps, as a real stack would write
STATE_TOPIC, WRENCH_TOPIC = "/other/odom", "/other/cmd_wrench"
Z0, A, SC, W = 10.0, 0.25, 75.0, 15.0  # eq. (30), the paper's path (paper config)
T_SS, U_D = 60.0, 2.0  # the paper config's scenario.t_ss and guidance.U_d
P_ENU_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # its own inverse
D_FLU_FRD = np.diag([1.0, -1.0, -1.0])  # its own inverse
FRAMES = {"enu": ("odom", "base_link"), "ned": ("odom_ned", "base_link_frd")}


def z_path(s):
    return Z0 * (1.0 + A * np.tanh((s - SC) / W))


def dz_path(s):
    return Z0 * A / W / np.cosh((s - SC) / W) ** 2


def pd_depth_run(duration: float = 100.0):
    """A foreign controller: surge held at 2 m/s, a PD law on depth commanding heave force
    at 40 Hz to a 1-DOF heave plant m w' = F - d w + b (b: 8 N net buoyancy error, which
    the PD law leaves as a depth offset b / kp), integrated at 1 kHz. Pitch stays 0."""
    m, d, kp, kd = 150.0, 60.0, 120.0, 250.0
    h, u = 1e-3, 2.0
    x, z, w, F = 2.0, 11.0, 0.0, 0.0
    states, wrenches = [], []
    for k in range(int(round(duration / h)) + 1):
        t_ms = k  # integer milliseconds
        if t_ms % 25 == 3:  # controller at 40 Hz, 3 ms after the state it saw
            F = -kp * (z - z_path(x)) - kd * (w - u * dz_path(x))
            tau_u = 90.0 + 15.0 * math.sin(0.7 * t_ms * 1e-3)
            wrenches.append((t_ms, tau_u, F))
        if t_ms % 10 == 0:  # odometry at 100 Hz
            states.append((t_ms, x, z, 0.0, u, w, 0.0))
        x += h * u
        z += h * w
        w += h * (F - d * w + 8.0) / m
    return np.array(states), np.array(wrenches)


def ned_to_enu(position, quat_xyzw, linear, angular):
    """A pose (world) and twist (body) of NED / FRD as a REP-103 stack has them, ENU / FLU,
    by the rotation matrices (world ENU = P NED, body FLU = D FRD): R_enu_flu = P R D."""
    P, D = P_ENU_NED, D_FLU_FRD
    q = Rotation.from_matrix(P @ Rotation.from_quat(quat_xyzw).as_matrix() @ D).as_quat()
    return (P @ np.asarray(position), q, D @ np.asarray(linear), D @ np.asarray(angular))


def write_bag(path: Path, states: np.ndarray, wrenches: np.ndarray, frames: str = "enu",
              ids: tuple[str, str] | None = None) -> None:
    """The run as its stack records it: ``frames`` "enu" (REP-103, converted here by
    :func:`ned_to_enu`) or "ned"; ``ids`` (world, body) frame ids instead of FRAMES'."""
    world_id, body_id = ids or FRAMES[frames]
    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    V3, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]

    def header(t_ms: float, frame: str):
        sec, nsec = divmod(T0_NS + int(t_ms) * 1_000_000, 1_000_000_000)
        return Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=frame)

    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    c_odom = writer.add_connection(STATE_TOPIC, "nav_msgs/msg/Odometry", typestore=store)
    c_wr = writer.add_connection(WRENCH_TOPIC, "geometry_msgs/msg/WrenchStamped", typestore=store)
    events = [(int(r[0]), 0, r) for r in states] + [(int(r[0]), 1, r) for r in wrenches]
    for t_ms, kind, r in sorted(events, key=lambda e: (e[0], e[1])):
        if kind == 0:
            _, x, z, th, u, w, q = r
            pos, quat = (x, 0.0, z), (0.0, math.sin(th / 2), 0.0, math.cos(th / 2))
            lin, ang = (u, 0.0, w), (0.0, q, 0.0)
            if frames == "enu":
                pos, quat, lin, ang = ned_to_enu(pos, quat, lin, ang)
            msg = T["nav_msgs/msg/Odometry"](
                header=header(t_ms, world_id), child_frame_id=body_id,
                pose=T["geometry_msgs/msg/PoseWithCovariance"](
                    pose=T["geometry_msgs/msg/Pose"](
                        position=T["geometry_msgs/msg/Point"](*map(float, pos)),
                        orientation=Q(*map(float, quat))),
                    covariance=np.zeros(36)),
                twist=T["geometry_msgs/msg/TwistWithCovariance"](
                    twist=T["geometry_msgs/msg/Twist"](linear=V3(*map(float, lin)),
                                                       angular=V3(*map(float, ang))),
                    covariance=np.zeros(36)))
            conn, typ = c_odom, "nav_msgs/msg/Odometry"
        else:
            _, tau_u, tau_q = r
            force, torque = np.array([tau_u, 0.0, 0.0]), np.array([0.0, tau_q, 0.0])
            if frames == "enu":
                force, torque = D_FLU_FRD @ force, D_FLU_FRD @ torque
            msg = T["geometry_msgs/msg/WrenchStamped"](
                header=header(t_ms, body_id),
                wrench=T["geometry_msgs/msg/Wrench"](force=V3(*map(float, force)),
                                                     torque=V3(*map(float, torque))))
            conn, typ = c_wr, "geometry_msgs/msg/WrenchStamped"
        writer.write(conn, T0_NS + t_ms * 1_000_000 + 500_000,
                     store.serialize_cdr(msg, typ))
    writer.close()


def independent_metrics(states: np.ndarray, wrenches: np.ndarray) -> dict[str, float]:
    """The paper's metrics at the nearest point of eq. (30), computed from the formulas."""
    t = states[:, 0] * 1e-3
    x, z, u, w = states[:, 1], states[:, 2], states[:, 4], states[:, 5]

    def grad(s, px, pz):  # d/ds of |P(s) - p|^2 / 2 for x_F = s
        return (s - px) + (z_path(s) - pz) * dz_path(s)

    s_star = np.array([brentq(grad, px - 3.0, px + 3.0, args=(px, pz), xtol=1e-13)
                       for px, pz in zip(x, z)])
    s_e = np.hypot(x - s_star, z - z_path(s_star))
    nu_e = 0.0 - np.arctan2(w, u) - np.arctan2(-dz_path(s_star), 1.0)
    U_e = np.hypot(u, w) - U_D
    ss = t >= T_SS
    tw = wrenches[:, 0] * 1e-3
    wss = tw >= T_SS
    held = np.diff(np.append(tw, t[-1]))
    return {"s_e_max_ss": s_e[ss].max(), "nu_e_max_ss": np.abs(nu_e[ss]).max(),
            "U_e_max_ss": np.abs(U_e[ss]).max(),
            "final_depth_error": abs(z[-1] - z_path(s_star[-1])),
            "min_depth": z.min(), "max_depth": z.max(),
            "iae_s_e": float(np.sum(s_e[:-1] * np.diff(t))),
            "tv_tau_u_ss": np.abs(np.diff(wrenches[wss, 1])).sum() / (tw[wss][-1] - tw[wss][0]),
            "tv_tau_q_ss": np.abs(np.diff(wrenches[wss, 2])).sum() / (tw[wss][-1] - tw[wss][0]),
            "energy_tau_u": float(np.sum(wrenches[:, 1] ** 2 * held)),
            "energy_tau_q": float(np.sum(wrenches[:, 2] ** 2 * held))}


@pytest.fixture(scope="module")
def pd_run():
    return pd_depth_run()


@pytest.fixture(scope="module", params=["enu", "ned"])
def foreign(request, pd_run, tmp_path_factory):
    """The PD run's bag in ENU / FLU (REP-103 frame ids) and in NED / FRD."""
    tmp = tmp_path_factory.mktemp(f"foreign_{request.param}")
    states, wrenches = pd_run
    write_bag(tmp / "pd_depth", states, wrenches, request.param)
    return tmp / "pd_depth", states, wrenches


def test_foreign_bag_metrics_match_an_independent_computation(foreign, tmp_path, capsys):
    """In either convention: the same metrics as the formulas give from the NED run."""
    bag, states, wrenches = foreign
    rc = evaluate_main([str(bag), "--out", str(tmp_path), "--config",
                        str(default_config_path()), "--state-topic", STATE_TOPIC,
                        "--wrench-topic", WRENCH_TOPIC])
    assert rc == 0, capsys.readouterr().err
    m = json.loads((tmp_path / "pd_depth_metrics.json").read_text())
    ref = independent_metrics(states, wrenches)
    assert 0.03 < ref["s_e_max_ss"] < 1.0  # the PD loop really has an error to measure
    for key, want in ref.items():
        assert m[key] == pytest.approx(want, rel=1e-6, abs=1e-9), key
    assert m["samples"] == len(states) and m["t_end"] == pytest.approx(100.0)
    assert m["t0_stamp"] == pytest.approx(T0_NS * 1e-9)
    assert m["gaps"] == []
    # what a state + wrench bag cannot give is reported, not made up
    assert m["saturated_fraction"] is None
    assert "/controller/gains" in m["absent"]["saturated_fraction"]
    assert "fig8_alpha.png" in m["absent"] and "fig10_gains.png" in m["absent"]
    figs = sorted(p.name for p in tmp_path.glob("fig*.png"))
    assert figs == ["fig5_path.png", "fig6_errors.png", "fig7_speeds.png", "fig9_inputs.png"]
    report = (tmp_path / "report.md").read_text()
    assert "absent" in report and "fig8" not in report.split("## Figures")[1]


def test_foreign_bag_without_its_topic_names_is_a_clear_error(foreign, tmp_path, capsys):
    bag, _, _ = foreign
    rc = evaluate_main([str(bag), "--out", str(tmp_path), "--config",
                        str(default_config_path()), "--no-figures"])
    err = capsys.readouterr().err
    assert rc == 2 and "topic /auv/state missing or empty" in err and "--state-topic" in err


def test_state_and_wrench_bag_without_config_asks_for_it(foreign, tmp_path, capsys):
    bag, _, _ = foreign
    rc = evaluate_main([str(bag), "--out", str(tmp_path), "--no-figures", "--state-topic",
                        STATE_TOPIC, "--wrench-topic", WRENCH_TOPIC])
    err = capsys.readouterr().err
    assert rc == 2 and "missing or empty" in err and "--config FILE" in err


def test_a_rep103_bag_really_holds_enu(pd_run, tmp_path):
    """What the conversion has to undo: the ENU bag's raw positions are not the NED run's
    (the vehicle runs north along ENU y, its depth is z < 0), so reading it as NED, as
    before, scores it wrong."""
    states, wrenches = pd_run
    write_bag(tmp_path / "enu", states, wrenches, "enu")
    store = get_typestore(Stores.ROS2_JAZZY)
    with AnyReader([tmp_path / "enu"], default_typestore=store) as reader:
        conn = next(c for c in reader.connections if c.topic == STATE_TOPIC)
        first = reader.deserialize(next(reader.messages(connections=[conn]))[2], conn.msgtype)
    p = first.pose.pose.position
    assert (p.x, p.y, p.z) == pytest.approx((0.0, states[0, 1], -states[0, 2]))
    assert first.twist.twist.linear.z == pytest.approx(-states[0, 5])
    m = _evaluate(tmp_path / "enu", tmp_path / "as_ned", "--frames", "ned")  # the old reading
    assert m["max_depth"] < 0.0 and m["s_e_max_ss"] > 5.0


def _evaluate(bag: Path, out: Path, *extra: str) -> dict:
    rc = evaluate_main([str(bag), "--out", str(out), "--config", str(default_config_path()),
                        "--state-topic", STATE_TOPIC, "--wrench-topic", WRENCH_TOPIC,
                        "--no-figures", *extra])
    assert rc == 0
    return json.loads((out / "metrics.json").read_text())[0]


def test_a_frame_it_cannot_place_stops_it_and_names_the_option(pd_run, tmp_path, capsys):
    """A body frame id that names no convention: exit 2, one line naming the frame id, the
    bag's own topic and --frames; stated with --frames enu, the bag scores as the formulas."""
    states, wrenches = pd_run
    bag = tmp_path / "vehicle_frame"
    write_bag(bag, states, wrenches, "enu", ids=("odom", "auv_body"))
    rc = evaluate_main([str(bag), "--out", str(tmp_path / "out"), "--config",
                        str(default_config_path()), "--state-topic", STATE_TOPIC,
                        "--wrench-topic", WRENCH_TOPIC, "--no-figures"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "'auv_body'" in err and f"topic {STATE_TOPIC}" in err and "--frames ned|enu" in err
    m = _evaluate(bag, tmp_path / "stated", "--frames", "enu")
    assert m["s_e_max_ss"] == pytest.approx(independent_metrics(states, wrenches)["s_e_max_ss"],
                                            rel=1e-6)
