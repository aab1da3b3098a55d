"""Bags: evaluator errors on damaged bags, replay -> recorder round trip (real processes)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from auv_common.events import SIM, line, parse_wrench_wait, wrench_wait
from auv_evaluation.bag import BagContents, read_bag, stalls

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
CONFIG = ROOT / "src" / "auv_bringup" / "config" / "paper_scenario.yaml"


@pytest.fixture(scope="module")
def good_bag(tmp_path_factory) -> Path:
    """A 5 s lockstep FSMC run recorded through run_nodes.sh (on a domain of its own)."""
    from dds_helpers import RUN_NODES, DdsRunner

    tmp = tmp_path_factory.mktemp("bag")
    bag = tmp / "fsmc"
    runner = DdsRunner(tmp / "run")
    try:
        script = runner.start("run_nodes", [RUN_NODES, "--law", "fsmc", "--duration", "5",
                                            "--record", bag])
        assert runner.wait(script, 120) and script.rc == 0, runner.logs()
    finally:
        left = runner.close()
    assert not left, left
    return bag


def _evaluate(bag: Path, out: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "auv-evaluate"), str(bag), "--out", str(out), "--t-ss", "1",
                           "--no-figures"], capture_output=True, text=True, timeout=60)


def test_good_bag_evaluates(good_bag: Path, tmp_path: Path) -> None:
    r = _evaluate(good_bag, tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "fsmc_metrics.json").is_file()


def test_a_single_mcap_file_evaluates_like_its_bag(good_bag: Path, tmp_path: Path) -> None:
    """The .mcap alone (what Foxglove and the mcap tools write) is taken where the bag folder
    is: the same metrics, read indexed (not as a recovery); another file is named."""
    import json

    from auv_evaluation.metrics import METRIC_ARRAYS

    single = tmp_path / "run.mcap"
    shutil.copy(next(good_bag.glob("*.mcap")), single)
    folder, file = tmp_path / "folder", tmp_path / "file"
    assert _evaluate(good_bag, folder).returncode == 0
    r = _evaluate(single, file)
    assert r.returncode == 0, r.stderr
    a = json.loads((folder / "metrics.json").read_text())[0]
    b = json.loads((file / "metrics.json").read_text())[0]
    assert b["law"] == "run" and b["recovered"] is None and b["samples"] == a["samples"]
    for key in METRIC_ARRAYS:
        assert b[key] == a[key], key
    other = tmp_path / "notes.txt"
    other.write_text("not a bag\n")
    _assert_one_line_error(_evaluate(other, tmp_path / "o"),
                           "not a bag (a rosbag2 folder or an .mcap file)")


def _assert_one_line_error(r: subprocess.CompletedProcess, *needles: str) -> None:
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    for n in needles:
        assert n in lines[0], lines[0]


def test_truncated_bag_is_a_clear_error(good_bag: Path, tmp_path: Path) -> None:
    bag = tmp_path / "truncated"
    shutil.copytree(good_bag, bag)
    mcap = next(bag.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    _assert_one_line_error(_evaluate(bag, tmp_path / "out"), str(bag))


def test_corrupt_bag_is_a_clear_error(good_bag: Path, tmp_path: Path) -> None:
    bag = tmp_path / "corrupt"
    shutil.copytree(good_bag, bag)
    mcap = next(bag.glob("*.mcap"))
    data = bytearray(mcap.read_bytes())
    data[-4096:] = os.urandom(4096)  # summary and footer destroyed
    mcap.write_bytes(bytes(data))
    _assert_one_line_error(_evaluate(bag, tmp_path / "out"), str(bag))


@pytest.mark.processes
def test_not_a_bag_is_a_clear_error(tmp_path: Path) -> None:
    _assert_one_line_error(_evaluate(tmp_path / "nothing", tmp_path / "out"), "nothing")


def test_bag_missing_a_topic_is_named(good_bag: Path, tmp_path: Path) -> None:
    bag = tmp_path / "no_wrench"
    store = get_typestore(Stores.ROS2_JAZZY)
    with AnyReader([good_bag], default_typestore=store) as reader:
        writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        conns = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=store)
                 for c in reader.connections if c.topic != "/cmd/wrench"}
        for c, stamp, raw in reader.messages():
            if c.id in conns:
                writer.write(conns[c.id], stamp, raw)
        writer.close()
    _assert_one_line_error(_evaluate(bag, tmp_path / "out"), "/cmd/wrench")


@pytest.mark.parametrize("source", ["folder", "mcap file"])
def test_replay_to_recorder_round_trip_keeps_every_message(good_bag: Path, tmp_path: Path,
                                                          runner, source: str) -> None:
    copy = tmp_path / "copy"
    played = good_bag
    if source == "mcap file":
        played = tmp_path / "run.mcap"
        shutil.copy(next(good_bag.glob("*.mcap")), played)
    rec = runner.start("recorder", [BIN / "recorder", "--out", copy, "--ros-args",
                                    "--params-file", CONFIG])
    rep = runner.start("replay", [BIN / "auv-replay", played, "--rate", "1",
                                  "--wait-subscribers", "1"])
    assert runner.wait(rep, 60) and rep.rc == 0, runner.logs()
    assert runner.wait(rec, 30) and rec.rc == 0, runner.logs()  # ends after the replayed "done"
    from auv_common.ros_io import NOT_REPLAYED
    from dds_helpers import read_mcap, stamp_ns

    a, b = read_bag(good_bag), read_bag(copy)
    # the copy's recorder and the replay add their own /diagnostics to the replayed ones:
    # every replayed status is in the copy, the others are theirs
    diagnostics = "/diagnostics"
    assert a.counts.get(diagnostics, 0) > 0
    statuses = {}
    for name, bag_dir in (("a", good_bag), ("b", copy)):
        statuses[name] = sorted((stamp_ns(m), s.name, s.message)
                                for _, m in read_mcap(bag_dir)[diagnostics] for s in m.status)
    extra = list(statuses["b"])
    for item in statuses["a"]:
        extra.remove(item)  # ValueError: a replayed status missing from the copy
    assert extra and {name for _, name, _ in extra} == {"recorder", "auv_replay"}, extra
    # not replayed (the copy's /parameter_events are the replay node's own declarations)
    skip = {diagnostics: 0, **dict.fromkeys(NOT_REPLAYED, 0)}
    assert {**b.counts, **skip} == {**a.counts, **skip}
    for topic in a.rows:
        assert b.rows[topic] == a.rows[topic], topic
    assert b.status == a.status


def test_replay_rejects_unknown_topic(good_bag: Path, runner) -> None:
    r = subprocess.run([str(BIN / "auv-replay"), str(good_bag), "--topics", "/not/recorded"],
                       env=dict(os.environ, ROS_DOMAIN_ID=str(runner.domain)),
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert "/not/recorded" in r.stderr


def _rosbags_contents(bag: Path):
    """Every message decoded by rosbags itself: the reference for the fast CDR path."""
    from auv_evaluation.bag import BagContents

    ref = BagContents(bag)
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, rx, raw in reader.messages():
            ref.add(conn.topic, rx, reader.deserialize(raw, conn.msgtype))
    return ref


def test_fast_cdr_decoding_equals_rosbags(good_bag: Path) -> None:
    from auv_evaluation.bag import ACTUATED, EXTRACT

    fast, ref = read_bag(good_bag), _rosbags_contents(good_bag)
    assert fast.counts == ref.counts
    assert fast.state_receipts == ref.state_receipts
    for topic in set(EXTRACT) - set(ACTUATED):  # the paper vehicle's bag
        assert len(fast.rows[topic]) > 400, topic
        assert fast.rows[topic] == ref.rows[topic], topic  # bit for bit


def test_messages_with_another_layout_fall_back_to_rosbags(good_bag: Path, tmp_path: Path) -> None:
    """Frame ids of another length in the middle of a topic: decoded one by one, still right."""
    store = get_typestore(Stores.ROS2_JAZZY)
    out = tmp_path / "mixed"
    with AnyReader([good_bag], default_typestore=store) as reader, \
            Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {c.topic: writer.add_connection(c.topic, c.msgtype, typestore=store)
                 for c in reader.connections}
        for i, (conn, rx, raw) in enumerate(reader.messages()):
            if conn.topic == "/auv/state" and i % 7 == 0:
                msg = reader.deserialize(raw, conn.msgtype)
                msg.header.frame_id = "a_much_longer_world_frame_name_ned"
                raw = store.serialize_cdr(msg, conn.msgtype)
            writer.write(conns[conn.topic], rx, raw)
    fast, ref = read_bag(out), _rosbags_contents(out)
    assert fast.rows["/auv/state"] == ref.rows["/auv/state"]
    assert fast.counts == ref.counts


@pytest.mark.processes
def test_recorder_rejects_an_unknown_wait_for_topic(tmp_path: Path) -> None:
    r = subprocess.run([str(BIN / "recorder"), "--out", str(tmp_path / "bag"), "--wait-for",
                        "/not/a/topic"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "--wait-for /not/a/topic" in r.stderr, r.stderr
    assert not (tmp_path / "bag").exists()


def _receipts(rx_s: list[float], dt_ns: int = 10_000_000) -> list[tuple[int, int]]:
    return [(int(rx * 1e9), k * dt_ns) for k, rx in enumerate(rx_s)]


def test_stalls_from_receipts_and_from_the_sims_own_account():
    """A wait shows in the recorder's receipt times; a wait the sim reported is taken from its
    account, which a recorder stalled at the same time (docs/reliability.md #19) cannot shift."""
    c = BagContents(Path("synthetic"))
    # states 0..5 every 10 ms, then the recorder stalls 1.5 s before state 6, and later the
    # recorder sees state 9 only 0.6 s after state 8 (below the threshold) although the sim
    # itself waited 2.2 s for the wrench of state 8 (the recorder had been late before it)
    rx = [0.00, 0.01, 0.02, 0.03, 0.04, 0.05, 1.55, 1.56, 1.57, 2.17, 2.18]
    c.state_receipts = _receipts(rx)
    assert stalls(c) == [(0.05, 1.5)]
    c.events = ["sim_node: wrench timeout at t_ns=80000000",
                "sim_node: wrench wait at t_ns=80000000 ended after 2.200 s"]
    assert stalls(c) == [(0.05, 1.5), (0.08, 2.2)]
    # the sim's account replaces the receipt-based figure at the same step, and a short wait
    # it reported stays below the threshold
    c.events = ["sim_node: wrench wait at t_ns=50000000 ended after 1.800 s",
                "sim_node: wrench wait at t_ns=90000000 ended after 0.700 s"]
    assert stalls(c) == [(0.05, 1.8)]
    # re-published states repeat a stamp: the first receipt counts
    c.state_receipts = _receipts(rx[:6]) + [(int(1.0e9), 50_000_000), (int(1.2e9), 60_000_000)]
    c.events = []
    assert stalls(c) == [(0.05, 1.15)]
    # what the sim writes is what the evaluator reads: the sim publishes wrench_wait's line
    # as it is (before, it lacked the prefix the parser needs: parse(wrench_wait(x)) was None)
    assert wrench_wait(80_000_000, 2.2) == \
        "sim_node: wrench wait at t_ns=80000000 ended after 2.200 s"
    assert parse_wrench_wait(wrench_wait(80_000_000, 2.2)) == (80_000_000, 2.2)
    assert wrench_wait(1, 0.5).startswith(line(SIM, ""))
    assert parse_wrench_wait("sim_node: wrench timeout at t_ns=80000000") is None
