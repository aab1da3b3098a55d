"""Read a suite bag (rosbag2 folder, MCAP storage) into a trajectory table. No ROS runtime.

Topic names and field mapping are those of ``auv_common.ros_io`` (duplicated here
as plain strings so this module needs only rosbags, not the ROS message packages).
Rows are joined on header stamps: one row per state stamp that has guidance and
wrench messages too.

Frames: the state (nav_msgs/Odometry) and wrench (geometry_msgs/WrenchStamped) topics, what
another stack records too, are read in the convention their frame ids name
(``auv_common.frames``: ``*_ned`` / ``*_frd`` NED / FRD, the REP-103/105 names ENU / FLU)
and converted to NED / FRD on read, on the fast path and the rosbags one alike; a frame id
that names none stops the read (BagError naming it, its topic and ``--frames``) unless the
caller states the convention (``frames``). The guidance and controller topics exist only in
the suite's own frames (``auv_common.ros_io``) and are read as they are.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Mapping

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from auv_common import frames as fr
from auv_common.events import parse_wrench_wait
from auv_common.numerics import euler_zyx

TOPIC_CLOCK = "/clock"
TOPIC_STATE = "/auv/state"
TOPIC_WRENCH = "/cmd/wrench"
TOPIC_LOS = "/guidance/los"
TOPIC_REFERENCE = "/guidance/reference"
TOPIC_FEEDFORWARD = "/guidance/feedforward"
TOPIC_FRENET_ERROR = "/guidance/frenet_error"
TOPIC_VIRTUAL_TARGET = "/guidance/virtual_target"
TOPIC_GAINS = "/controller/gains"
TOPIC_STATUS = "/sim/status"
TOPIC_EVENTS = "/suite/events"
TOPIC_STATE_TRUE = "/auv/state_true"  # a vehicle with sensors (remus100): the true state
TOPIC_ACTUATOR_CMD = "/cmd/actuators"
TOPIC_ACTUATORS = "/auv/actuators"
TOPIC_HORIZONTAL_ERROR = "/guidance/horizontal_error"  # a 3-D mission's (auv_common.ros_io)
ACTUATOR_NAMES = ("rudder", "stern_plane", "propeller")
VERTICAL = ("x", "z", "theta", "u", "w", "q")

REQUIRED_TOPICS = (TOPIC_STATE, TOPIC_WRENCH, TOPIC_LOS, TOPIC_REFERENCE, TOPIC_FEEDFORWARD,
                   TOPIC_FRENET_ERROR, TOPIC_VIRTUAL_TARGET)
GUIDANCE_TOPICS = REQUIRED_TOPICS[2:]  # what only the suite's own bags have


class BagError(Exception):
    """The bag cannot be read or lacks what the evaluation needs."""


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _state_row(m) -> tuple[float, ...]:
    p, o, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    return (p.x, p.z, 2.0 * math.atan2(o.y, o.w), tw.linear.x, tw.linear.z, tw.angular.y)


def _true_row(m) -> tuple[float, ...]:
    """The vertical-plane part of a 6-DOF state (ZYX attitude), as ros_io.vertical_from_msg."""
    p, o, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    theta = euler_zyx(o.w, o.x, o.y, o.z)[1]
    return (p.x, p.z, theta, tw.linear.x, tw.linear.z, tw.angular.y)


def _joints(m, rates: bool) -> tuple[float, ...]:
    """(delta_r, delta_s, n) of a JointState of ACTUATOR_NAMES, and with ``rates`` the fins'
    rates (the velocities of rudder and stern plane)."""
    i = {name: k for k, name in enumerate(m.name)}
    r, sp, pr = (i.get(n) for n in ACTUATOR_NAMES)
    if r is None or sp is None or pr is None:
        return (math.nan,) * (5 if rates else 3)
    out = (float(m.position[r]), float(m.position[sp]), float(m.velocity[pr]))
    return (*out, float(m.velocity[r]), float(m.velocity[sp])) if rates else out


EXTRACT = {
    TOPIC_STATE: (VERTICAL, _state_row),
    TOPIC_WRENCH: (("tau_u", "tau_q"), lambda m: (m.wrench.force.x, m.wrench.torque.y)),
    TOPIC_LOS: (("nu_los", "s_dot", "sigma"), lambda m: (m.vector.x, m.vector.y, m.vector.z)),
    TOPIC_REFERENCE: (("u_d", "q_d"), lambda m: (m.twist.linear.x, m.twist.angular.y)),
    TOPIC_FEEDFORWARD: (("u_d_dot", "q_d_dot", "alpha_dot"),
                        lambda m: (m.accel.linear.x, m.accel.angular.y, m.accel.angular.x)),
    TOPIC_FRENET_ERROR: (("x_e", "nu_e", "z_e"), lambda m: (m.point.x, m.point.y, m.point.z)),
    TOPIC_VIRTUAL_TARGET: (("x_F", "s", "z_F"), lambda m: (m.point.x, m.point.y, m.point.z)),
    TOPIC_GAINS: (("kappa_u", "kappa_q", "sat_bits"),
                  lambda m: (m.vector.x, m.vector.y, m.vector.z)),
    TOPIC_STATE_TRUE: (tuple(f"{n}_true" for n in VERTICAL), _true_row),
    TOPIC_ACTUATORS: (("delta_r", "delta_s", "n", "delta_r_dot", "delta_s_dot"),
                      lambda m: _joints(m, True)),
    TOPIC_ACTUATOR_CMD: (("delta_r_cmd", "delta_s_cmd", "n_cmd"), lambda m: _joints(m, False)),
    TOPIC_HORIZONTAL_ERROR: (("y_e", "chi_e", "beta"), lambda m: (m.point.x, m.point.y,
                                                                 m.point.z)),
}
# columns only where present: a vehicle with sensors and actuators, a 3-D mission
ACTUATED = (TOPIC_STATE_TRUE, TOPIC_ACTUATORS, TOPIC_ACTUATOR_CMD, TOPIC_HORIZONTAL_ERROR)
# topics whose values depend on the frames' convention -> the frame ids their header holds
ODOMETRY_IDS, WRENCH_IDS = ("header.frame_id", "child_frame_id"), ("header.frame_id",)
CONVERTED = {TOPIC_STATE: ODOMETRY_IDS, TOPIC_STATE_TRUE: ODOMETRY_IDS, TOPIC_WRENCH: WRENCH_IDS}
FRAMES_OPTION = "--frames ned|enu"  # what auv-evaluate and auv-replay take
AS_SUITE = (fr.NED, fr.NED)  # (world, body) of the suite's own frames: nothing to convert


# Fast path: EXTRACT's float64 fields read straight from the CDR bytes of all messages of a
# topic at once. Per topic: (strings after the stamp, index of each wanted double among the
# doubles that follow). Odometry: frame_id, child_frame_id, then pose (position 3,
# orientation 4, covariance 36) and twist (linear 3, angular 3, ...). Messages whose layout
# differs (other endianness, other frame ids) go through rosbags. Cross-checked against
# rosbags in test_bags.py.
_FAST = {
    TOPIC_STATE: (2, (0, 2, 4, 6, 43, 45, 47)),  # x z | o.y o.w | u w q
    TOPIC_WRENCH: (1, (0, 4)),
    TOPIC_LOS: (1, (0, 1, 2)),
    TOPIC_REFERENCE: (1, (0, 4)),
    TOPIC_FEEDFORWARD: (1, (0, 4, 3)),
    TOPIC_FRENET_ERROR: (1, (0, 1, 2)),
    TOPIC_VIRTUAL_TARGET: (1, (0, 1, 2)),
    TOPIC_GAINS: (1, (0, 1, 2)),
}


def _ned_state_row(v: list[float], world: fr.Convention, body: fr.Convention
                   ) -> tuple[float, ...]:
    """_state_row of the 13 doubles (position, orientation, linear, angular) of an Odometry
    in another convention, converted as frames.odometry_to_ned converts the message."""
    p = fr.position_to_ned(v[0:3], world)
    o = fr.quaternion_to_ned_frd(v[3:7], world, body)
    lin, ang = fr.body_vector_to_frd(v[7:10], body), fr.body_vector_to_frd(v[10:13], body)
    return (p[0], p[2], 2.0 * math.atan2(o[1], o[3]), lin[0], lin[2], ang[1])


def _frd_wrench_row(v: list[float], _world: fr.Convention, body: fr.Convention
                    ) -> tuple[float, ...]:
    """(tau_u, tau_q) of the 6 doubles (force, torque) of a wrench in another convention."""
    return (fr.body_vector_to_frd(v[0:3], body)[0], fr.body_vector_to_frd(v[3:6], body)[1])


# The fast path of a topic whose frame ids name another convention: every double the
# conversion needs (Odometry: pose 0-6, twist 43-48; wrench: force, torque), and the row.
_FAST_CONVERTED = {
    TOPIC_STATE: ((*range(7), *range(43, 49)), _ned_state_row),
    TOPIC_WRENCH: (tuple(range(6)), _frd_wrench_row),
}
Plan = Callable[[str, tuple[str, ...]], tuple[fr.Convention, fr.Convention]]


def _doubles_offset(raw: bytes, n_strings: int) -> int | None:
    """Byte offset of the first float64 after the header strings, or None if not CDR_LE."""
    if len(raw) < 12 or raw[0] != 0 or raw[1] != 1:
        return None
    pos = 12  # 4-byte encapsulation header + stamp (int32 sec, uint32 nanosec)
    for _ in range(n_strings):
        pos += (-(pos - 4)) % 4
        if pos + 4 > len(raw):
            return None
        pos += 4 + int.from_bytes(raw[pos:pos + 4], "little")
    return pos + (-(pos - 4)) % 8  # CDR aligns from the end of the encapsulation header


def decode_block(topic: str, raws: list[bytes], plan: Plan | None = None
                 ) -> tuple[np.ndarray, np.ndarray] | None:
    """(stamps ns, values n x k) of same-layout CDR messages, or None when they differ.

    The messages of a block share their frame ids (the bytes are compared), so ``plan``
    (topic, frame ids) -> (world, body) conventions is asked once per block, for the topics
    in CONVERTED; without it the frames are taken as the suite's."""
    n_strings, wanted = _FAST[topic]
    first = raws[0]
    pos = _doubles_offset(first, n_strings)
    size = len(first)
    need = max(wanted) if topic not in _FAST_CONVERTED else max(_FAST_CONVERTED[topic][0])
    if pos is None or pos + 8 * (need + 1) > size or any(len(r) != size for r in raws):
        return None
    a = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), size)
    if not ((a[:, :4] == a[0, :4]).all() and (a[:, 12:pos] == a[0, 12:pos]).all()):
        return None  # other frame ids somewhere: lengths agree by chance
    sec = a[:, 4:8].copy().view("<i4")[:, 0].astype(np.int64)
    nanosec = a[:, 8:12].copy().view("<u4")[:, 0]
    stamps = sec * 1_000_000_000 + nanosec
    conventions = AS_SUITE
    if plan is not None and topic in CONVERTED:
        ids = fr.cdr_header_frame_ids(first, n_strings)
        if ids is None:
            return None
        conventions = plan(topic, ids)
    if conventions != AS_SUITE:
        indices, row = _FAST_CONVERTED[topic]
        raw_cols = np.stack([a[:, pos + 8 * i:pos + 8 * i + 8].copy().view("<f8")[:, 0]
                             for i in indices], axis=1)
        rows = [row(v, *conventions) for v in raw_cols.tolist()]
        return stamps, np.array(rows, dtype=float).reshape(len(rows), -1)
    cols = np.stack([a[:, pos + 8 * i:pos + 8 * i + 8].copy().view("<f8")[:, 0]
                     for i in wanted], axis=1)
    if topic == TOPIC_STATE:  # pitch-only quaternion -> theta, as _state_row computes it
        theta = [2.0 * math.atan2(y, w) for y, w in zip(cols[:, 2].tolist(), cols[:, 3].tolist())]
        cols = np.column_stack([cols[:, 0], cols[:, 1], theta, cols[:, 4:]])
    return stamps, cols


