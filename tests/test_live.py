"""Live view (auv_live): the Foxglove WebSocket protocol against a live lockstep run, and the
scene topics in the bag of the same run.

The client here is written from the protocol's specification (foxglove/ws-protocol
docs/spec.md): WebSocket subprotocol, JSON ``serverInfo`` / ``advertise`` / ``subscribe``,
binary Message Data frames ``0x01 | uint32 subscription id | uint64 log time | payload``
(little-endian). It shares no code with the bridge. Payloads are decoded with rosbags, the
bag with mcap + mcap_ros2, and the path checked against eq. (30) written out here.
"""

from __future__ import annotations

import asyncio
import json
import math
import re
import socket
import struct
import sys
import threading
from pathlib import Path

import pytest
import websockets
from mcap.reader import make_reader
from rosbags.typesys import Stores, get_typestore

from auv_common.config import default_config_path, load_params_file, node_config
from auv_live.params import SCHEMA_WITH_LIVE
from dds_helpers import (
    PYTHON,
    SCENE_TOPICS,
    STATE_TOPIC,
    DdsRunner,
    logged_resends,
    mcap_file,
    odom_state,
    read_mcap,
    recorder_args,
    stamp_ns,
)

# foxglove-sdk's current subprotocol first, the spec's v1 name as the fallback
SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")
URL_RE = re.compile(r"live view: (ws://[\d.]+:\d+)")
TIMEOUT = 120.0  # s, failure bound only: every wait below ends on an observed event
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from bench.live import LAYOUT, layout_topics  # noqa: E402  (the layout's topics, shared)

pytestmark = pytest.mark.processes  # every test here starts nodes or scripts


def test_layout_shows_suite_topics_in_world_ned() -> None:
    from auv_common.ros_io import SUITE_TOPICS

    doc = json.loads(LAYOUT.read_text())
    assert doc["configById"]["3D!auvscene"]["followTf"] == "world_ned"
    assert {"/scene/path", "/scene/markers", "/scene/errors", "/cmd/wrench",
            "/controller/gains"} <= set(layout_topics()) <= set(SUITE_TOPICS)


def live_params(**over) -> dict:
    return {"live.port": 0, **over}  # any free port: the bridge logs the URL


def start_bridge(runner: DdsRunner, params: dict) -> tuple[object, str]:
    bridge = runner.node("live_bridge", params)
    assert runner.wait_for_text(bridge, "live view: ws://", 60.0), runner.logs()
    return bridge, URL_RE.search(bridge.stderr() + bridge.stdout()).group(1)


