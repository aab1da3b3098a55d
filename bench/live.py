"""The live view's cost to the lockstep loop (issue 13): the suite alone against the suite
with scene_node, live_bridge and one reading Foxglove client (bench/live_client.py).

The client subscribes to what the shipped layout (docs/foxglove/auv_live.json) shows, as
Foxglove does with it; a second variant subscribes to every channel. The bridge subscribes
over DDS only to the topics a client wants, so the cost follows the view.
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

from bench import dds_lockstep
from bench.common import ROOT, DdsSession, python_argv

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


def live_viewer(topics: list[str] | None):
    """A ``before_sim`` hook for dds_lockstep.run_suite: scene_node, live_bridge and a
    client subscribed to ``topics`` (None: every channel); returns the extra /auv/state
    readers the sim must wait for."""
    def start(ses: DdsSession, params: dict) -> int:
        ses.node("scene_node", params)
        bridge = ses.node("live_bridge", {**params, "live.port": 0})
        m = _wait_text(bridge, URL_RE, 60.0)
        if m is None:
            raise RuntimeError("live_bridge printed no URL\n" + ses.logs())
        ses.start("live_client", python_argv(CLIENT, m.group(1), *(topics or [])))
        if _wait_text(bridge, re.compile(r"serving \[.+\]"), 60.0) is None:
            raise RuntimeError("live_bridge served nothing\n" + ses.logs())
        return 1 + (topics is None or STATE_TOPIC in topics)
    return start


def run_pair(workdir: Path, duration: float, i: int) -> dict[str, dds_lockstep.SuiteRun]:
    """One interleaved set: the suite alone, with the layout's view, with every channel."""
    runs = {"alone": dds_lockstep.run_suite(workdir, duration, name=f"live_base{i}"),
            "layout": dds_lockstep.run_suite(workdir, duration, name=f"live_layout{i}",
                                             before_sim=live_viewer(layout_topics())),
            "all": dds_lockstep.run_suite(workdir, duration, name=f"live_all{i}",
                                          before_sim=live_viewer(None))}
    for key, run in runs.items():
        if not run.ok:
            raise RuntimeError(f"live bench run '{key}' failed: {run.error}")
    return runs
