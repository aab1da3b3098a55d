"""One suite run written both ways: as the suite records it (NED / FRD: world_ned ->
base_link_frd) and as a REP-103 stack would (ENU / FLU: odom -> base_link; position,
attitude, twist and wrench converted here by rotation matrices, not by auv_common.frames).
auv-evaluate and auv-replay read the frame ids and must make the two one run.

The run is the suite's own closed loop (auv_evaluation.closed_loop, the cores the nodes
wrap), its messages built by auv_common.ros_io and serialized by rclpy, so the NED bag holds
the bytes the nodes publish (README: DDS and in-process runs agree to machine precision)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation

from auv_common.config import ConfigError, default_config_path, load_params_file
from auv_evaluation.bag import BagContents, read_bag
from auv_evaluation.evaluate import main as evaluate_main

STATE, WRENCH, STATUS = "/auv/state", "/cmd/wrench", "/sim/status"
P = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # ENU <-> NED, self-inverse
D = np.diag([1.0, -1.0, -1.0])  # FLU <-> FRD, self-inverse
DURATION, T_SS = 30.0, 20.0  # s: long enough to converge; short, as rclpy serializes slowly
ODOMETRY, WRENCH_STAMPED = "nav_msgs/msg/Odometry", "geometry_msgs/msg/WrenchStamped"
BIN = Path(sys.executable).parent
CONFIG = default_config_path()
pytestmark = pytest.mark.xdist_group("frames_on_read")  # one worker builds the bags once


def write_suite_bag(path: Path, duration: float) -> None:
    """An SMC run of the paper's scenario as the suite's nodes publish it, every stamp with
    /clock, state, the five guidance topics, wrench and gains, then status 'done'."""
    from rclpy.serialization import serialize_message

    from auv_common import ros_io
    from auv_evaluation.closed_loop import run_closed_loop

    cfg = load_params_file(CONFIG)
    cols = {k: v.tolist() for k, v in run_closed_loop(cfg, "smc", duration).items()}
    dt_ns = round(float(cfg["sim.dt"]) * 1e9)
    store = get_typestore(Stores.ROS2_JAZZY)
    names = {topic: f"{t.__module__.split('.')[0]}/msg/{t.__name__}"
             for topic, t in ros_io.SUITE_TOPICS.items()}
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {}

        def write(topic: str, rx: int, msg) -> None:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, names[topic], typestore=store)
            writer.write(conns[topic], rx, serialize_message(msg))

        rx0 = 1_700_000_000_000_000_000
        for k in range(len(cols["t"])):
            t_ns, r = k * dt_ns, {name: col[k] for name, col in cols.items()}
            g = SimpleNamespace(sigma=r["nu_e"] - r["nu_los"], **r)  # smc: no compensation
            msgs = [(ros_io.TOPIC_CLOCK, ros_io.clock_msg(t_ns)),
                    (STATE, ros_io.state_msg(t_ns, [r[c] for c in ("x", "z", "theta", "u", "w",
                                                                   "q")])),
                    *ros_io.guidance_msgs(t_ns, g).items(),
                    (WRENCH, ros_io.wrench_msg(t_ns, r["tau_u"], r["tau_q"])),
                    (ros_io.TOPIC_GAINS, ros_io.gains_msg(t_ns, r["kappa_u"], r["kappa_q"],
                                                          r["sat_u"] > 0, r["sat_q"] > 0))]
            for i, (topic, msg) in enumerate(msgs):
                write(topic, rx0 + t_ns + 1000 * i, msg)
        write(STATUS, rx0 + len(cols["t"]) * dt_ns, ros_io.String(data="done"))


def enu_attitudes(quats_xyzw: np.ndarray) -> np.ndarray:
    """NED / FRD attitudes (rows x, y, z, w) as ENU / FLU: R_enu_flu = P R_ned_frd D."""
    return Rotation.from_matrix(P @ Rotation.from_quat(quats_xyzw).as_matrix() @ D).as_quat()


def odometry_to_enu(m, q_enu, world_id: str = "odom", body_id: str = "base_link") -> None:
    """An Odometry of NED / FRD as ENU / FLU in place (its attitude: ``q_enu``)."""
    p, o, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    p.x, p.y, p.z = map(float, P @ [p.x, p.y, p.z])
    o.x, o.y, o.z, o.w = map(float, q_enu)
    for v in (tw.linear, tw.angular):
        v.x, v.y, v.z = map(float, D @ [v.x, v.y, v.z])
    m.header.frame_id, m.child_frame_id = world_id, body_id


def wrench_to_flu(m, body_id: str = "base_link") -> None:
    for v in (m.wrench.force, m.wrench.torque):
        v.x, v.y, v.z = map(float, D @ [v.x, v.y, v.z])
    m.header.frame_id = body_id


def enu_copy(src: Path, dst: Path, every: int = 1, state_ids=("odom", "base_link"),
             wrench_id: str = "base_link") -> None:
    """``src`` with every ``every``-th state and wrench in ENU / FLU (frame ids given),
    every other message as it was."""
    store = get_typestore(Stores.ROS2_JAZZY)
    seen: dict[str, int] = {}
    with AnyReader([src], default_typestore=store) as reader, \
            Writer(dst, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=store)
                 for c in reader.connections}
        out = []  # (connection, receive time, raw, the message to convert or None)
        for conn, rx, raw in reader.messages():
            i = seen[conn.topic] = seen.get(conn.topic, -1) + 1
            convert = conn.topic in (STATE, WRENCH) and i % every == 0
            out.append((conn, rx, raw, reader.deserialize(raw, conn.msgtype) if convert
                        else None))
        states = [m for c, _, _, m in out if c.topic == STATE and m is not None]
        quats = enu_attitudes(np.array([[m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                                         m.pose.pose.orientation.z, m.pose.pose.orientation.w]
                                        for m in states]))
        for m, q in zip(states, quats):
            odometry_to_enu(m, q, *state_ids)
        for conn, rx, raw, m in out:
            if m is not None:
                if conn.topic == WRENCH:
                    wrench_to_flu(m, wrench_id)
                raw = store.serialize_cdr(m, conn.msgtype)
            writer.write(conns[conn.id], rx, raw)


@pytest.fixture(scope="module")
def bags(tmp_path_factory) -> SimpleNamespace:
    tmp = tmp_path_factory.mktemp("frames")
    out = SimpleNamespace(ned=tmp / "ned", enu=tmp / "enu", mixed=tmp / "mixed")
    write_suite_bag(out.ned, DURATION)
    enu_copy(out.ned, out.enu)
    enu_copy(out.ned, out.mixed, every=3)  # frame ids change inside a topic
    return out


def _evaluate(bag: Path, out: Path, *extra: str) -> dict:
    rc = evaluate_main([str(bag), "--out", str(out), "--config", str(CONFIG), "--t-ss",
                        str(T_SS), "--no-figures", *extra])
    assert rc == 0
    return json.loads((out / "metrics.json").read_text())[0]


def _numbers(m: dict, prefix: str = "") -> dict[str, float]:
    """Every number of a metrics dict (nested ones included), by its dotted key."""
    out: dict[str, float] = {}
    for k, v in m.items():
        if isinstance(v, dict):
            out.update(_numbers(v, f"{prefix}{k}."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[prefix + k] = float(v)
    return out


@pytest.fixture(scope="module")
def ned_metrics(bags, tmp_path_factory) -> dict:
    return _evaluate(bags.ned, tmp_path_factory.mktemp("ned_metrics"))


def test_one_run_in_ned_and_in_enu_scores_the_same(bags, ned_metrics, tmp_path):
    ned = ned_metrics
    enu = _evaluate(bags.enu, tmp_path / "enu")
    assert ned["s_e_max_ss"] < 0.05 and 7.5 < ned["min_depth"] < 7.7  # the paper's run
    assert ned["nearest"]["s_e_max_ss"] < 0.05  # the one the positions decide
    a, b = _numbers(ned), _numbers(enu)
    assert a.keys() == b.keys() and len(a) > 20
    for key, want in a.items():
        assert b[key] == pytest.approx(want, rel=1e-9, abs=1e-9), key
    # able to fail: read as NED (what auv-evaluate did before it read frame ids), the ENU
    # copy's depths are negative and its vehicle is metres off the path
    wrong = _evaluate(bags.enu, tmp_path / "as_ned", "--frames", "ned")
    assert wrong["min_depth"] < -7.5 and wrong["nearest"]["s_e_max_ss"] > 1.0


def test_the_enu_copy_holds_other_numbers(bags):
    """What the reader has to convert: raw ENU values differ from the NED ones."""
    store = get_typestore(Stores.ROS2_JAZZY)

    def first(bag: Path, topic: str):
        with AnyReader([bag], default_typestore=store) as reader:
            conn = next(c for c in reader.connections if c.topic == topic)
            return reader.deserialize(next(reader.messages(connections=[conn]))[2],
                                      conn.msgtype)

    n, e = first(bags.ned, STATE), first(bags.enu, STATE)
    pn, pe = n.pose.pose.position, e.pose.pose.position
    assert pn.z > 5.0 and pe.z == -pn.z and pe.y == pn.x and pe.x == pn.y == 0.0
    assert (n.header.frame_id, e.header.frame_id) == ("world_ned", "odom")
    assert e.pose.pose.orientation.z != pytest.approx(n.pose.pose.orientation.z, abs=0.1)
    wn, we = first(bags.ned, WRENCH), first(bags.enu, WRENCH)
    assert wn.wrench.torque.y != 0.0 and we.wrench.torque.y == -wn.wrench.torque.y


def _per_message(bag: Path) -> BagContents:
    """Every message decoded by rosbags and added one by one (no fast path)."""
    ref = BagContents(bag)
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, rx, raw in reader.messages():
            ref.add(conn.topic, rx, reader.deserialize(raw, conn.msgtype))
    return ref


def test_fast_path_and_rosbags_convert_alike(bags):
    """The ENU bag read on the fast CDR path (frames classified once per block) equals the
    one decoded message by message, bit for bit, and both equal the NED bag to round-off; a
    topic whose frame ids change message by message (every third one ENU) too."""
    ned, enu = read_bag(bags.ned), read_bag(bags.enu)
    ref = _per_message(bags.enu)
    for topic in (STATE, WRENCH):
        assert enu.rows[topic] == ref.rows[topic], topic
        assert enu.rows[topic].keys() == ned.rows[topic].keys()
        for stamp, want in ned.rows[topic].items():
            assert enu.rows[topic][stamp] == pytest.approx(want, rel=1e-12, abs=1e-12)
    assert enu.rows[STATE] != ned.rows[STATE]  # converted, not copied: round-off shows
    mixed = read_bag(bags.mixed)
    for topic in (STATE, WRENCH):
        for stamp, want in ned.rows[topic].items():
            assert mixed.rows[topic][stamp] == pytest.approx(want, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("ids, wrench_id, named", [
    (("odom", "hull"), "base_link", ["'hull'", "child_frame_id", f"topic {STATE}"]),
    (("odom", "base_link"), "", ["'' (empty)", "header.frame_id", f"topic {WRENCH}"]),
])
def test_a_frame_it_cannot_place_is_exit_2_naming_it(bags, ned_metrics, tmp_path, capsys, ids,
                                                     wrench_id, named):
    bag = tmp_path / "unplaced"
    enu_copy(bags.ned, bag, state_ids=ids, wrench_id=wrench_id)
    rc = evaluate_main([str(bag), "--out", str(tmp_path / "out"), "--no-figures"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    for text in [*named, "--frames ned|enu", str(bag)]:
        assert text in err, (text, err)
    # stated, it is the run again
    m = _evaluate(bag, tmp_path / "stated", "--frames", "enu")
    assert m["min_depth"] == pytest.approx(ned_metrics["min_depth"], rel=1e-12)
    assert m["nearest"]["s_e_max_ss"] == pytest.approx(ned_metrics["nearest"]["s_e_max_ss"],
                                                       rel=1e-9)


def test_replay_sends_the_enu_bag_as_the_ned_one(bags):
    """What auv-replay publishes for each message of the ENU copy decodes to the NED bag's
    message, suite frame ids included; the NED bag's go out as recorded, byte for byte."""
    from auv_bag_tools.replay import FRAME_FIELDS, ToNed

    store = get_typestore(Stores.ROS2_JAZZY)
    to_ned = ToNed(store)

    def messages(bag: Path):
        with AnyReader([bag], default_typestore=store) as reader:
            return [(c.topic, c.msgtype, bytes(raw)) for c, _, raw in reader.messages()]

    ned, enu = messages(bags.ned), messages(bags.enu)
    assert len(ned) == len(enu)
    converted = 0
    for (topic, msgtype, raw_n), (_, _, raw_e) in zip(ned, enu):
        if msgtype not in FRAME_FIELDS:
            continue
        assert to_ned(topic, msgtype, raw_n) == raw_n
        sent = to_ned(topic, msgtype, raw_e)
        assert sent != raw_e
        got, want = (store.deserialize_cdr(r, msgtype) for r in (sent, raw_n))
        assert got.header == want.header
        if msgtype == ODOMETRY:
            assert got.child_frame_id == want.child_frame_id == "base_link_frd"
            for a, b in ((got.pose.pose.position, want.pose.pose.position),
                         (got.twist.twist.linear, want.twist.twist.linear),
                         (got.twist.twist.angular, want.twist.twist.angular)):
                assert (a.x, a.y, a.z) == (b.x, b.y, b.z)  # swaps and signs only: exact
            o, p = got.pose.pose.orientation, want.pose.pose.orientation
            assert (o.x, o.y, o.z, o.w) == pytest.approx((p.x, p.y, p.z, p.w), abs=1e-15)
        else:
            assert got.wrench == want.wrench
        converted += 1
    assert converted == 2 * (round(DURATION * 100) + 1)