class Client:
    """A Foxglove WebSocket client on its own thread and event loop.

    ``subscribe(topics)`` connects, reads serverInfo and the advertisements, and subscribes;
    with ``read=False`` it then never reads again (the loop is parked), like a client that
    froze. Message Data frames are kept as (subscription id, log time, payload).
    """

    def __init__(self, url: str, read: bool = True) -> None:
        self.url, self.read = url, read
        self.server_info: dict = {}
        self.channels: dict[str, dict] = {}  # topic -> advertised channel
        self.frames: list[tuple[int, int, bytes]] = []
        self.subprotocol: str | None = None
        self.error: BaseException | None = None
        self._subscribed = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def subscribe(self, topics, expect: int, timeout: float = 60.0) -> dict[str, int]:
        """Subscribe to ``topics`` once ``expect`` channels are advertised: topic -> sub id."""
        self._want, self._expect = list(topics), expect
        self._thread = threading.Thread(target=lambda: asyncio.run(self._main()), daemon=True)
        self._thread.start()
        assert self._subscribed.wait(timeout) or self.error, "no advertisement in time"
        if self.error:
            raise self.error
        return self.sub_ids

    async def _main(self) -> None:
        try:
            sock = socket.create_connection(re.match(r"ws://(.+):(\d+)", self.url).groups())
            if not self.read:  # a small receive buffer: the server's queue fills quickly
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            async with websockets.connect(self.url, sock=sock, subprotocols=list(SUBPROTOCOLS),
                                          max_size=None, max_queue=4 if not self.read else None,
                                          ping_interval=None) as ws:
                self.subprotocol = ws.subprotocol
                self.server_info = json.loads(await ws.recv())
                while len(self.channels) < self._expect:
                    msg = json.loads(await ws.recv())
                    if msg.get("op") == "advertise":
                        self.channels.update({c["topic"]: c for c in msg["channels"]})
                self.sub_ids = {t: i + 1 for i, t in enumerate(self._want)}
                await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                    {"id": i, "channelId": self.channels[t]["id"]}
                    for t, i in self.sub_ids.items()]}))
                self._subscribed.set()
                if not self.read:
                    while not self._stop.is_set():  # parked: nobody reads the socket
                        self._stop.wait(0.05)
                    return
                while not self._stop.is_set():
                    try:
                        frame = await asyncio.wait_for(ws.recv(), 0.1)
                    except TimeoutError:
                        continue
                    if isinstance(frame, bytes) and frame[0] == 0x01:
                        sub_id, log_time = struct.unpack_from("<IQ", frame, 1)
                        self.frames.append((sub_id, log_time, frame[13:]))
        except BaseException as exc:  # noqa: BLE001 - reported to the test thread
            self.error = exc
            self._subscribed.set()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(10.0)


def lockstep(runner: DdsRunner, params: dict, extra_subscribers: int, timeout: float = TIMEOUT):
    """Guidance, controller and sim; the sim starts once every /auv/state reader matched."""
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 2 + extra_subscribers})
    assert runner.wait(sim, timeout), f"sim did not finish\n{runner.logs()}"
    assert sim.rc == 0, f"sim exited {sim.rc}\n{runner.logs()}"
    return gui, ctl, sim


def loop_wall(sim) -> float:
    """The sim's own loop time: its 'starting' to its 'scenario done' log line (wall s)."""
    t0, t1 = sim.log_time("subscribers matched; starting"), sim.log_time("scenario done")
    assert t0 is not None and t1 is not None, sim.stderr()[-2000:]
    return t1 - t0


def bag_raw(bag, topic: str) -> list[bytes]:
    with open(mcap_file(bag), "rb") as f:
        reader = make_reader(f)
        return [m.data for _s, _c, m in reader.iter_messages(topics=[topic])]


def bag_schemas(bag) -> dict[str, tuple[str, str, str]]:
    """topic -> (schema name, schema encoding, schema text) as the recorder wrote them."""
    with open(mcap_file(bag), "rb") as f:
        summary = make_reader(f).get_summary()
    return {c.topic: (summary.schemas[c.schema_id].name, summary.schemas[c.schema_id].encoding,
                      summary.schemas[c.schema_id].data.decode())
            for c in summary.channels.values()}


# ------------------------------------------------------------------ the live run


def tanh_path(cfg: dict, s: float) -> tuple[float, float, float]:
    """Eq. (30): x_F = s, z_F = z0 [1 + a tanh((s - s_c)/w)]; tangent elevation
    nu_F = atan2(-z'_F, x'_F), z down (docs/paper_notes.md)."""
    z0, a, s_c, w = (cfg[f"path.tanh.{k}"] for k in ("z0", "a", "s_c", "width"))
    th = math.tanh((s - s_c) / w)
    return s, z0 * (1.0 + a * th), math.atan2(-z0 * a * (1.0 - th * th) / w, 1.0)


def pitch(q) -> float:
    assert abs(q.x) < 1e-12 and abs(q.z) < 1e-12
    return 2.0 * math.atan2(q.y, q.w)


