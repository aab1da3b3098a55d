"""live_bridge: serve the suite's topics live over the Foxglove WebSocket protocol.

One channel per topic of ``live.topics`` (schema encoding ros2msg with the full message
definition, message encoding cdr). While a client is subscribed to a channel, the node
subscribes to the topic as raw CDR and hands each message's bytes to foxglove-sdk unchanged
(no decode / re-encode); the SDK queues up to ``live.backlog`` messages per client and
drops the oldest for a slow one, so the suite never waits for a viewer. Listens on
``live.host`` (127.0.0.1 by default); a busy ``live.port`` stops the node at start (exit 2).
"""

from __future__ import annotations

import time

import foxglove
from auv_bag_tools.recorder import ros_type_name
from auv_common.ros_runtime import SuiteNode, declare_and_validate, run_node
from rclpy.clock import Clock, ClockType

from auv_common import ros_io
from auv_live.bridge import MESSAGE_ENCODING, Demand, ros2msg_schemas, select_topics, start_server

PARAMS = ("live",)
APPLY_PERIOD = 0.05  # s wall between applying client (un)subscriptions to DDS


class LiveBridge(SuiteNode):
    def __init__(self) -> None:
        super().__init__("live_bridge")
        cfg = declare_and_validate(self, PARAMS)
        topics = select_topics(cfg["live.topics"], ros_io.SUITE_TOPICS, ros_io.SCENE_TOPICS)
        self.types = {t: ros_io.SUITE_TOPICS[t] for t in topics}
        schemas = ros2msg_schemas({t: ros_type_name(m) for t, m in self.types.items()})
        self.demand = Demand()
        self.server = start_server(cfg["live.host"], cfg["live.port"], cfg["live.backlog"],
                                   self.demand)
        self.channels = {t: foxglove.Channel(t, schema=schemas[t],
                                             message_encoding=MESSAGE_ENCODING)
                         for t in topics}
        self.subs: dict[str, object] = {}
        self.create_timer(APPLY_PERIOD, self.apply_demand,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.url = f"ws://{cfg['live.host']}:{self.server.port}"
        self.get_logger().info(f"live view: {self.url} ({len(topics)} topics; in Foxglove: "
                               "Open connection > Foxglove WebSocket)")

    def apply_demand(self) -> None:
        """Subscribe to the topics some client wants, drop the others (executor thread)."""
        wanted = self.demand.wanted()
        if wanted is None:
            return
        for topic in sorted(set(self.subs) - wanted):
            self.destroy_subscription(self.subs.pop(topic))
        for topic in sorted(wanted - set(self.subs)):
            log = self.channels[topic].log
            self.subs[topic] = self.create_subscription(
                self.types[topic], topic, lambda data, log=log: log(data, log_time=time.time_ns()),
                ros_io.qos_for(topic, "subscribe"), raw=True)
        self.get_logger().info(f"serving {sorted(self.subs)}")

    def close(self) -> None:
        self.server.stop()
        for channel in self.channels.values():
            channel.close()


def main(args: list[str] | None = None) -> int:
    return run_node(LiveBridge, args)
