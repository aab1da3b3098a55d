"""The Fast DDS teardown workaround (auv_common.fastdds, docs/reliability.md #9) really detaches
the participant listener: a node whose listener is detached stops learning of new writers."""

from __future__ import annotations

import json
from pathlib import Path

from devtools.processes import PYTHON, ProcessRunner

CHILD = r'''
import json, sys, time
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from std_msgs.msg import Empty
from auv_common.fastdds import detach_participant_listener

detach, timeout = sys.argv[1] == "detach", float(sys.argv[2])
ctx_a, ctx_b = Context(), Context()
rclpy.init(context=ctx_a)
rclpy.init(context=ctx_b)
a = Node("watcher", context=ctx_a)  # own context: own participant, own graph cache
result = detach_participant_listener(a) if detach else "not called"
b = Node("talker", context=ctx_b)
b.create_publisher(Empty, "/fastdds_probe", 1)
t0 = time.monotonic()
seen = None
while time.monotonic() - t0 < timeout:
    if a.count_publishers("/fastdds_probe") > 0:
        seen = time.monotonic() - t0
        break
    time.sleep(0.01)
t = time.monotonic()
a.destroy_node()
b.destroy_node()
print(json.dumps({"result": result, "seen_after": seen, "teardown": time.monotonic() - t}))
'''


def _run(runner: ProcessRunner, mode: str, timeout: float) -> dict:
    p = runner.start(f"probe_{mode}", [PYTHON, "-c", CHILD, mode, str(timeout)])
    assert runner.wait(p, timeout + 30.0), runner.logs()
    assert p.returncode == 0, runner.logs()
    return json.loads(p.stdout().strip().splitlines()[-1])


def test_detached_listener_stops_graph_updates(tmp_path: Path) -> None:
    with ProcessRunner(tmp_path) as runner:
        control = _run(runner, "keep", 20.0)
        assert control["result"] == "not called"
        assert control["seen_after"] is not None, f"the graph never showed the writer: {control}"
        # the control shows how long discovery of the writer took here; give the detached
        # watcher five times that (at least 1 s) to show it was not merely slow
        window = max(1.0, 5.0 * control["seen_after"])
        detached = _run(runner, "detach", window)
    assert detached["result"] == "detached"
    assert detached["seen_after"] is None, (
        f"a detached listener still updated the graph after {detached['seen_after']:.3f} s")


def test_skipped_on_another_rmw(monkeypatch) -> None:
    import auv_common.fastdds as fastdds

    monkeypatch.setattr(fastdds, "get_rmw_implementation_identifier", lambda: "rmw_zenoh_cpp")
    assert fastdds.detach_participant_listener(object()) == "skipped: RMW is rmw_zenoh_cpp"