def frames_until_stamp(client: Client, sub: int, stamp_ns: int, runner: DdsRunner
                       ) -> list[bytes]:
    """The client's payloads on ``sub`` once the one stamped ``stamp_ns`` came through last."""
    from auv_common.ros_io import cdr_header_stamp_ns

    got: list[bytes] = []
    for _ in range(int(TIMEOUT / 0.05)):
        got = [p for s, _t, p in client.frames if s == sub]
        if got and cdr_header_stamp_ns(got[-1]) == stamp_ns:
            return got
        threading.Event().wait(0.05)
    raise AssertionError(f"client got {len(got)} frames, none stamped {stamp_ns} last\n"
                         f"{runner.logs()}")


def frames_until_last_state(client: Client, sub: int, bag, runner: DdsRunner
                            ) -> tuple[list[bytes], list[bytes]]:
    """The bag's /auv/state payloads, and the client's once the bag's last state came through."""
    from auv_common.ros_io import cdr_header_stamp_ns

    states = bag_raw(bag, STATE_TOPIC)
    return states, frames_until_stamp(client, sub, cdr_header_stamp_ns(states[-1]), runner)


def test_live_view_of_a_lockstep_run(runner: DdsRunner, tmp_path) -> None:
    duration = 3.0
    cfg = load_params_file(default_config_path(), {"scenario.duration": duration})
    cfg.update(node_config(default_config_path(), "scene_node", ("scene",), SCHEMA_WITH_LIVE))
    params = live_params(**{"scenario.duration": duration, "live.max_rate": 0.0})  # no cap
    bag = tmp_path / "bag"
    rec = runner.node("recorder", params, pre_args=recorder_args(bag, SCENE_TOPICS))
    scene = runner.node("scene_node", params)
    bridge, url = start_bridge(runner, params)
    client = Client(url)
    store = get_typestore(Stores.ROS2_JAZZY)
    try:
        from auv_common.ros_io import SUITE_TOPICS
        sub = client.subscribe([STATE_TOPIC], expect=len(SUITE_TOPICS))[STATE_TOPIC]
        # recorder, scene_node and (once the client's subscription reached it) the bridge
        _gui, _ctl, sim = lockstep(runner, params, extra_subscribers=3)
        assert runner.wait(rec, 30.0) and rec.rc == 0, runner.logs()
        states, got = frames_until_last_state(client, sub, bag, runner)
    finally:
        client.close()
    assert client.error is None, client.error
    assert bridge.running and scene.running, runner.logs()

    # protocol: subprotocol, serverInfo, one cdr channel per suite topic with its ros2msg schema
    assert client.subprotocol in SUBPROTOCOLS
    assert client.server_info.get("op") == "serverInfo", client.server_info
    assert set(client.channels) == set(SUITE_TOPICS)
    schemas = bag_schemas(bag)
    assert set(SCENE_TOPICS) <= set(schemas), sorted(schemas)
    for topic, ch in client.channels.items():
        assert ch["encoding"] == "cdr", ch
        assert ch["schemaEncoding"] == "ros2msg", ch
        assert (ch["schemaName"], "ros2msg", ch["schema"]) == schemas[topic], topic
        assert "MSG: std_msgs/Header" in ch["schema"] or "Header" not in ch["schema"], topic

    # the frames are the recorder's bytes: same states, stamps and order, not re-serialised
    assert len({s for s, _t, _p in client.frames}) == 1
    assert got == states, (len(got), len(states))
    decoded = [store.deserialize_cdr(p, "nav_msgs/msg/Odometry") for p in got]
    in_bag = read_mcap(bag)[STATE_TOPIC]
    assert [stamp_ns(m) for m in decoded] == [stamp_ns(m) for _t, m in in_bag]
    assert [odom_state(m) for m in decoded] == [odom_state(m) for _t, m in in_bag]
    # every step once; more only as the re-sends of the first state the sim logged (#21, #27)
    n = round(duration / cfg["sim.dt"]) + 1
    stamps = [stamp_ns(m) for m in decoded]
    assert sorted(set(stamps)) == [k * round(cfg["sim.dt"] * 1e9) for k in range(n)]
    extra = len(stamps) - n
    assert extra == stamps.count(0) - 1 and extra <= logged_resends(sim.stderr()), (
        extra, sim.stderr())
    log_times = [t for s, t, _p in client.frames]
    assert log_times == sorted(log_times) and log_times[0] > 1e18  # ns since the epoch

    check_scene(cfg, read_mcap(bag))


