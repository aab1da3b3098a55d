"""Read a suite bag (rosbag2 folder, MCAP storage) into a trajectory table. No ROS runtime.

Topic names and field mapping are those of ``auv_common.ros_io`` (duplicated here
as plain strings so this module needs only rosbags, not the ROS message packages).
Rows are joined on header stamps: one row per state stamp that has guidance and
wrench messages too.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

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

REQUIRED_TOPICS = (TOPIC_STATE, TOPIC_WRENCH, TOPIC_LOS, TOPIC_REFERENCE, TOPIC_FEEDFORWARD,
                   TOPIC_FRENET_ERROR, TOPIC_VIRTUAL_TARGET)


class BagError(Exception):
    """The bag cannot be read or lacks what the evaluation needs."""


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _state_row(m) -> tuple[float, ...]:
    p, o, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    return (p.x, p.z, 2.0 * math.atan2(o.y, o.w), tw.linear.x, tw.linear.z, tw.angular.y)


EXTRACT = {
    TOPIC_STATE: (("x", "z", "theta", "u", "w", "q"), _state_row),
    TOPIC_WRENCH: (("tau_u", "tau_q"), lambda m: (m.wrench.force.x, m.wrench.torque.y)),
    TOPIC_LOS: (("nu_los", "s_dot", "sigma"), lambda m: (m.vector.x, m.vector.y, m.vector.z)),
    TOPIC_REFERENCE: (("u_d", "q_d"), lambda m: (m.twist.linear.x, m.twist.angular.y)),
    TOPIC_FEEDFORWARD: (("u_d_dot", "q_d_dot", "alpha_dot"),
                        lambda m: (m.accel.linear.x, m.accel.angular.y, m.accel.angular.x)),
    TOPIC_FRENET_ERROR: (("x_e", "nu_e", "z_e"), lambda m: (m.point.x, m.point.y, m.point.z)),
    TOPIC_VIRTUAL_TARGET: (("x_F", "s", "z_F"), lambda m: (m.point.x, m.point.y, m.point.z)),
    TOPIC_GAINS: (("kappa_u", "kappa_q", "sat_bits"),
                  lambda m: (m.vector.x, m.vector.y, m.vector.z)),
}


class BagContents:
    """Everything the evaluation uses from one bag."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.rows: dict[str, dict[int, tuple[float, ...]]] = {t: {} for t in EXTRACT}
        self.counts: dict[str, int] = {}
        self.status: list[str] = []
        self.events: list[str] = []
        self.state_receipts: list[tuple[int, int]] = []  # (bag receive ns, stamp ns) per state
        self.recovered: str | None = None  # set when read without metadata / summary

    def add(self, topic: str, receive_ns: int, msg) -> None:
        self.counts[topic] = self.counts.get(topic, 0) + 1
        if topic == TOPIC_STATUS:
            self.status.append(msg.data)
        elif topic == TOPIC_EVENTS:
            self.events.append(msg.data)
        elif topic in EXTRACT:
            stamp = _stamp(msg)
            if topic == TOPIC_STATE:
                self.state_receipts.append((receive_ns, stamp))
            self.rows[topic][stamp] = EXTRACT[topic][1](msg)


def _reason(exc: Exception) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def _read_indexed(path: Path, out: BagContents) -> None:
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, receive_ns, raw in reader.messages():
            out.add(conn.topic, receive_ns, reader.deserialize(raw, conn.msgtype))


def _read_sequential(path: Path, out: BagContents) -> None:
    """Read the .mcap record by record, keeping everything before a damaged tail."""
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    files = sorted(path.glob("*.mcap"))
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
                    channels[rec.id] = (rec.topic, schemas.get(rec.schema_id, ""))
                elif isinstance(rec, Message) and rec.channel_id in channels:
                    topic, msgtype = channels[rec.channel_id]
                    out.add(topic, rec.log_time, typestore.deserialize_cdr(rec.data, msgtype))
                    kept += 1
            tail = "complete"
        except Exception as exc:  # noqa: BLE001 - a truncated tail raises EndOfFile & co.
            tail = f"damaged tail dropped ({_reason(exc)})"
    out.recovered = f"read {kept} messages record by record from {files[0].name}; {tail}"


def read_bag(path: str | Path, recover: bool = False, require: bool = True) -> BagContents:
    """Decode the suite topics of a bag; raise BagError with a one-line reason.

    A folder without metadata.yaml (a recorder that was killed) is read record by
    record, keeping every complete chunk; ``recover=True`` does that for any bag.
    ``require=False`` accepts a bag without the topics a trajectory needs.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    out = BagContents(path)
    try:
        if recover or not (path / "metadata.yaml").exists():
            _read_sequential(path, out)
        else:
            _read_indexed(path, out)
    except BagError:
        raise
    except Exception as exc:  # noqa: BLE001 - rosbags raises many types for damaged bags
        raise BagError(f"{path}: cannot read bag ({_reason(exc)}); "
                       "try auv-evaluate --recover to keep its intact part") from None
    missing = [t for t in REQUIRED_TOPICS if not out.rows[t]]
    if missing and require:
        raise BagError(f"{path}: topic {missing[0]} missing or empty")
    return out


def trajectory(contents: BagContents) -> dict[str, np.ndarray]:
    """Join the decoded topics on stamps into trajectory columns (see closed_loop.COLUMNS)."""
    rows = contents.rows
    stamps = sorted(set(rows[TOPIC_STATE]).intersection(*(rows[t] for t in REQUIRED_TOPICS)))
    if not stamps:
        raise BagError(f"{contents.path}: no stamp has a state, guidance output and wrench")
    cols: dict[str, np.ndarray] = {"t": np.array(stamps, dtype=float) * 1e-9}
    for topic, (names, _) in EXTRACT.items():
        table = rows[topic]
        nan = (math.nan,) * len(names)
        data = np.array([table.get(k, nan) for k in stamps], dtype=float)
        for i, name in enumerate(names):
            cols[name] = data[:, i]
    cols["U"] = np.hypot(cols["u"], cols["w"])
    cols["alpha"] = np.arctan2(cols["w"], cols["u"])
    bits = np.nan_to_num(cols.pop("sat_bits")).astype(int)
    cols["sat_u"] = (bits & 1).astype(float)
    cols["sat_q"] = ((bits & 2) > 0).astype(float)
    return cols


def stalls(contents: BagContents, threshold: float = 1.0) -> list[tuple[float, float]]:
    """(sim time, wall seconds) of every wait longer than ``threshold`` between two states.

    In lockstep a dead node stops the sim instead of skipping steps: this is where it shows.
    """
    first_rx: dict[int, int] = {}
    for rx, stamp in contents.state_receipts:  # re-published states repeat a stamp
        first_rx[stamp] = min(rx, first_rx.get(stamp, rx))
    stamps = sorted(first_rx)
    out = []
    for a, b in zip(stamps, stamps[1:]):
        wait = (first_rx[b] - first_rx[a]) * 1e-9
        if wait > threshold:
            out.append((round(a * 1e-9, 3), round(wait, 3)))
    return out


def stamp_gaps(t: np.ndarray, dt: float) -> list[tuple[float, float]]:
    """(start, end) of every gap in t longer than 1.5 dt: missing lockstep steps."""
    d = np.diff(t)
    idx = np.nonzero(d > 1.5 * dt)[0]
    return [(float(t[i]), float(t[i + 1])) for i in idx]
