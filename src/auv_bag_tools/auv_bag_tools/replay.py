"""auv-replay: publish a recorded suite bag back onto its topics, /clock included.

usage: auv-replay BAG [--rate R] [--topics T [T ...]] [--ros-args ...]
Messages go out as recorded (serialized bytes, no re-encode), paced by their
receive timestamps divided by ``--rate``; recorded /clock messages drive sim time,
so nodes started with use_sim_time follow the bag. Exits 0 at the end of the bag,
2 with a one-line error for an unreadable bag or an unknown topic.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rclpy.utilities import remove_ros_args
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from auv_common import ros_io
from auv_common.config import ConfigError
from auv_common.ros_runtime import SuiteNode, run_node

MATCH_SETTLE = 0.5  # s wall between "subscribers matched" and the first message


class ReplayNode(SuiteNode):
    def __init__(self, bag: Path, rate: float, topics: list[str] | None,
                 wait_subscribers: int) -> None:
        super().__init__("auv_replay")
        self.reader = AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        self.reader.open()
        known = {c.topic for c in self.reader.connections}
        wanted = topics or sorted(known & set(ros_io.SUITE_TOPICS))
        unknown = [t for t in wanted if t not in known or t not in ros_io.SUITE_TOPICS]
        if unknown:
            self.reader.close()
            raise ConfigError(f"--topics: topic {unknown[0]} is not a suite topic "
                              f"recorded in {bag}")
        self.pubs = {t: self.create_publisher(ros_io.SUITE_TOPICS[t], t,
                                              ros_io.qos_for(t, "publish"))
                     for t in wanted}
        conns = [c for c in self.reader.connections if c.topic in self.pubs]
        self.messages = self.reader.messages(connections=conns)
        self.rate = rate
        self.wait_subscribers = wait_subscribers
        self.matched_at: float | None = None
        self.t0_bag: int | None = None
        self.t0_wall = 0.0
        self.sent = 0
        self.create_timer(0.0, self.pump)
        self.get_logger().info(f"replaying {len(wanted)} topics from {bag} at rate {rate}")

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
    opts = ap.parse_args(remove_ros_args(argv)[1:])
    if opts.rate <= 0:
        print(f"auv-replay: --rate must be > 0, got {opts.rate}", file=sys.stderr)
        return 2
    if not ((opts.bag / "metadata.yaml").is_file()
            or (opts.bag.is_file() and opts.bag.suffix == ".mcap")):
        print(f"auv-replay: {opts.bag}: not a rosbag2 folder (no metadata.yaml) or an .mcap "
              "file", file=sys.stderr)
        return 2

    return run_node(lambda: ReplayNode(opts.bag, opts.rate, opts.topics, opts.wait_subscribers),
                    argv)