def check_scene(cfg: dict, contents: dict) -> None:
    """The scene topics of the bag against eq. (30), the states and the guidance outputs."""
    paths = contents["/scene/path"]
    assert len(paths) == 1  # once per run
    path = paths[0][1]
    assert path.header.frame_id == "world_ned"
    step = cfg["scene.path_step"]
    xs = [p.pose.position.x for p in path.poses]
    s0, U_d, duration = cfg["guidance.s0"], cfg["guidance.U_d"], cfg["scenario.duration"]
    assert xs[0] == pytest.approx(s0) and xs[-1] >= s0 + U_d * duration  # covers the run
    assert all(b - a == pytest.approx(step, abs=1e-9) for a, b in zip(xs, xs[1:]))
    for pose in path.poses:
        x_F, z_F, nu_F = tanh_path(cfg, pose.pose.position.x)
        assert pose.header.frame_id == "world_ned"
        assert pose.pose.position.z == pytest.approx(z_F, abs=1e-9)
        assert pose.pose.position.y == 0.0
        assert pitch(pose.pose.orientation) == pytest.approx(nu_F, abs=1e-9)

    by_stamp = {t: {stamp_ns(m): m for _r, m in contents[t]}
                for t in ("/auv/state", "/guidance/virtual_target", "/guidance/frenet_error")}
    markers = contents["/scene/markers"]
    period = round(1e9 / cfg["scene.rate"])
    stamps = [stamp_ns(m.markers[0]) for _r, m in markers]
    last_state = max(by_stamp["/auv/state"])
    assert stamps == list(range(0, last_state + 1, period))  # the scene rate in sim time
    half_L = 0.5 * cfg["scene.hull_length"]
    delta_z = cfg["guidance.delta_z"]
    for _r, array in markers:
        vehicle, target, los, aim = array.markers
        t = stamp_ns(vehicle)
        x, z, theta, u, w, _q = odom_state(by_stamp["/auv/state"][t])
        vt = by_stamp["/guidance/virtual_target"][t].point
        fe = by_stamp["/guidance/frenet_error"][t].point
        assert {m.header.frame_id for m in array.markers} == {"world_ned"}
        assert (vehicle.pose.position.x, vehicle.pose.position.z) == (x, z)
        assert vehicle.scale.z == cfg["scene.hull_length"]
        # the cylinder's axis (its z) along the body x axis (cos theta, 0, -sin theta)
        assert pitch(vehicle.pose.orientation) == pytest.approx(theta + math.pi / 2, abs=1e-12)
        assert (target.pose.position.x, target.pose.position.z) == (vt.x, vt.z)
        (p0, p1) = los.points
        assert (p0.x, p0.z) == (x, z) and (p1.x, p1.z) == (aim.pose.position.x,
                                                           aim.pose.position.z)
        # the aim point lies on the path tangent at P_F, x_e + delta_z ahead (eqs. 9, 11)
        _x, _z, nu_F = tanh_path(cfg, vt.y)
        tx, tz = math.cos(nu_F), -math.sin(nu_F)
        ax, az = p1.x - vt.x, p1.z - vt.z
        assert ax * tz - az * tx == pytest.approx(0.0, abs=1e-9)
        assert ax * tx + az * tz == pytest.approx(fe.x + delta_z, abs=1e-9)
        assert half_L > 0
    errors = {stamp_ns(m): m.vector for _r, m in contents["/scene/errors"]}
    assert sorted(errors) == stamps
    for t, v in errors.items():
        fe = by_stamp["/guidance/frenet_error"][t].point
        _x, _z, _th, u, w, _q = odom_state(by_stamp["/auv/state"][t])
        assert v.x == pytest.approx(math.hypot(fe.x, fe.z), abs=1e-9)  # s_e
        assert v.y == pytest.approx(fe.y, abs=1e-12)  # nu_e
        assert v.z == pytest.approx(math.hypot(u, w) - cfg["guidance.U_d"], abs=1e-12)


