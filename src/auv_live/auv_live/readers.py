"""A viewer's nodes on a CPU diet: subscriptions that no executor dispatches (their owner
takes the raw messages in batches from a timer, as rclpy.wait_for_message takes from its
own subscription), and nodes kept off sim time (no /clock subscription).

The executor's per-message dispatch (an event, a spin, a Python callback) costs about twice
what DDS itself costs to deliver a sample (docs/benchmarks.md, live view); a viewer's nodes
need neither every wake-up nor low latency, and on a shared 2-core machine the saved CPU is
the lockstep loop's.
"""

from __future__ import annotations

import heapq
from typing import Iterable, Iterator

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

from auv_common import ros_io


def on_wall_time(node: Node) -> None:
    """Take ``node`` off sim time. The params file's ``/**: use_sim_time: true`` gives every
    node a /clock subscription, one message per lockstep step that a viewer's node (wall
    time and message stamps only) would wake for and never use."""
    node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, False)])


class PolledReaders:
    """Raw subscriptions on a node of their own (``name``, on wall time) that is never spun."""

    def __init__(self, name: str) -> None:
        self.node = rclpy.create_node(name)
        on_wall_time(self.node)

    def subscribe(self, msg_type: type, topic: str, qos: QoSProfile) -> Subscription:
        return self.node.create_subscription(msg_type, topic, _never_called, qos, raw=True)

    def unsubscribe(self, sub: Subscription) -> None:
        self.node.destroy_subscription(sub)

    def close(self) -> None:
        self.node.destroy_node()


def take(sub: Subscription) -> bytes | None:
    """The oldest message the subscription holds (raw CDR), or None."""
    taken = sub.handle.take_message(sub.msg_type, True)
    return None if taken is None else taken[0]


def take_all(sub: Subscription) -> Iterator[bytes]:
    """Every message the subscription holds, oldest first."""
    while (data := take(sub)) is not None:
        yield data


def by_stamp(batches: Iterable[Iterable[bytes]]) -> Iterator[tuple[int, int, bytes]]:
    """(header stamp [ns], batch index, message) of stamp-ordered batches of stamped
    messages, merged in stamp order (ties: the earlier batch first)."""
    return heapq.merge(*[[(ros_io.cdr_header_stamp_ns(d), i, d) for d in batch]
                         for i, batch in enumerate(batches)])


def _never_called(_data: bytes) -> None:
    """Callback of a polled subscription (no executor calls it)."""
