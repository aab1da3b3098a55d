"""The Fast DDS teardown workaround (auv_common.fastdds, docs/reliability.md #9) really detaches
the participant listener: a node whose listener is detached stops learning of new writers."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from devtools.processes import PYTHON, ProcessRunner

CHILD = r'''
import json, sys, time
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from std_msgs.msg import Empty
from auv_common.fastdds import detach_participant_listener
from auv_common.ros_runtime import close_node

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
close_node(a)
close_node(b)
print(json.dumps({"result": result, "seen_after": seen, "teardown": time.monotonic() - t}))
'''


def _run(runner: ProcessRunner, mode: str, timeout: float) -> dict:
    p = runner.start(f"probe_{mode}", [PYTHON, "-c", CHILD, mode, str(timeout)])
    assert runner.wait(p, timeout + 30.0), runner.logs()
    assert p.returncode == 0, runner.logs()
    return json.loads(p.stdout().strip().splitlines()[-1])


@pytest.mark.processes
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



def test_suite_profile_respects_the_users_choice(tmp_path: Path) -> None:
    from auv_common.fastdds import PROFILE, PROFILE_ENV, use_suite_profile

    env: dict[str, str] = {}
    assert use_suite_profile(env) == f"{PROFILE_ENV}={PROFILE}"
    assert env[PROFILE_ENV] == str(PROFILE)
    assert PROFILE.exists()
    mine = tmp_path / "mine.xml"
    env = {PROFILE_ENV: str(mine)}
    assert "the user's" in use_suite_profile(env) and env[PROFILE_ENV] == str(mine)
    env = {PROFILE_ENV: str(PROFILE)}  # a parent set it: the run scripts, the tests' runner
    assert use_suite_profile(env) == f"{PROFILE_ENV}={PROFILE}"


@pytest.mark.processes
def test_every_process_a_runner_starts_gets_the_suite_profile(tmp_path: Path) -> None:
    """Scripts a test starts (probes, injectors) discover like the nodes: the suite's profile
    (announcements every 0.5 s, not Fast DDS's 3 s) unless the caller's environment names one."""
    from auv_common.fastdds import PROFILE, PROFILE_ENV

    want = os.environ.get(PROFILE_ENV) or str(PROFILE)
    with ProcessRunner(tmp_path / "dds") as runner:
        p = runner.start("env", [PYTHON, "-c", f"import os; print(os.environ[{PROFILE_ENV!r}])"])
        assert runner.wait(p, 60.0) and p.returncode == 0, runner.logs()
    assert p.stdout().strip() == want


ACK = r'''
import json, statistics, sys, time
import rclpy
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from auv_common.fastdds import use_suite_profile
from auv_common.ros_runtime import close_node
import os
role = sys.argv[1]
if len(sys.argv) > 2 and sys.argv[2] == "suite":
    os.environ.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    use_suite_profile(os.environ)  # what run_node does before rclpy.init
rclpy.init()
node = rclpy.create_node(f"ack_{role}")
qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                 reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
if role == "sub":
    node.create_subscription(String, "/ack_probe", lambda m: None, qos)
    while True:
        rclpy.spin_once(node, timeout_sec=0.05)
pub = node.create_publisher(String, "/ack_probe", qos)
while pub.get_subscription_count() < 1:
    rclpy.spin_once(node, timeout_sec=0.05)
waits = []
for _ in range(7):
    pub.publish(String(data="x"))
    t = time.monotonic()
    pub.wait_for_all_acked(Duration(seconds=5))
    waits.append(time.monotonic() - t)
    time.sleep(0.13)
print(json.dumps({"median": statistics.median(waits), "waits": waits}), flush=True)
close_node(node)
'''


@pytest.mark.processes
def test_suite_profile_acknowledges_within_its_heartbeat(tmp_path: Path) -> None:
    """A writer under the suite's profile hears back within its 50 ms heartbeat; under Fast DDS's
    defaults (3 s) the same wait takes many times longer. Both are measured here, side by side."""
    empty = tmp_path / "defaults.xml"
    empty.write_text('<?xml version="1.0" encoding="UTF-8" ?>\n'
                     '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"/>\n')
    medians = {}
    with ProcessRunner(tmp_path / "dds") as runner:
        sub = runner.start("ack_sub", [PYTHON, "-c", ACK, "sub"],
                           env={"FASTRTPS_DEFAULT_PROFILES_FILE": str(empty)})
        for kind in ("suite", "defaults"):
            env = {} if kind == "suite" else {"FASTRTPS_DEFAULT_PROFILES_FILE": str(empty)}
            p = runner.start(f"ack_pub_{kind}", [PYTHON, "-c", ACK, "pub", kind], env=env)
            assert runner.wait(p, 120.0) and p.returncode == 0, runner.logs()
            medians[kind] = json.loads(p.stdout().strip().splitlines()[-1])["median"]
        assert sub.running, runner.logs()
    assert medians["suite"] * 5 < medians["defaults"], medians


def test_every_helper_process_closes_its_node_through_the_suite() -> None:
    """A helper script (test, bench, devtools) that makes an rclpy node ends it with
    ``ros_runtime.close_node``, not at interpreter exit, where the Fast DDS teardown livelock
    can hang it when a peer leaves at the same moment (docs/reliability.md #32)."""
    root = Path(__file__).resolve().parents[1]
    reproducer = root / "devtools" / "fastdds_livelock" / "victim.py"  # hangs on purpose
    files = [f for d in ("tests", "bench", "devtools", "scripts") for f in (root / d).rglob("*.py")
             if f != reproducer]
    init, close = "rclpy." + "init(", "close_" + "node("  # not spelled here: this file counts
    makers = [f for f in files if init in f.read_text()]
    assert len(makers) >= 5, f"helper scripts found: {makers}; the search is broken"
    bare = [str(f.relative_to(root)) for f in makers
            if f.read_text().count(close) < f.read_text().count(init)]
    assert not bare, f"rclpy.init without close_node: {bare}"