DECODED = (*EXTRACT, TOPIC_STATUS, TOPIC_EVENTS)  # topics whose messages are decoded


class BagContents:
    """Everything the evaluation uses from one bag.

    ``frames``: the convention of every state and wrench frame (``auv_common.frames``), in
    place of the one their names give; ``sources``: suite topic -> the bag's own name of it
    (for errors)."""

    def __init__(self, path: Path, frames: fr.Convention | None = None,
                 sources: Mapping[str, str] | None = None) -> None:
        self.path = path
        self.frames = frames
        self.sources = dict(sources or {})
        self._plans: dict[tuple[str, tuple[str, ...]], tuple[fr.Convention, fr.Convention]] = {}
        self.rows: dict[str, dict[int, tuple[float, ...]]] = {t: {} for t in EXTRACT}
        self.counts: dict[str, int] = {}
        self.status: list[str] = []
        self.events: list[str] = []
        self.state_receipts: list[tuple[int, int]] = []  # (bag receive ns, stamp ns) per state
        self.recovered: str | None = None  # set when read without metadata / summary
        self._raw: dict[str, tuple[list[int], list[bytes]]] = {}  # topic -> (rx ns, CDR)

    def add_raw(self, topic: str, receive_ns: int, raw: bytes) -> bool:
        """Buffer a data message's CDR bytes for :meth:`decode_buffered`; False if not one."""
        if topic not in _FAST:
            return False
        buf = self._raw.setdefault(topic, ([], []))
        buf[0].append(receive_ns)
        buf[1].append(bytes(raw))
        return True

    def count(self, topic: str) -> None:
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def plan(self, topic: str, ids: tuple[str, ...]) -> tuple[fr.Convention, fr.Convention]:
        """(world, body) convention of a message of ``topic`` (one in CONVERTED) whose header
        holds the frame ids ``ids``; worked out once per topic and frame ids. Raises
        BagError naming the frame id, the topic and the option for one it cannot place."""
        key = (topic, ids)
        found = self._plans.get(key)
        if found is None:
            named = dict(zip(CONVERTED[topic], ids))
            try:
                world = (fr.frame_convention(ids[0], self.frames) if len(ids) > 1
                         else fr.NED)  # a wrench: its body frame only
                found = (world, fr.frame_convention(ids[-1], self.frames))
            except fr.FrameError as exc:
                field = next(k for k, v in named.items() if v == exc.frame_id)
                raise BagError(f"{self.path}: topic {self.sources.get(topic, topic)}: {field}: "
                               f"{exc}; {FRAMES_OPTION} states the convention of its frames"
                               ) from None
            self._plans[key] = found
        return found

    def to_ned(self, topic: str, msg) -> None:
        """Convert a decoded state or wrench message to NED / FRD in place (its frame ids)."""
        ids = ((msg.header.frame_id, msg.child_frame_id) if CONVERTED[topic] == ODOMETRY_IDS
               else (msg.header.frame_id,))
        world, body = self.plan(topic, ids)
        if (world, body) == AS_SUITE:
            return
        if CONVERTED[topic] == ODOMETRY_IDS:
            fr.odometry_to_ned(msg, world, body)
        else:
            fr.wrench_to_frd(msg, body)

    def decode_buffered(self, deserialize: Callable[[str, bytes], object]) -> None:
        """Decode the buffered messages: per topic in one block, else one by one."""
        for topic, (receipts, raws) in self._raw.items():
            block = decode_block(topic, raws, self.plan)
            if block is None:
                for rx, raw in zip(receipts, raws):
                    self.add(topic, rx, deserialize(topic, raw))
                continue
            stamps, cols = block
            stamp_list = stamps.tolist()
            self.counts[topic] = self.counts.get(topic, 0) + len(raws)
            if topic == TOPIC_STATE:
                self.state_receipts.extend(zip(receipts, stamp_list))
            self.rows[topic].update(zip(stamp_list, map(tuple, cols.tolist())))
        self._raw.clear()

    def add(self, topic: str, receive_ns: int, msg) -> None:
        self.count(topic)
        if topic == TOPIC_STATUS:
            self.status.append(msg.data)
        elif topic == TOPIC_EVENTS:
            self.events.append(msg.data)
        elif topic in EXTRACT:
            if topic in CONVERTED:
                self.to_ned(topic, msg)
            stamp = _stamp(msg)
            if topic == TOPIC_STATE:
                self.state_receipts.append((receive_ns, stamp))
            self.rows[topic][stamp] = EXTRACT[topic][1](msg)


