"""The live bridge's core: which topics, their ros2msg schemas, the Foxglove server, and
which topics clients want. No rclpy here (foxglove-sdk and rosbags only).

Clients subscribe per channel; the node subscribes to a DDS topic only while at least one
client wants it, so an idle view costs the suite nothing but the advertisement.
"""

from __future__ import annotations

import threading
from typing import Iterable, Mapping

import foxglove
from rosbags.typesys import Stores, get_typestore

from auv_common.config import ConfigError

SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"


def select_topics(spec: str, known: Iterable[str], scene: Iterable[str]) -> list[str]:
    """The topics named by ``live.topics`` (validated by the schema): 'all' the known ones,
    'scene' those of ``scene`` only."""
    known = list(known)
    if spec == "scene":
        return [t for t in known if t in set(scene)]
    if spec == "all":
        return known
    raise ConfigError(f"parameter 'live.topics' = {spec!r}: allowed 'all', 'scene'")


def ros2msg_schemas(type_names: Mapping[str, str]) -> dict[str, foxglove.Schema]:
    """topic -> Schema with the full message definition, as rosbags writes it into an MCAP
    (the recorder's bag has the same text)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    return {topic: foxglove.Schema(name=name, encoding=SCHEMA_ENCODING,
                                   data=store.generate_msgdef(name, ros_version=2)[0].encode())
            for topic, name in type_names.items()}


class Demand:
    """Client subscriptions per topic, updated from the server's threads and read by the
    node's executor thread (the only one that touches rclpy)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._count: dict[str, int] = {}
        self._dirty = False

    def on_subscribe(self, client: object, channel: object) -> None:
        with self._lock:
            self._count[channel.topic] = self._count.get(channel.topic, 0) + 1
            self._dirty = True

    def on_unsubscribe(self, client: object, channel: object) -> None:
        with self._lock:
            self._count[channel.topic] = max(0, self._count.get(channel.topic, 0) - 1)
            self._dirty = True

    def wanted(self) -> set[str] | None:
        """The topics with at least one client, or None when nothing changed since last call."""
        with self._lock:
            if not self._dirty:
                return None
            self._dirty = False
            return {t for t, n in self._count.items() if n > 0}


class RateCap:
    """Per-topic forwarding cap in wall time: at most one message per ``1 / max_rate`` s and
    topic. The node reads a capped topic through a DDS reader that keeps only the newest
    sample and takes it when :meth:`due` says the topic's period is over, so messages over
    the cap are dropped before any Python or SDK call and the newest is what goes out
    (a stream's last message too). ``max_rate`` 0 and the ``exempt`` topics are not capped
    (every message forwarded). Times are ns of the clock that stamps the frames' log time,
    so their spacing shows the cap; a clock stepped back restarts the period."""

    def __init__(self, max_rate: float, exempt: Iterable[str] = ()) -> None:
        self.period_ns = round(1e9 / max_rate) if max_rate > 0 else 0
        self.exempt = frozenset(exempt)
        self._last: dict[str, int] = {}  # topic -> ns of its last forwarded message

    def capped(self, topic: str) -> bool:
        return bool(self.period_ns) and topic not in self.exempt

    def due(self, topic: str, now_ns: int) -> bool:
        """True when ``topic`` may forward a message at ``now_ns``."""
        last = self._last.get(topic)
        return last is None or not 0 <= now_ns - last < self.period_ns

    def sent(self, topic: str, now_ns: int) -> None:
        self._last[topic] = now_ns


def start_server(host: str, port: int, backlog: int, listener: Demand,
                 name: str = "auv live_bridge") -> foxglove.WebSocketServer:
    """Start the Foxglove WebSocket server; a busy port or bad address is a ConfigError."""
    try:
        return foxglove.start_server(name=name, host=host, port=port, server_listener=listener,
                                     message_backlog_size=backlog)
    except RuntimeError as exc:
        reason = str(exc).removeprefix("FoxgloveError: ")
        if "in use" in reason:
            raise ConfigError(f"parameter 'live.port' = {port}: port {port} on {host} is busy "
                              f"({reason}); choose another with -p live.port:=N "
                              "(0: any free port)") from None
        raise ConfigError(f"parameter 'live.host' = {host!r}, 'live.port' = {port}: cannot "
                          f"listen there ({reason})") from None
