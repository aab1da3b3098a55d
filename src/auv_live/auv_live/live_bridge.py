"""live_bridge: serve the suite's topics live over the Foxglove WebSocket protocol.

One channel per topic of ``live.topics`` (schema encoding ros2msg with the full message
definition, message encoding cdr). While a client is subscribed to a channel, the node
subscribes to the topic as raw CDR and hands each message's bytes to foxglove-sdk unchanged
(no decode / re-encode). At most ``live.max_rate`` messages per topic and wall second are
forwarded (auv_live.bridge.RateCap): a capped topic is read through a best-effort DDS
reader that keeps only its newest sample, taken by a timer once the topic's period is over,
so the messages over the cap are dropped inside DDS, before any Python or SDK call, and
the newest is kept. /sim/status, /suite/events and /scene/path, and every topic with
``live.max_rate`` 0, are read reliably and forwarded message by message. The per-message
Python work of a full-rate reader is what a live view cost the lockstep loop on a 2-core
machine (docs/benchmarks.md). The SDK queues up to ``live.backlog`` messages per client
and drops the oldest for a slow one, so the suite never waits for a viewer. Listens on
``live.host`` (127.0.0.1 by default); a busy ``live.port`` stops the node at start (exit 2).
"""

from __future__ import annotations

import time

import foxglove
from rclpy.clock import Clock, ClockType

from auv_bag_tools.recorder import ros_type_name
from auv_common import ros_io
from auv_common.ros_runtime import SuiteNode, declare_and_validate, run_node
from auv_live.bridge import (
    MESSAGE_ENCODING,
    Demand,
    RateCap,
    ros2msg_schemas,
    select_topics,
    start_server,
)
from auv_live.params import SCHEMA_WITH_LIVE
from auv_live.readers import PolledReaders, on_wall_time, take

PARAMS = ("live", "diagnostics")
APPLY_PERIOD = 0.05  # s wall, longest between applying client (un)subscriptions to DDS


class LiveBridge(SuiteNode):
    def __init__(self) -> None:
        super().__init__("live_bridge")
        on_wall_time(self)  # its clock is the frames' log time, never /clock
        cfg = declare_and_validate(self, PARAMS, SCHEMA_WITH_LIVE)
        topics = select_topics(cfg["live.topics"], ros_io.SUITE_TOPICS, ros_io.SCENE_TOPICS)
        self.types = {t: ros_io.SUITE_TOPICS[t] for t in topics}
        schemas = ros2msg_schemas({t: ros_type_name(m) for t, m in self.types.items()})
        self.demand = Demand()
        self.server = start_server(cfg["live.host"], cfg["live.port"], cfg["live.backlog"],
                                   self.demand)
        self.channels = {t: foxglove.Channel(t, schema=schemas[t],
                                             message_encoding=MESSAGE_ENCODING)
                         for t in topics}
        self.subs: dict[str, object] = {}  # topic -> its subscription (on self or reader)
        self.cap = RateCap(cfg["live.max_rate"], ros_io.UNCAPPED_TOPICS)
        self.readers = PolledReaders("live_bridge_reader")  # capped topics: poll() takes
        # one timer (each wake-up costs the shared cores): a newest sample waits at most
        # half a period past its due
        period = min(APPLY_PERIOD, 0.5e-9 * self.cap.period_ns or APPLY_PERIOD)
        self.create_timer(period, self.tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.url = f"ws://{cfg['live.host']}:{self.server.port}"
        self.start_diagnostics(cfg)
        self.get_logger().info(f"live view: {self.url} ({len(topics)} topics; in Foxglove: "
                               "Open connection > Foxglove WebSocket)")

    def tick(self) -> None:
        self.apply_demand()
        if self.cap.period_ns:
            self.poll()

    def apply_demand(self) -> None:
        """Subscribe to the topics some client wants, drop the others (executor thread)."""
        wanted = self.demand.wanted()
        if wanted is None:
            return
        for topic in sorted(set(self.subs) - wanted):
            sub = self.subs.pop(topic)
            if self.cap.capped(topic):
                self.readers.unsubscribe(sub)
            else:
                self.destroy_subscription(sub)
        for topic in sorted(wanted - set(self.subs)):
            if self.cap.capped(topic):
                self.subs[topic] = self.readers.subscribe(self.types[topic], topic,
                                                          ros_io.QOS_VIEWER)
            else:
                log = self.channels[topic].log
                self.subs[topic] = self.create_subscription(
                    self.types[topic], topic,
                    lambda data, log=log: log(data, log_time=time.time_ns()),
                    ros_io.qos_for(topic, "subscribe"), raw=True)
        self.get_logger().info(f"serving {sorted(self.subs)}")

    def poll(self) -> None:
        """Forward the newest sample of each capped topic whose period is over."""
        now = time.time_ns()  # one reading: the cap's clock is the frames' log time
        for topic, sub in self.subs.items():
            if self.cap.capped(topic) and self.cap.due(topic, now):
                data = take(sub)
                if data is not None:
                    self.cap.sent(topic, now)
                    self.channels[topic].log(data, log_time=now)

    def close(self) -> None:
        self.server.stop()
        self.readers.close()
        for channel in self.channels.values():
            channel.close()


def main(args: list[str] | None = None) -> int:
    return run_node(LiveBridge, args)
