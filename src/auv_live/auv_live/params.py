"""The live view's own parameters (live_bridge: ``live.*``, scene_node: ``scene.*``).

A params file holds them beside the core ones (auv_common.config leaves the namespaces it
lists in OWNED_ELSEWHERE to their owner); the nodes validate them with this schema.
"""

from __future__ import annotations

from auv_common.config import SCHEMA, ParamSpec

_gain = dict(lo=0.0, lo_open=True)

LIVE_SCHEMA: dict[str, ParamSpec] = {spec.name: spec for spec in (
    ParamSpec("live.host", str,
              "live_bridge: address the Foxglove WebSocket server listens on "
              "(0.0.0.0 / :: : every interface)",
              choices=("127.0.0.1", "localhost", "::1", "0.0.0.0", "::")),
    ParamSpec("live.port", int, "live_bridge: TCP port (0: any free port)", lo=0, hi=65535),
    ParamSpec("live.topics", str,
              "live_bridge: topics to serve: every suite topic, or the /scene/* ones",
              choices=("all", "scene")),
    ParamSpec("live.backlog", int,
              "live_bridge: messages queued per client before the oldest is dropped",
              lo=1, hi=1_000_000),
    ParamSpec("live.max_rate", float,
              "live_bridge: most messages per topic and wall second forwarded; more are "
              "dropped at the bridge, the newest kept (/sim/status, /suite/events and "
              "/scene/path never; 0: every message) [Hz]", lo=0.0, hi=100_000.0),
    ParamSpec("scene.rate", float, "scene_node: marker rate in sim time [Hz]",
              lo=0.0, lo_open=True, hi=1000.0),
    ParamSpec("scene.path_step", float, "scene_node: path sampling step in s [m]",
              lo=1e-3, hi=100.0),
    ParamSpec("scene.hull_length", float, "scene_node: drawn hull length [m]", **_gain),
    ParamSpec("scene.hull_diameter", float, "scene_node: drawn hull diameter [m]", **_gain),
)}
SCHEMA_WITH_LIVE: dict[str, ParamSpec] = {**SCHEMA, **LIVE_SCHEMA}