def _reason(exc: Exception) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def _read_indexed(path: Path, out: BagContents, rename: Mapping[str, str]) -> None:
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        types = {rename.get(conn.topic, conn.topic): conn.msgtype for conn in reader.connections}
        for conn, receive_ns, raw in reader.messages():
            topic = rename.get(conn.topic, conn.topic)
            if topic == TOPIC_CLOCK or topic not in DECODED:
                out.count(topic)  # /clock repeats the state stamps; others are not used
            elif not out.add_raw(topic, receive_ns, raw):
                out.add(topic, receive_ns, reader.deserialize(raw, conn.msgtype))
        out.decode_buffered(lambda topic, raw: reader.deserialize(raw, types[topic]))


def _read_sequential(path: Path, out: BagContents, rename: Mapping[str, str]) -> None:
    """Read the .mcap record by record, keeping everything before a damaged tail."""
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    files = [path] if path.is_file() else sorted(path.glob("*.mcap"))
    if not files:
        raise BagError(f"{path}: no metadata.yaml and no .mcap file: not a bag")
    typestore = get_typestore(Stores.ROS2_JAZZY)
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    kept = 0
    with files[0].open("rb") as f:
        try:
            for rec in StreamReader(f, validate_crcs=True).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec.name
                elif isinstance(rec, Channel):
                    channels[rec.id] = (rename.get(rec.topic, rec.topic),
                                        schemas.get(rec.schema_id, ""))
                elif isinstance(rec, Message) and rec.channel_id in channels:
                    topic, msgtype = channels[rec.channel_id]
                    if topic not in DECODED:
                        out.count(topic)
                        continue
                    out.add(topic, rec.log_time, typestore.deserialize_cdr(rec.data, msgtype))
                    kept += 1
            tail = "complete"
        except BagError:
            raise  # a frame it cannot place: not a damaged tail
        except Exception as exc:  # noqa: BLE001 - a truncated tail raises EndOfFile & co.
            tail = f"damaged tail dropped ({_reason(exc)})"
    out.recovered = f"read {kept} messages record by record from {files[0].name}; {tail}"


