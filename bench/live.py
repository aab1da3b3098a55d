"""The live view's cost to the lockstep loop (issue 13): the suite alone, the suite with its
scene publisher (scene_node, which ``--record`` runs too), and the suite with scene_node,
live_bridge and one reading Foxglove client (bench/live_client.py).

The client subscribes to what the shipped layout (docs/foxglove/auv_live.json) shows, as
Foxglove does with it; a second variant subscribes to every channel, a third shows the
layout with the bridge's rate cap off (``live.max_rate`` 0: every message forwarded). The
bridge subscribes over DDS only to the topics a client wants, so the cost follows the view.
The client receives and counts every frame; it does not decode payloads (a viewer decodes
on its own machine). It shares the suite's cores here, unlike a real Foxglove client, so
each run also reports the CPU of every process inside the timed loop.
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

from bench import dds_lockstep
from bench.common import ROOT, DdsSession, python_argv
from bench.dds_lockstep import SuiteRun

LAYOUT = ROOT / "docs" / "foxglove" / "auv_live.json"
CLIENT = Path(__file__).resolve().parent / "live_client.py"
URL_RE = re.compile(r"live view: (ws://[\d.]+:\d+)")
STATE_TOPIC = "/auv/state"


def layout_topics(path: Path = LAYOUT) -> list[str]:
    """Topics of the layout's 3D panels and plot message paths."""
    doc = json.loads(path.read_text())
    topics: list[str] = []
    for panel_id, panel in doc["configById"].items():
        if panel_id.startswith("3D!"):
            topics += list(panel["topics"])
        elif panel_id.startswith("Plot!"):
            topics += [p["value"].split(".")[0] for p in panel["paths"]]
    return list(dict.fromkeys(topics))


def _wait_text(proc, pattern: re.Pattern, timeout: float) -> re.Match | None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        m = pattern.search(proc.stderr() + proc.stdout())
        if m:
            return m
        time.sleep(0.05)
    return None


def scene_only(ses: DdsSession, params: dict) -> int:
    """A ``before_sim`` hook: scene_node alone (one more /auv/state reader)."""
    ses.node("scene_node", params)
    return 1


def live_viewer(topics: list[str] | None, bridge_params: dict | None = None,
                clients: list | None = None):
    """A ``before_sim`` hook for dds_lockstep.run_suite: scene_node, live_bridge (with
    ``bridge_params``) and a client subscribed to ``topics`` (None: every channel), appended
    to ``clients``; returns the extra /auv/state readers the sim must wait for."""
    def start(ses: DdsSession, params: dict) -> int:
        ses.node("scene_node", params)
        bridge = ses.node("live_bridge", {**params, "live.port": 0, **(bridge_params or {})})
        m = _wait_text(bridge, URL_RE, 60.0)
        if m is None:
            raise RuntimeError("live_bridge printed no URL\n" + ses.logs())
        client = ses.start("live_client", python_argv(CLIENT, m.group(1), *(topics or [])))
        if clients is not None:
            clients.append(client)
        if _wait_text(bridge, re.compile(r"serving \[.+\]"), 60.0) is None:
            raise RuntimeError("live_bridge served nothing\n" + ses.logs())
        return 1 + (topics is None or STATE_TOPIC in topics)
    return start


VARIANTS = {  # name -> (client topics, None: every channel; bridge parameters)
    "layout": ("layout", {}),
    "all": (None, {}),
    "uncapped": ("layout", {"live.max_rate": 0.0}),
}


def client_frames(client) -> dict[str, int]:
    """topic -> Message Data frames the bench client received (its last stdout line)."""
    lines = client.stdout().strip().splitlines()
    try:
        return json.loads(lines[-1])["frames"]
    except (IndexError, ValueError, KeyError):
        raise RuntimeError(f"live_client reported no frames\n{client.tail()}") from None


def run_set(workdir: Path, duration: float, i: int
            ) -> tuple[dict[str, SuiteRun], dict[str, dict[str, int]]]:
    """One interleaved set: the suite alone, with scene_node, then each of VARIANTS; the
    runs and the frames each variant's client received per topic."""
    runs = {"alone": dds_lockstep.run_suite(workdir, duration, name=f"live_base{i}"),
            "scene": dds_lockstep.run_suite(workdir, duration, name=f"live_scene{i}",
                                            before_sim=scene_only)}
    frames = {}
    for key, (topics, bridge_params) in VARIANTS.items():
        clients: list = []
        hook = live_viewer(layout_topics() if topics == "layout" else topics, bridge_params,
                           clients)
        runs[key] = dds_lockstep.run_suite(workdir, duration, name=f"live_{key}{i}",
                                           before_sim=hook)
        if runs[key].ok:
            frames[key] = client_frames(clients[0])
    for key, run in runs.items():
        if not run.ok:
            raise RuntimeError(f"live bench run '{key}' failed: {run.error}")
    return runs, frames