def test_replay_refuses_a_frame_it_cannot_place(bags, tmp_path):
    from auv_bag_tools.replay import ToNed

    bag = tmp_path / "unplaced"
    enu_copy(bags.ned, bag, state_ids=("odom", "hull"))
    store = get_typestore(Stores.ROS2_JAZZY)
    with AnyReader([bag], default_typestore=store) as reader:
        conn = next(c for c in reader.connections if c.topic == STATE)
        raw = bytes(next(reader.messages(connections=[conn]))[2])
    with pytest.raises(ConfigError) as exc:
        ToNed(store).plan(STATE, ODOMETRY, raw)
    assert all(t in str(exc.value) for t in ("'hull'", STATE, "--frames ned|enu"))
    assert ToNed(store, "enu").plan(STATE, ODOMETRY, raw) == ("enu", "enu")


def test_replay_of_the_enu_bag_records_as_the_ned_one(bags, runner, tmp_path):
    """auv-replay of a short ENU copy, recorded by the suite's recorder: what the recorder
    got reads as the NED bag does (the round trip test_bags.py makes with a suite bag)."""
    short_ned, short_enu, copy = tmp_path / "ned", tmp_path / "enu", tmp_path / "copy"
    write_suite_bag(short_ned, 3.0)
    enu_copy(short_ned, short_enu)
    rec = runner.start("recorder", [BIN / "recorder", "--out", copy, "--ros-args",
                                    "--params-file", CONFIG])
    rep = runner.start("replay", [BIN / "auv-replay", short_enu, "--rate", "1",
                                  "--wait-subscribers", "1"])
    assert runner.wait(rep, 60) and rep.rc == 0, runner.logs()
    assert runner.wait(rec, 30) and rec.rc == 0, runner.logs()  # ends after the replayed "done"
    a, b = read_bag(short_ned), read_bag(copy)
    assert {t: b.counts.get(t) for t in a.counts} == a.counts  # (the nodes' own topics aside)
    for topic in a.rows:
        assert b.rows[topic].keys() == a.rows[topic].keys(), topic
        for stamp, want in a.rows[topic].items():
            assert b.rows[topic][stamp] == pytest.approx(want, rel=1e-12, abs=1e-12), topic
    with AnyReader([copy], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conn = next(c for c in reader.connections if c.topic == STATE)
        m = reader.deserialize(next(reader.messages(connections=[conn]))[2], conn.msgtype)
    assert (m.header.frame_id, m.child_frame_id) == ("world_ned", "base_link_frd")
    assert not math.isnan(m.pose.pose.position.z) and m.pose.pose.position.z > 5.0