def read_bag(path: str | Path, recover: bool = False, require: bool = True,
             rename: Mapping[str, str] | None = None,
             frames: fr.Convention | None = None) -> BagContents:
    """Decode the suite topics of a bag; raise BagError with a one-line reason.

    ``path``: a rosbag2 folder, or a single .mcap file (what Foxglove and the mcap tools
    write). A folder without metadata.yaml (a recorder that was killed) is read record by
    record, keeping every complete chunk; ``recover=True`` does that for any bag.
    ``require=False`` accepts a bag without the topics a trajectory needs. ``rename``
    maps a bag's own topic names to the suite's (e.g. another stack's odometry topic
    to /auv/state); topics the evaluation does not use are counted, not decoded.
    ``frames`` ("ned" or "enu") states the convention of the state and wrench frames in
    place of the one their frame ids name (the module's docstring).
    """
    rename = dict(rename or {})
    if frames is not None and frames not in fr.CONVENTIONS:
        raise BagError(f"frames {frames!r}: allowed {', '.join(fr.CONVENTIONS)}")
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    if path.is_file() and path.suffix != ".mcap":
        raise BagError(f"{path}: not a bag (a rosbag2 folder or an .mcap file)")
    out = BagContents(path, frames, {suite: own for own, suite in rename.items()})
    try:
        if recover or (path.is_dir() and not (path / "metadata.yaml").exists()):
            _read_sequential(path, out, rename)
        else:
            _read_indexed(path, out, rename)
    except BagError:
        raise
    except Exception as exc:  # noqa: BLE001 - rosbags raises many types for damaged bags
        raise BagError(f"{path}: cannot read bag ({_reason(exc)}); "
                       "try auv-evaluate --recover to keep its intact part") from None
    missing = [t for t in REQUIRED_TOPICS if not out.rows[t]]
    if missing and require:
        raise BagError(f"{path}: topic {missing[0]} missing or empty")
    return out


