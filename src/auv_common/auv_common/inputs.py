"""A node's inputs of one stamp, gathered from separate topics (ROS-free).

The controller's state and guidance messages of stamp k come on four topics or more, the
guidance's state and water track on two, in any order. The first
message of a topic and stamp is kept: a later one of that stamp (a re-sent copy, or a stale
message that carries the stamp of a set still being gathered) never replaces it. Stamps at or
before the last completed set are not gathered again; a state of exactly that stamp is a
re-published one, which the node answers with the wrench it sent for it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

COMPLETE, PENDING, REPEAT, STALE, DUPLICATE = "complete", "pending", "repeat", "stale", "duplicate"


class Offer(NamedTuple):
    kind: str  # one of COMPLETE, PENDING, REPEAT, STALE, DUPLICATE
    parts: dict[str, Any] | None = None  # the whole set, topic -> message (COMPLETE only)
    kept: Any = None  # the message kept for that topic and stamp (DUPLICATE only)


class StampedInputs:
    """One message per topic for each stamp; a set is complete once every topic has one."""

    def __init__(self, topics: Sequence[str], state_topic: str) -> None:
        self.topics = tuple(topics)
        self.state_topic = state_topic
        self.pending: dict[int, dict[str, Any]] = {}
        self.last_t_ns = -1  # stamp of the last complete set

    def offer(self, topic: str, t_ns: int, msg: Any) -> Offer:
        """Take ``msg`` of ``topic`` stamped ``t_ns``; what it made of it."""
        if t_ns <= self.last_t_ns:
            return Offer(REPEAT if t_ns == self.last_t_ns and topic == self.state_topic
                         else STALE)
        parts = self.pending.setdefault(t_ns, {})
        if topic in parts:
            return Offer(DUPLICATE, kept=parts[topic])
        parts[topic] = msg
        if len(parts) < len(self.topics):
            return Offer(PENDING)
        for old in [k for k in self.pending if k <= t_ns]:
            del self.pending[old]
        self.last_t_ns = t_ns
        return Offer(COMPLETE, parts)
