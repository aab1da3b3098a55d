"""recorder: write every suite topic to a rosbag2 folder (MCAP storage) as received.

Usage: recorder --out DIR [--ros-args ...]. Serialized bytes from raw subscriptions
go straight into the bag (no decode / re-encode). A chunk is closed at least every
``--flush`` wall seconds so a crash loses little: by a timer while messages are few, and
before writing a message once the period has passed (a recorder that fell behind works off
a backlog of queued messages, ahead of which its timer cannot run). On /sim/status "done" (or an
envelope end) the recorder keeps listening for ``--grace`` seconds, then closes the
bag and exits 0; SIGINT / SIGTERM also close it cleanly. It logs "receiving" once, at the
first message of the run (any topic but /diagnostics and /parameter_events).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.serialization import deserialize_message
from rclpy.utilities import remove_ros_args
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from auv_common import health, ros_io
from auv_common.ros_runtime import SuiteNode, declare_3d, declare_and_validate, run_node

# Parameters stored in the bag's metadata custom_data (auv.<name>) for the evaluator.
RUN_INFO = ("controller.law", "scenario.duration", "scenario.t_ss", "sim.dt", "sim.mode",
            "guidance.U_d", "path.type", "plant.model")
RUN_INFO3 = ("path3d.type", "control3d.law")  # ... and a 3-D mission's (auv_common.params3d)


# Topics every node (this recorder too) publishes whatever the run does: not "receiving".
HOUSEKEEPING = (ros_io.TOPIC_DIAGNOSTICS, ros_io.TOPIC_PARAMETER_EVENTS)


def ros_type_name(msg_type: type) -> str:
    """'nav_msgs/msg/Odometry' for the Odometry class."""
    module = msg_type.__module__.split(".")[0]
    return f"{module}/msg/{msg_type.__name__}"


class BagWriter:
    """A rosbag2 MCAP writer for the suite topics, flushing chunks on demand."""

    def __init__(self, path: Path, topics: dict[str, type],
                 custom_data: dict[str, str] | None = None) -> None:
        typestore = get_typestore(Stores.ROS2_JAZZY)
        self.writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        for key, value in (custom_data or {}).items():
            self.writer.set_custom_data(key, value)
        self.writer.open()
        self.connections = {topic: self.writer.add_connection(
            topic, ros_type_name(t), typestore=typestore) for topic, t in topics.items()}
        self.counts = dict.fromkeys(topics, 0)
        self.closed = False

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        self.writer.write(self.connections[topic], timestamp_ns, data)
        self.counts[topic] += 1

    def flush(self) -> None:
        """Close the pending MCAP chunk and push it to the OS (bounds loss on a crash)."""
        storage = self.writer.storage
        if storage is not None and storage.chunk.bio.tell():  # rosbags McapWriter internals
            storage.close_chunk()
            storage.bio.flush()

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.writer.close()


class RecorderNode(SuiteNode):
    """Records until the run's end: ``grace`` s after the final status, once every writer the
    graph shows on a suite topic has been matched (its transient-local history received) and
    the last state has its controller's answer, at most ``MATCH_WAIT`` s more. Discovery under
    load can match a writer after the run ended, and answer the last state after the grace."""

    MATCH_WAIT = 5.0  # s after the grace at most, waiting for writers still unmatched

    def __init__(self, out: Path, flush_period: float, grace: float,
                 wait_for: tuple[str, ...] = ()) -> None:
        super().__init__("recorder")
        run_info = declare_and_validate(self, RUN_INFO)
        cfg3 = declare_3d(self)  # a 3-D mission: its path type and law too
        run_info.update({k: cfg3[k] for k in RUN_INFO3 if cfg3})
        diagnostics = declare_and_validate(self, ("diagnostics",))
        self.bag = BagWriter(out, ros_io.SUITE_TOPICS,
                             {f"auv.{k}": str(v) for k, v in run_info.items()})
        self.grace = grace
        self.flush_period = flush_period  # s wall
        self.flushed_at = time.monotonic()
        self.done_at: float | None = None
        self.matched = dict.fromkeys(ros_io.SUITE_TOPICS, 0)  # matched writers per topic
        self.last_match = time.monotonic()
        # With wait_for, /auv/state is subscribed last, once every topic in it has a matched
        # writer: a lockstep sim counts this recorder among its state subscribers, so the run
        # cannot start before the recorder has matched the other nodes' writers. Without it a
        # loaded machine matched a writer more than its 1000-sample history late.
        self.wait_for = tuple(wait_for)
        if self.wait_for and run_info["plant.model"] != "paper":  # its sim and controller
            self.wait_for += tuple(t for t in ros_io.ACTUATED_TOPICS if t not in self.wait_for)
        for topic in ros_io.SUITE_TOPICS:
            if topic != ros_io.TOPIC_STATE or not self.wait_for:
                self.subscribe(topic)
        self.receiving = False
        self.sim_seen = False  # a /sim/status writer was matched once
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(flush_period, self.on_flush, clock=self.steady)
        self.create_timer(0.05, self.on_tick, clock=self.steady)
        self.last_state_ns = -1  # stamp of the last /auv/state recorded
        self.last_answer_ns = -1  # ... of the last /cmd/wrench (the controller's answer)
        self.lost = health.PeriodCounter()  # messages DDS reports lost to this recorder
        self.written = health.PeriodCounter()
        self.start_diagnostics(diagnostics)
        self.get_logger().info(f"recording {len(ros_io.SUITE_TOPICS)} topics to {out}")

    def subscribe(self, topic: str) -> None:
        events = SubscriptionEventCallbacks(
            matched=lambda info: self.on_matched(topic, info.current_count),
            message_lost=lambda info: self.on_lost(topic, info.total_count_change))
        self.create_subscription(ros_io.SUITE_TOPICS[topic], topic,
                                 lambda data: self.on_raw(topic, data),
                                 ros_io.qos_for(topic, "record"), raw=True,
                                 event_callbacks=events)

    def on_matched(self, topic: str, count: int) -> None:
        if count > self.matched[topic]:
            self.last_match = time.monotonic()
        self.matched[topic] = count

    def on_lost(self, topic: str, count: int) -> None:
        self.lost.add(count)
        self.get_logger().warning(f"{count} messages on {topic} lost before they reached "
                                  "the recorder", throttle_duration_sec=1.0)

    def diagnose(self, report: health.Health, now: float) -> None:
        written = self.written.take()
        report.add(written=self.written.total, written_in_period=written,
                   topics=sum(1 for n in self.bag.counts.values() if n))
        report.measure("dropped", float(self.lost.total), self.limits["dropped"],
                       "{v:.0f} messages lost before the recorder (DDS)")
        missing = self.unmatched()
        if missing and self.receiving:
            report.add(unmatched=", ".join(missing))

    def join_state(self) -> None:
        """Subscribe to the state once every --wait-for topic has a matched writer (from the
        timer: an entity created inside the matched-event callback froze the EventsExecutor)."""
        if self.wait_for and all(self.matched[t] for t in self.wait_for):
            self.wait_for = ()
            self.get_logger().info("writers matched on every --wait-for topic; subscribing "
                                   f"to {ros_io.TOPIC_STATE}")
            self.subscribe(ros_io.TOPIC_STATE)

    def on_raw(self, topic: str, data: bytes) -> None:
        now = time.monotonic()
        if now - self.flushed_at >= self.flush_period:  # docs/reliability.md #35
            self.on_flush()
        self.bag.write(topic, time.time_ns(), data)
        self.written.add()
        if topic == ros_io.TOPIC_STATE:
            self.last_state_ns = ros_io.cdr_header_stamp_ns(data)
        elif topic == ros_io.TOPIC_WRENCH:
            self.last_answer_ns = max(self.last_answer_ns, ros_io.cdr_header_stamp_ns(data))
        self.last_activity = now
        if not self.receiving and topic not in HOUSEKEEPING:
            self.receiving = True
            self.get_logger().info(f"receiving (first message on {topic})")
        if topic == ros_io.TOPIC_STATUS and self.done_at is None:
            self.sim_seen = True
            if deserialize_message(data, ros_io.String).data != ros_io.STATUS_RUNNING:
                self.done_at = now

    def on_flush(self) -> None:
        self.flushed_at = time.monotonic()
        self.bag.flush()
        self.watch_sim()

    def watch_sim(self) -> None:
        """A sim that left without a final status reaching us also ends the run."""
        if self.count_publishers(ros_io.TOPIC_STATUS):
            self.sim_seen = True
        elif self.sim_seen and self.done_at is None:
            self.get_logger().warning("the sim's /sim/status writer left without a final "
                                      "status: ending the recording")
            self.done_at = time.monotonic()

    def unmatched(self) -> list[str]:
        """Suite topics with more writers in the graph than this recorder has matched."""
        return [t for t in ros_io.SUITE_TOPICS if self.count_publishers(t) > self.matched[t]]

    def unanswered(self) -> bool:
        """The last state recorded has no answer yet from a controller this recorder hears."""
        return (self.matched[ros_io.TOPIC_WRENCH] > 0
                and self.last_answer_ns < self.last_state_ns)

    def on_tick(self) -> None:
        self.join_state()
        if self.done_at is None:
            return
        now = time.monotonic()
        if now - max(self.done_at, self.last_match) < self.grace:
            return
        if self.unanswered():  # a loaded machine: the last answers come after the grace
            if now - self.done_at <= self.grace + self.MATCH_WAIT:
                return
            self.get_logger().warning(f"the last state (t_ns={self.last_state_ns}) got no "
                                      f"{ros_io.TOPIC_WRENCH} within {self.MATCH_WAIT} s: the "
                                      "bag ends without its answer")
            self.last_answer_ns = self.last_state_ns
        missing = self.unmatched()
        if not missing:
            self.finish(0)
        elif now - self.done_at > self.grace + self.MATCH_WAIT:
            self.get_logger().warning(f"writers on {', '.join(missing)} never matched (QoS "
                                      "not transient local?): their messages are not in the bag")
            self.finish(0)

    def close(self) -> None:
        self.bag.close()
        total = sum(self.bag.counts.values())
        self.get_logger().info(f"bag closed: {total} messages")


def main(args: list[str] | None = None) -> int:
    argv = sys.argv if args is None else args
    ap = argparse.ArgumentParser(prog="recorder", description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="bag folder to create")
    ap.add_argument("--flush", type=float, default=0.5, help="chunk flush period [s wall]")
    ap.add_argument("--grace", type=float, default=0.25,
                    help="seconds to keep recording after the run ends")
    ap.add_argument("--wait-for", nargs="+", default=[], metavar="TOPIC",
                    help="subscribe to /auv/state only once these topics have a matched writer "
                         "(run_nodes.sh: every topic the run's other nodes publish)")
    opts = ap.parse_args(remove_ros_args(argv)[1:])
    unknown = [t for t in opts.wait_for if t not in ros_io.SUITE_TOPICS or t == ros_io.TOPIC_STATE]
    if unknown:
        print(f"recorder: --wait-for {unknown[0]}: not a suite topic other than "
              f"{ros_io.TOPIC_STATE}", file=sys.stderr)
        return 2
    if opts.out.exists():
        print(f"recorder: --out {opts.out} exists already; refusing to overwrite",
              file=sys.stderr)
        return 2
    opts.out.parent.mkdir(parents=True, exist_ok=True)
    return run_node(lambda: RecorderNode(opts.out, opts.flush, opts.grace,
                                         tuple(opts.wait_for)), argv, drain=0.5)