# ------------------------------------------------------------------ the rate cap


def test_rate_cap_spacing_newest_kept_and_exemptions() -> None:
    """RateCap as live_bridge drives it (a depth-1 reader holding the newest sample, taken
    by a timer every half period when due), on random arrival times: forwarded messages
    are >= one period apart, in order, each the newest by then, the last one among them,
    at the cap's rate; 0 and exempt topics are not capped; a negative live.max_rate is a
    bad parameter."""
    import numpy as np

    from auv_common.config import ConfigError, validate
    from auv_live.bridge import RateCap

    period = 50_000_000  # ns: 20 Hz
    rng = np.random.default_rng(13)
    arrivals = np.cumsum(rng.exponential(4e6, 2000)).astype(int)  # ~250 msg/s, bursts
    polls = np.arange(0, int(arrivals[-1]) + 2 * period, period // 2)  # the node's timer
    events = sorted([(int(t), 0, i) for i, t in enumerate(arrivals)]
                    + [(int(t), 1, -1) for t in polls])
    cap = RateCap(1e9 / period, exempt=["/sim/status"])
    assert cap.capped("/auv/state") and not cap.capped("/sim/status")
    newest, sent = None, []  # the reader's one sample; (ns, message index) forwarded
    for t, kind, i in events:
        if kind == 0:
            newest = i  # depth 1: a new sample replaces the one not taken
        elif newest is not None and cap.due("/auv/state", t):
            cap.sent("/auv/state", t)
            sent.append((t, newest))
            newest = None
    times, idx = [t for t, _ in sent], [m for _, m in sent]
    assert all(b - a >= period for a, b in zip(times, times[1:]))
    assert idx == sorted(set(idx)) and idx[-1] == len(arrivals) - 1  # in order, last one out
    assert list(np.searchsorted(arrivals, times, side="right") - 1) == idx  # the newest
    span = (arrivals[-1] - arrivals[0]) / period
    assert 0.9 * span <= len(sent) <= span + 2  # the cap's rate, not far below it
    assert not RateCap(0.0).capped("/auv/state")
    with pytest.raises(ConfigError, match="live.max_rate"):
        validate({"live.max_rate": -1.0}, ["live.max_rate"], SCHEMA_WITH_LIVE)


def test_stamp_read_off_cdr_bytes_matches_rclpy() -> None:
    """ros_io.cdr_header_stamp_ns (scene_node decodes only what it samples) against
    rclpy's own deserialization, for both stamped inputs of scene_node."""
    from rclpy.serialization import deserialize_message, serialize_message

    from auv_common import ros_io

    for msg_type in (ros_io.Odometry, ros_io.PointStamped):
        for t_ns in (0, 1, 999_999_999, 1_000_000_000, 123_456_789_012, 2**31 * 10**9 - 1):
            m = msg_type()
            ros_io.set_stamp(m.header.stamp, t_ns)
            m.header.frame_id = "world_ned"
            data = serialize_message(m)
            back = deserialize_message(data, msg_type).header.stamp
            assert ros_io.cdr_header_stamp_ns(data) == back.sec * 10**9 + back.nanosec == t_ns
    big_endian = bytes([0, 0, 0, 0]) + struct.pack(">iI", 12, 34) + bytes(8)  # CDR_BE
    assert ros_io.cdr_header_stamp_ns(big_endian) == 12 * 10**9 + 34


def test_capped_view_is_a_subset_of_the_bag_at_most_max_rate(runner: DdsRunner,
                                                               tmp_path) -> None:
    """With live.max_rate the client gets /auv/state frames that are the bag's own bytes,
    in order, its last state among them (the newest is kept), spaced >= 1 / max_rate by
    the frames' log times; /sim/status is never dropped."""
    max_rate, duration = 20.0, 3.0
    params = live_params(**{"scenario.duration": duration, "live.max_rate": max_rate})
    bag = tmp_path / "bag"
    rec = runner.node("recorder", params, pre_args=recorder_args(bag))
    bridge, url = start_bridge(runner, params)
    client = Client(url)
    try:
        from auv_common.ros_io import SUITE_TOPICS, TOPIC_STATUS
        subs = client.subscribe([STATE_TOPIC, TOPIC_STATUS], expect=len(SUITE_TOPICS))
        *_, sim = lockstep(runner, params, extra_subscribers=2)  # recorder, bridge
        assert runner.wait(rec, 30.0) and rec.rc == 0, runner.logs()
        states, got = frames_until_last_state(client, subs[STATE_TOPIC], bag, runner)
        statuses = bag_raw(bag, TOPIC_STATUS)
        for _ in range(int(TIMEOUT / 0.05)):  # the final status follows the last state
            if len([f for f in client.frames if f[0] == subs[TOPIC_STATUS]]) >= len(statuses):
                break
            threading.Event().wait(0.05)
    finally:
        client.close()
    assert client.error is None, client.error
    assert bridge.running, runner.logs()

    # payloads are unique (stamps differ) but for the sim's re-sends of its first state
    # (docs/reliability.md #21, #27), which are the same bytes: the client may get several
    unique = list(dict.fromkeys(states))
    position = {p: i for i, p in enumerate(unique)}
    assert all(p in position for p in got), "a frame that is not a state of the bag"
    order = [position[p] for p in got]
    assert all(a < b or a == b == 0 for a, b in zip(order, order[1:])), order
    assert order[-1] == len(unique) - 1
    stamps = [t for s, t, _p in client.frames if s == subs[STATE_TOPIC]]
    period = round(1e9 / max_rate)
    gaps = [b - a for a, b in zip(stamps, stamps[1:])]
    assert min(gaps) >= period, min(gaps)  # the cap, by the bridge's own frame times
    offered = len(states) / loop_wall(sim)  # states per wall s, as observed in this run
    print(f"\nLIVE-CAP: {len(got)} of {len(states)} states at {offered:.0f}/s offered, "
          f"min gap {min(gaps) / 1e6:.1f} ms")
    if offered > 2 * max_rate:  # a loop faster than the cap had states dropped
        assert len(set(got)) < len(unique), (len(got), len(states), offered)
    assert [p for s, _t, p in client.frames if s == subs[TOPIC_STATUS]] == statuses


SCENE_JOIN_PROBE = r"""
import sys, time
import rclpy
from auv_common import ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('scene_join_probe')
end = time.monotonic() + float(sys.argv[1])  # a cap only
def until(cond):
    while time.monotonic() < end and not cond():
        rclpy.spin_once(node, timeout_sec=0.05)
    return cond()
seen = until(lambda: node.count_subscribers(ros_io.TOPIC_VIRTUAL_TARGET) >= 1)
print(f'target reader {seen}, state readers {node.count_subscribers(ros_io.TOPIC_STATE)}',
      flush=True)
pub = node.create_publisher(ros_io.PointStamped, ros_io.TOPIC_VIRTUAL_TARGET,
                            ros_io.QOS_PUBLISH)
joined = until(lambda: node.count_subscribers(ros_io.TOPIC_STATE) >= 1)
print(f'state reader after a target writer {joined}', flush=True)
close_node(node)  # not at interpreter exit: docs/reliability.md #32
"""


def test_scene_node_reads_the_state_only_once_it_can_get_the_targets(runner: DdsRunner
                                                                      ) -> None:
    """A lockstep sim counts scene_node among its state readers: scene_node subscribes to
    /auv/state only once its virtual-target reader has matched a writer, so a run cannot
    start (and its guidance leave) before the targets can reach it (docs/reliability.md
    #34: a bag with no scene marker at all). Alone on its domain, it shows a target reader
    and no state reader; a target writer appears, and its state reader follows."""
    scene = runner.node("scene_node", live_params())
    probe = runner.start("scene_join_probe", [PYTHON, "-c", SCENE_JOIN_PROBE, "60"])
    assert runner.wait(probe, 90.0) and probe.rc == 0, runner.logs()
    out = probe.stdout()
    assert "target reader True, state readers 0" in out, (out, runner.logs())
    assert "state reader after a target writer True" in out, (out, runner.logs())
    assert scene.running, runner.logs()


# ------------------------------------------------------------------ a frozen client


def test_a_client_that_never_reads_does_not_stall_the_run(runner: DdsRunner) -> None:
    """A client subscribed to what the layout shows (wrench, gains and the scene, at
    live.max_rate) that never reads, next to one that reads /auv/state. The bridge drops for
    the frozen client instead of holding anything: the sim never waits for a wrench past its
    own watchdog (no "no wrench for t" line), the reading client is served to the run's last
    state, in order, and bridge and scene node live on. (The speed cost of a live view is a
    benchmark, bench/live.py; this run's real-time factor is printed as a figure only.)"""
    from auv_common.ros_io import SUITE_TOPICS, cdr_header_stamp_ns

    duration = 10.0
    params = live_params(**{"scenario.duration": duration})
    scene = runner.node("scene_node", params)
    bridge, url = start_bridge(runner, params)
    frozen, reader = Client(url, read=False), Client(url)
    try:
        frozen.subscribe(layout_topics(), expect=len(SUITE_TOPICS))
        sub = reader.subscribe([STATE_TOPIC], expect=len(SUITE_TOPICS))[STATE_TOPIC]
        served = f"serving {sorted(set(layout_topics()) | {STATE_TOPIC})}"
        assert runner.wait_for_text(bridge, served, 30.0), runner.logs()
        # scene_node and the bridge (its reader for the client's /auv/state): the reading
        # client can only be served the run if the bridge matched before the sim started
        procs = lockstep(runner, params, extra_subscribers=2)
        wall = loop_wall(procs[2])
        runner.stop(procs[:2])
        assert "no wrench for t" not in procs[2].stderr(), runner.logs()
        final_ns = round(duration / 0.01) * 10_000_000  # the last step's stamp (sim.dt 0.01)
        stamps = [cdr_header_stamp_ns(p) for p in frames_until_stamp(reader, sub, final_ns,
                                                                      runner)]
        # in order; the one repeated stamp allowed is the first state's, as often as the sim
        # re-sent it while the loop was still matching (docs/reliability.md #21, #24)
        repeats_of_first = max(stamps.count(0) - 1, 0)
        assert stamps == sorted(stamps), stamps[:20]
        assert len(set(stamps)) == len(stamps) - repeats_of_first, stamps[:20]
        assert repeats_of_first <= logged_resends(procs[2].stderr()), procs[2].stderr()
        assert frozen.error is None and reader.error is None, (frozen.error, reader.error)
    finally:
        frozen.close()
        reader.close()
    assert bridge.running and scene.running, runner.logs()
    print(f"\nLIVE-FIGURE: lockstep RTF with a frozen client {duration / wall:.2f}")


def test_busy_port_stops_the_bridge_naming_the_port(runner: DdsRunner) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        bridge = runner.node("live_bridge", {"live.port": port})
        assert runner.wait(bridge, 60.0), runner.logs()
    assert bridge.rc == 2, runner.logs()
    assert "bad configuration" in bridge.stderr() and f"'live.port' = {port}" in bridge.stderr()
