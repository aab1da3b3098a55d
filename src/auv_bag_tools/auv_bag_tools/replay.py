"""auv-replay: publish a recorded suite bag back onto its topics, /clock included.

usage: auv-replay BAG [--rate R] [--topics T [T ...]] [--frames ned|enu] [--ros-args ...]
Messages go out as recorded (serialized bytes, no re-encode), paced by their
receive timestamps divided by ``--rate``; recorded /clock messages drive sim time,
so nodes started with use_sim_time follow the bag. Exits 0 at the end of the bag,
2 with a one-line error for an unreadable bag or an unknown topic.

Frames: the suite's nodes read NED / FRD. State (nav_msgs/Odometry) and wrench
(geometry_msgs/WrenchStamped) messages whose frame ids name ENU / FLU (REP-103/105:
``odom``, ``map``, ``base_link``, ...; auv_common.frames) are decoded, converted to NED / FRD
and re-encoded with the suite's frame ids (``world_ned``, ``base_link_frd``), so they go out
as the suite's own would; ``*_ned`` / ``*_frd`` ones go out as recorded. A frame id that
names neither stops it at start (exit 2, the frame id, its topic and ``--frames`` named);
``--frames ned|enu`` states the convention of every state and wrench frame instead.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rclpy.utilities import remove_ros_args
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from auv_common import frames as fr
from auv_common import ros_io
from auv_common.config import ConfigError
from auv_common.ros_runtime import SuiteNode, declare_and_validate, run_node

MATCH_SETTLE = 0.5  # s wall between "subscribers matched" and the first message


# message types whose values depend on the frames' convention -> the frame ids they carry
FRAME_FIELDS = {"nav_msgs/msg/Odometry": ("header.frame_id", "child_frame_id"),
                "geometry_msgs/msg/WrenchStamped": ("header.frame_id",)}


class ToNed:
    """State and wrench messages (serialized) in NED / FRD, as auv-evaluate reads them.

    The convention of a message is worked out once per topic and frame ids (read off the
    CDR bytes, not decoded); a message already in NED / FRD is returned as it is, another is
    decoded, converted (auv_common.frames) and re-encoded with the suite's frame ids.
    ``stated`` ("ned" / "enu") is the convention of every frame, in place of the names."""

    def __init__(self, typestore, stated: fr.Convention | None = None) -> None:
        self.store = typestore
        self.stated = stated
        self._plans: dict[tuple[str, tuple[str, ...]], tuple[fr.Convention, fr.Convention]] = {}

    def _frame_ids(self, msgtype: str, raw: bytes) -> tuple[str, ...]:
        ids = fr.cdr_header_frame_ids(raw, len(FRAME_FIELDS[msgtype]))
        if ids is None:  # another encapsulation: decode it
            m = self.store.deserialize_cdr(raw, msgtype)
            ids = (m.header.frame_id, m.child_frame_id)[:len(FRAME_FIELDS[msgtype])]
        return ids

    def plan(self, topic: str, msgtype: str, raw: bytes) -> tuple[fr.Convention, fr.Convention]:
        """(world, body) convention of a message; ConfigError naming a frame id it cannot
        place, its topic and --frames."""
        ids = self._frame_ids(msgtype, raw)
        found = self._plans.get((topic, ids))
        if found is None:
            named = dict(zip(FRAME_FIELDS[msgtype], ids))
            try:
                world = (fr.frame_convention(ids[0], self.stated) if len(ids) > 1 else fr.NED)
                body = fr.frame_convention(ids[-1], self.stated)  # child_frame_id, or a wrench's
            except fr.FrameError as exc:
                field = next(k for k, v in named.items() if v == exc.frame_id)
                raise ConfigError(f"topic {topic}: {field}: {exc}; --frames ned|enu states "
                                  "the convention of its frames") from None
            found = self._plans[(topic, ids)] = (world, body)
        return found

    def __call__(self, topic: str, msgtype: str, raw: bytes) -> bytes:
        world, body = self.plan(topic, msgtype, raw)
        if world == fr.NED and body == fr.NED:
            return raw
        m = self.store.deserialize_cdr(raw, msgtype)
        if len(FRAME_FIELDS[msgtype]) > 1:
            fr.odometry_to_ned(m, world, body)
            m.header.frame_id, m.child_frame_id = ros_io.FRAME_WORLD, ros_io.FRAME_BODY
        else:
            fr.wrench_to_frd(m, body)
            m.header.frame_id = ros_io.FRAME_BODY
        return bytes(self.store.serialize_cdr(m, msgtype))


class ReplayNode(SuiteNode):
    def __init__(self, bag: Path, rate: float, topics: list[str] | None,
                 wait_subscribers: int, frames: fr.Convention | None = None) -> None:
        super().__init__("auv_replay")
        store = get_typestore(Stores.ROS2_JAZZY)
        self.reader = AnyReader([bag], default_typestore=store)
        self.reader.open()
        known = {c.topic for c in self.reader.connections}
        replayed = set(ros_io.SUITE_TOPICS) - set(ros_io.NOT_REPLAYED)
        wanted = topics or sorted(known & replayed)
        unknown = [t for t in wanted if t not in known or t not in ros_io.SUITE_TOPICS]
        if unknown:
            self.reader.close()
            raise ConfigError(f"--topics: topic {unknown[0]} is not a suite topic "
                              f"recorded in {bag}")
        self.pubs = {t: self.create_publisher(ros_io.SUITE_TOPICS[t], t,
                                              ros_io.qos_for(t, "publish"))
                     for t in wanted}
        conns = [c for c in self.reader.connections if c.topic in self.pubs]
        self.to_ned = ToNed(store, frames)
        self.converted = {c.id for c in conns if c.msgtype in FRAME_FIELDS}
        try:  # every frame id placed before the first message goes out
            for conn, _, raw in self.reader.messages(
                    connections=[c for c in conns if c.id in self.converted]):
                self.to_ned.plan(conn.topic, conn.msgtype, raw)
        except ConfigError as exc:
            self.reader.close()
            raise ConfigError(f"{bag}: {exc}") from None
        self.messages = self.reader.messages(connections=conns)
        self.rate = rate
        self.wait_subscribers = wait_subscribers
        self.matched_at: float | None = None
        self.t0_bag: int | None = None
        self.t0_wall = 0.0
        self.sent = 0
        self.create_timer(0.0, self.pump)
        self.start_diagnostics(declare_and_validate(self, ("diagnostics",)))
        self.get_logger().info(f"replaying {len(wanted)} topics from {bag} at rate {rate}")

    def diagnose(self, report, now: float) -> None:
        report.add(sent=self.sent, rate=self.rate)

    def pump(self) -> None:
        """Publish every message that is due; one message ahead is kept pending."""
        if self.matched_at is None:
            if any(p.get_subscription_count() < self.wait_subscribers
                   for p in self.pubs.values()):
                return
            self.matched_at = time.monotonic()
        if time.monotonic() - self.matched_at < MATCH_SETTLE:
            return  # discovery is asymmetric: let the readers match our writers too
        deadline = time.monotonic() + 0.01
        for conn, stamp, raw in self.messages:
            if self.t0_bag is None:
                self.t0_bag, self.t0_wall = stamp, time.monotonic()
            due = self.t0_wall + (stamp - self.t0_bag) * 1e-9 / self.rate
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(min(delay, 0.05))
            if conn.id in self.converted:
                raw = self.to_ned(conn.topic, conn.msgtype, raw)
            self.pubs[conn.topic].publish(bytes(raw))
            self.sent += 1
            if time.monotonic() > deadline:
                return
        self.get_logger().info(f"replay done: {self.sent} messages")
        self.finish(0)

    def close(self) -> None:
        self.reader.close()


def main(args: list[str] | None = None) -> int:
    argv = sys.argv if args is None else args
    ap = argparse.ArgumentParser(prog="auv-replay", description=__doc__.splitlines()[0])
    ap.add_argument("bag", type=Path)
    ap.add_argument("--rate", type=float, default=1.0, help="playback speed factor")
    ap.add_argument("--topics", nargs="+", default=None, help="only these topics")
    ap.add_argument("--wait-subscribers", type=int, default=0,
                    help="start once every replayed topic has this many subscribers")
    ap.add_argument("--frames", choices=fr.CONVENTIONS, default=None,
                    help="the convention of the state and wrench frames (ned: NED / FRD; enu: "
                         "ENU / FLU, REP-103), in place of the one their frame ids name")
    opts = ap.parse_args(remove_ros_args(argv)[1:])
    if opts.rate <= 0:
        print(f"auv-replay: --rate must be > 0, got {opts.rate}", file=sys.stderr)
        return 2
    if not ((opts.bag / "metadata.yaml").is_file()
            or (opts.bag.is_file() and opts.bag.suffix == ".mcap")):
        print(f"auv-replay: {opts.bag}: not a rosbag2 folder (no metadata.yaml) or an .mcap "
              "file", file=sys.stderr)
        return 2

    return run_node(lambda: ReplayNode(opts.bag, opts.rate, opts.topics, opts.wait_subscribers,
                                       opts.frames), argv)