STATE6 = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")


def read_state6(path: str | Path, topic: str, frames: fr.Convention | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """(stamps ns, n x 12) of the nav_msgs/Odometry topic ``topic`` of a bag as 6-DOF states
    (:data:`STATE6`, ZYX attitude) in NED / FRD, one row per stamp: what a 3-D mission's
    evaluation reads (auv_evaluation.evaluate3d); frames as :func:`read_bag`."""
    path = Path(path)
    out = BagContents(path, frames, {TOPIC_STATE: topic})
    rows: dict[int, tuple[float, ...]] = {}
    try:
        with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
            conns = [c for c in reader.connections if c.topic == topic]
            for conn, _, raw in reader.messages(connections=conns):
                m = reader.deserialize(raw, conn.msgtype)
                out.to_ned(TOPIC_STATE if topic != TOPIC_STATE_TRUE else topic, m)
                pos, o = m.pose.pose.position, m.pose.pose.orientation
                lin, ang = m.twist.twist.linear, m.twist.twist.angular
                rows[_stamp(m)] = (pos.x, pos.y, pos.z, *euler_zyx(o.w, o.x, o.y, o.z),
                                   lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    except BagError:
        raise
    except Exception as exc:  # noqa: BLE001 - rosbags raises many types for damaged bags
        raise BagError(f"{path}: cannot read bag ({_reason(exc)})") from None
    stamps = sorted(rows)
    return (np.array(stamps, dtype=np.int64),
            np.array([rows[k] for k in stamps], dtype=float).reshape(len(stamps), 12))


def series(contents: BagContents, topic: str) -> tuple[np.ndarray, np.ndarray]:
    """(stamps ns, values n x k) of one decoded topic, sorted by stamp (one row per stamp)."""
    table = contents.rows[topic]
    stamps = sorted(table)
    values = np.array([table[k] for k in stamps], dtype=float).reshape(len(stamps), -1)
    return np.array(stamps, dtype=np.int64), values


def trajectory(contents: BagContents) -> dict[str, np.ndarray]:
    """Join the decoded topics on stamps into trajectory columns (see closed_loop.COLUMNS).

    A bag of a vehicle with sensors and actuators (remus100) gives the true state (from
    /auv/state_true) in the state columns, and its actuators' columns (delta_r, delta_s, n,
    the fin rates, the commands)."""
    rows = contents.rows
    stamps = sorted(set(rows[TOPIC_STATE]).intersection(*(rows[t] for t in REQUIRED_TOPICS)))
    if not stamps:
        raise BagError(f"{contents.path}: no stamp has a state, guidance output and wrench")
    cols: dict[str, np.ndarray] = {"t": np.array(stamps, dtype=float) * 1e-9}
    for topic, (names, _) in EXTRACT.items():
        table = rows[topic]
        if topic in ACTUATED and not table:
            continue
        nan = (math.nan,) * len(names)
        data = np.array([table.get(k, nan) for k in stamps], dtype=float)
        for i, name in enumerate(names):
            cols[name] = data[:, i]
    if rows[TOPIC_STATE_TRUE]:  # a vehicle with sensors: the true state, as auv-offline logs
        for name in VERTICAL:
            cols[name] = cols.pop(f"{name}_true")
    cols["U"] = np.hypot(cols["u"], cols["w"])
    cols["alpha"] = np.arctan2(cols["w"], cols["u"])
    bits = np.nan_to_num(cols.pop("sat_bits")).astype(int)
    cols["sat_u"] = (bits & 1).astype(float)
    cols["sat_q"] = ((bits & 2) > 0).astype(float)
    return cols


def stalls(contents: BagContents, threshold: float = 1.0) -> list[tuple[float, float]]:
    """(sim time, wall seconds) of every wait longer than ``threshold`` between two states.

    In lockstep a dead node stops the sim instead of skipping steps: this is where it shows.
    A wait the sim reported itself (``/suite/events``: ``wrench wait at t_ns=… ended after
    … s``) is taken from its account; other waits from the recorder's receipt times, which
    a stalled recorder can delay (docs/reliability.md #19).
    """
    first_rx: dict[int, int] = {}
    for rx, stamp in contents.state_receipts:  # re-published states repeat a stamp
        first_rx[stamp] = min(rx, first_rx.get(stamp, rx))
    stamps = sorted(first_rx)
    found: dict[int, float] = {}
    for a, b in zip(stamps, stamps[1:]):
        wait = (first_rx[b] - first_rx[a]) * 1e-9
        if wait > threshold:
            found[a] = wait
    for text in contents.events:
        wait = parse_wrench_wait(text)
        if wait is not None and wait[1] > threshold:
            found[wait[0]] = wait[1]
    return [(round(k * 1e-9, 3), round(found[k], 3)) for k in sorted(found)]


def stamp_gaps(t: np.ndarray, dt: float) -> list[tuple[float, float]]:
    """(start, end) of every gap in t longer than 1.5 dt: missing lockstep steps."""
    d = np.diff(t)
    idx = np.nonzero(d > 1.5 * dt)[0]
    return [(float(t[i]), float(t[i + 1])) for i in idx]
