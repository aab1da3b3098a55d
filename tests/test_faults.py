"""Faults and bad input injected into real node processes (issue: faults and bad input).

Every test runs on its own ROS_DOMAIN_ID through ``DdsRunner``, which always stops what
it started.
"""

from __future__ import annotations

import json
import math
import re
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from auv_common.events import parse_wrench_wait
from auv_evaluation.bag import ACTUATED, REQUIRED_TOPICS, read_bag, trajectory
from dds_helpers import (
    PYTHON,
    RUN_NODES,
    VENV_BIN,
    DdsRunner,
    missing_steps,
    odom_state,
    read_mcap,
    recorder_args,
)

pytestmark = pytest.mark.processes  # every test here starts nodes or scripts

FAST = {"sim.wrench_timeout": 0.5}


def _evaluate(bag: Path, out: Path, *extra: str) -> dict:
    r = subprocess.run([str(VENV_BIN / "auv-evaluate"), str(bag), "--out", str(out),
                        "--no-figures", *extra], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads((out / "metrics.json").read_text())[0]


# ------------------------------------------------------------------ 1. parameters


@pytest.mark.parametrize(("exe", "param", "value", "allowed"), [
    ("sim_node", "plant.m11", "-1.0", "(0, inf]"),
    ("sim_node", "sim.dt", "5.0", "[0.0001, 1]"),
    ("sim_node", "sim.mode", "fast", "'lockstep', 'realtime'"),
    ("los_guidance_node", "path.type", "spiral", "'tanh', 'line', 'sine', 'waypoints'"),
    ("los_guidance_node", "guidance.delta_z", "0.0", "(0, inf]"),
    ("fsmc_controller_node", "controller.law", "pid", "'smc', 'fsmc', 'smc_bl', 'robust'"),
    ("fsmc_controller_node", "controller.k3", "nan", "(0, inf]"),
    ("fsmc_controller_node", "nominal.d33", "-3.0", "[0, inf]"),
])
def test_bad_parameter_stops_the_node_naming_it(runner, exe, param, value, allowed):
    p = runner.start(exe, [VENV_BIN / exe, "--ros-args", "--params-file",
                           str(Path(__file__).resolve().parents[1] / "src" / "auv_bringup"
                               / "config" / "paper_scenario.yaml"), "-p", f"{param}:={value}"])
    assert runner.wait(p, 15), "node did not stop on a bad parameter"
    assert p.rc == 2
    lines = [line for line in p.stderr().splitlines() if "bad configuration" in line]
    assert len(lines) == 1, p.stderr()
    assert f"'{param}'" in lines[0] and value in lines[0], lines[0]
    assert lines[0].endswith(allowed), lines[0]  # the whole range: every law, every path


def test_missing_params_file_parameter_is_named(runner, tmp_path):
    cfg = tmp_path / "partial.yaml"
    cfg.write_text("/**:\n  ros__parameters:\n    sim: {dt: 0.01}\n")
    p = runner.start("sim", [VENV_BIN / "sim_node", "--ros-args", "--params-file", str(cfg)])
    assert runner.wait(p, 15) and p.rc == 2
    assert "is missing" in p.stderr()


def test_unknown_executor_stops_the_node_naming_it(runner):
    p = runner.start("sim", [VENV_BIN / "sim_node", "--ros-args", "--params-file",
                             str(Path(__file__).resolve().parents[1] / "src" / "auv_bringup"
                                 / "config" / "paper_scenario.yaml")],
                     env={"AUV_EXECUTOR": "multi"})
    assert runner.wait(p, 15) and p.rc == 2
    lines = [line for line in p.stderr().splitlines() if "bad configuration" in line]
    assert len(lines) == 1 and "AUV_EXECUTOR='multi'" in lines[0], p.stderr()


# ------------------------------------------------------------------ 2. bad messages

INJECTOR = r"""
import math, sys, time
import rclpy
from auv_common import ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('injector')
pub_s = node.create_publisher(ros_io.Odometry, ros_io.TOPIC_STATE, ros_io.QOS_PUBLISH)
pub_w = node.create_publisher(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH, ros_io.QOS_PUBLISH)
sent = [0]
def on_clock(msg):
    t_ns = ros_io.stamp_ns(msg.clock)
    if t_ns < float(sys.argv[2]) * 1e9 or (t_ns // 10_000_000) % 25:
        return  # from t = argv[2] (after the initial transient), every 0.25 s
    # the real state's own stamp: a later one would make guidance drop the real state as
    # older, and the lockstep loop wait for it for ever (docs/reliability.md #28)
    m = ros_io.state_msg(t_ns, [1.0, 10.0, 0.1, 2.0, 0.0, 0.0])
    m.header.frame_id = 'injected_ned'  # a convention auv-evaluate can place
    bad = float('nan') if sent[0] % 2 else float('inf')
    fields = [m.pose.pose.position, m.twist.twist.linear, m.twist.twist.angular]
    setattr(fields[sent[0] % 3], ('x', 'z', 'y')[sent[0] % 3], bad)
    pub_s.publish(m)
    w = ros_io.wrench_msg(t_ns, float('nan'), 1.0)
    w.header.frame_id = 'injected_frd'
    pub_w.publish(w)
    sent[0] += 1
node.create_subscription(ros_io.Clock, ros_io.TOPIC_CLOCK, on_clock, ros_io.QOS_RELIABLE)
status = ['']
node.create_subscription(ros_io.String, ros_io.TOPIC_STATUS,
                         lambda m: status.__setitem__(0, m.data), ros_io.QOS_LATCHED)
end = time.monotonic() + float(sys.argv[1])  # a cap only: the run's end is the status
matched = False
sim_seen = False  # or the sim's /clock writer gone, if its last status never reached us
while time.monotonic() < end and status[0] in ('', 'running'):
    rclpy.spin_once(node, timeout_sec=0.05)
    clock_writers = node.count_publishers(ros_io.TOPIC_CLOCK)
    if sim_seen and clock_writers == 0:
        break
    sim_seen = sim_seen or clock_writers > 0
    if not matched and pub_s.get_subscription_count() >= 3 and pub_w.get_subscription_count():
        matched = True  # guidance, controller and recorder read our states; recorder, wrenches
        print('injector matched', flush=True)
print(f'injected {sent[0]}', flush=True)
close_node(node)  # not at interpreter exit: docs/reliability.md #32
"""


def test_nan_messages_never_reach_the_actuators(runner, tmp_path):
    """Lockstep, NaN / inf states and NaN wrenches injected with the real state's stamp, so
    each reader meets the bad message before or after the real one, as it comes: the run
    completes, every wrench the controller sent is finite, the sim's states stay finite and
    the vehicle still converges. Lockstep so that no window depends on this machine's speed:
    in realtime at 2x a loaded machine lost the vehicle (docs/reliability.md #28); the
    realtime hold is the next test's."""
    params = {"scenario.duration": 12.0}
    bag = tmp_path / "bag"
    # no --wait-for: the injector counts the recorder among the state readers it waits for
    rec = runner.node("recorder", params, pre_args=["--out", str(bag)])
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    inj = runner.start("injector", [PYTHON, "-c", INJECTOR, "120", "5"])
    assert runner.wait_for_text(inj, "injector matched", 60), runner.logs()
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    assert runner.wait(sim, 120) and sim.rc == 0, runner.logs()
    assert runner.wait([rec, inj], 15), runner.logs()
    runner.stop([gui, ctl])
    assert "injected" in inj.stdout() and int(inj.stdout().split()[-1]) >= 5, inj.stdout()
    decoded = read_mcap(bag)
    wrenches = decoded["/cmd/wrench"]
    injected = [m for _t, m in wrenches if m.header.frame_id == "injected_frd"]
    mine = [m for _t, m in wrenches if m.header.frame_id != "injected_frd"]
    assert len(injected) >= 5, "the injected wrenches were not recorded"
    assert not any(math.isfinite(m.wrench.force.x) for m in injected)
    assert mine and all(math.isfinite(m.wrench.force.x) and math.isfinite(m.wrench.torque.y)
                        for m in mine), "the controller published a non-finite wrench"
    states = [m for _t, m in decoded["/auv/state"] if m.header.frame_id != "injected_ned"]
    assert len(states) >= 1200 and all(math.isfinite(v) for m in states for v in odom_state(m)), \
        "the sim integrated a non-finite wrench"
    contents = read_bag(bag)
    assert "sim_node: non-finite wrench" in "\n".join(contents.events)
    t = trajectory(contents)
    s_e = np.hypot(t["x_e"], t["z_e"])
    assert np.isfinite(s_e).all() and s_e[-1] < s_e[0], "the loop lost the path"


WRENCH_INJECTOR = r"""
import math, sys, time
import rclpy
from auv_common import ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('wrench_injector')
pub = node.create_publisher(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH, ros_io.QOS_PUBLISH)
sent = [0]
def on_state(msg):  # every state answered: a finite wrench, then every 10th step a NaN one
    t_ns = ros_io.stamp_ns(msg.header.stamp)
    k = t_ns // 10_000_000
    bad = k % 10 == 5
    pub.publish(ros_io.wrench_msg(t_ns, float('nan') if bad else 50.0, 0.0))
    sent[0] += bad
node.create_subscription(ros_io.Odometry, ros_io.TOPIC_STATE, on_state, ros_io.QOS_RELIABLE)
status = ['']
node.create_subscription(ros_io.String, ros_io.TOPIC_STATUS,
                         lambda m: status.__setitem__(0, m.data), ros_io.QOS_LATCHED)
end = time.monotonic() + float(sys.argv[1])
while time.monotonic() < end and status[0] in ('', 'running'):
    rclpy.spin_once(node, timeout_sec=0.05)
print(f'injected {sent[0]}', flush=True)
close_node(node)  # not at interpreter exit: docs/reliability.md #32
"""


def test_realtime_sim_holds_zero_for_a_non_finite_wrench(runner, tmp_path):
    """Realtime, no closed loop (a publisher answers each state with a constant surge force,
    NaN every tenth step): the sim integrates zero until the next good wrench, so every
    state stays finite and the vehicle only ever speeds up by the good wrenches."""
    params = {"sim.mode": "realtime", "sim.real_time_factor": 1.0, "scenario.duration": 3.0}
    bag = tmp_path / "bag"
    rec = runner.node("recorder", params, pre_args=["--out", str(bag)])
    inj = runner.start("wrench_injector", [PYTHON, "-c", WRENCH_INJECTOR, "60"])
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 2})  # injector, recorder
    assert runner.wait(sim, 60) and sim.rc == 0, runner.logs()
    assert runner.wait([rec, inj], 15), runner.logs()
    assert int(inj.stdout().split()[-1]) >= 1, inj.stdout()
    contents = read_bag(bag, require=False)  # no guidance in this run
    states = np.array(list(contents.rows["/auv/state"].values()))
    assert len(states) > 10 and np.isfinite(states).all(), "the sim integrated a NaN wrench"
    # (x, z, theta, u, w, q) in stamp order: u gains at most what 50 N gives in one step; a
    # NaN passed on to the plant's clip would have been the 5000 N limit, 100 times that
    u = np.array([v for _k, v in sorted(contents.rows["/auv/state"].items())])[:, 3]
    from auv_common.config import paper_config
    cfg = paper_config()
    assert np.diff(u).max() <= 0.01 * 50.0 / cfg["plant.m11"] * 1.01, np.diff(u).max()
    assert "sim_node: non-finite wrench" in "\n".join(contents.events)
    assert "held at zero" in sim.stderr(), runner.logs([sim])


REPUBLISHER = r"""
import json, math, time
import rclpy
from auv_common import ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('republisher')
pub = node.create_publisher(ros_io.Odometry, ros_io.TOPIC_STATE, ros_io.QOS_PUBLISH)
got = []
sub = node.create_subscription(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH, lambda m: got.append(
    (ros_io.stamp_ns(m.header.stamp), m.wrench.force.x, m.wrench.torque.y)), ros_io.QOS_RELIABLE)
def answered(msg, stamp, limit=60.0):
    # publish msg (again every 0.2 s, as the sim re-publishes) until a wrench stamped `stamp`
    # arrives: no assumption on when guidance and controller have matched each other
    end = time.monotonic() + limit
    while time.monotonic() < end:
        pub.publish(msg)
        until = time.monotonic() + 0.2
        while time.monotonic() < until:
            rclpy.spin_once(node, timeout_sec=0.02)
            if any(g[0] == stamp for g in got):
                return True
    return False
good = [2.0, 11.0, 0.0, 1.5, 0.0, 0.0]
assert answered(ros_io.state_msg(0, good), 0)
bad = ros_io.state_msg(10_000_000, good)
bad.pose.pose.position.z = math.nan
assert answered(bad, 10_000_000)
n = len(got)
pub.publish(bad)  # a state re-published once more: answered with the wrench of its stamp
end = time.monotonic() + 60.0
while len(got) == n and time.monotonic() < end:
    rclpy.spin_once(node, timeout_sec=0.05)
print(json.dumps(got[n:]), flush=True)
close_node(node)
"""


def test_a_republished_state_after_a_zero_wrench_gets_that_zero_wrench(runner):
    """The controller answers a repeated stamp with its last wrench. After a non-finite state
    (zero wrench) that wrench is the zero one of that stamp: before the fix it re-sent the
    previous state's wrench, whose stamp the sim ignores, so the sim waited for ever."""
    gui = runner.node("los_guidance_node")
    ctl = runner.node("fsmc_controller_node")
    drv = runner.start("republisher", [PYTHON, "-c", REPUBLISHER])
    assert runner.wait(drv, 120) and drv.rc == 0, runner.logs()
    runner.stop([gui, ctl])
    again = json.loads(drv.stdout().strip().splitlines()[-1])
    assert again and all(w == [10_000_000, 0.0, 0.0] for w in again), again
    # each stage said what it did with the bad state (guidance held, the controller zeroed)
    assert "non-finite state at t_ns=10000000: holding last output" in gui.stderr(), gui.stderr()
    assert "non-finite input at t_ns=10000000: zero wrench" in ctl.stderr(), ctl.stderr()


def test_out_of_order_state_is_dropped_by_guidance(runner, tmp_path):
    """Lockstep, so that the run does not depend on this machine's speed: in realtime at 2x
    a loaded machine lagged the loop 90 ms (18 steps) and the vehicle left its envelope
    (docs/reliability.md #23). Guidance's check of the stamp is the same in both modes."""
    src = INJECTOR.replace("    pub_s.publish(m)",
                           "    pub_s.publish(ros_io.state_msg(t_ns - 500_000_000, [1.0] * 6))")
    assert src != INJECTOR
    params = {"scenario.duration": 5.0}
    bag = tmp_path / "bag"
    # no --wait-for: the injector counts the recorder among the state readers it waits for
    rec = runner.node("recorder", params, pre_args=["--out", str(bag)])
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    inj = runner.start("injector", [PYTHON, "-c", src, "120", "1"])
    assert runner.wait_for_text(inj, "injector matched", 60), runner.logs()
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    assert runner.wait(sim, 30) and sim.rc == 0, runner.logs()
    assert runner.wait([rec, inj], 15), runner.logs()
    runner.stop([gui, ctl])
    contents = read_bag(bag)
    assert any("older than" in e for e in contents.events), contents.events[:5]


# ------------------------------------------------------------------ 3. stale or missing input


def test_realtime_controller_without_state_sends_zero_wrench(runner, tmp_path):
    params = {"sim.mode": "realtime", "controller.state_timeout": 0.3}
    bag = tmp_path / "bag"
    rec = runner.node("recorder", params, pre_args=["--out", str(bag)])
    ctl = runner.node("fsmc_controller_node", params)
    assert runner.wait_for_text(ctl, "no state for 0.3 s", 60), ctl.stderr()
    assert runner.wait_for_text(rec, "receiving (first message on", 60), rec.stderr()
    runner.stop([rec, ctl])
    contents = read_bag(bag, require=False)
    assert contents.rows["/cmd/wrench"] and all(
        v == (0.0, 0.0) for v in contents.rows["/cmd/wrench"].values())


def test_lockstep_sim_without_wrench_warns_once_and_waits(runner):
    sim = runner.node("sim_node", {**FAST, "sim.wait_subscribers": 0})
    assert runner.wait_for_text(sim, "no wrench for t = 0.00 s", 10), sim.stderr()
    time.sleep(2.0)
    assert sim.running, "the sim gave up although sim.on_wrench_timeout is 'wait'"
    assert sim.stderr().count("no wrench for") == 1, sim.stderr()


def test_a_first_state_lost_to_discovery_is_re_sent_before_the_watchdog(runner, tmp_path):
    """The sim starts on its one counted subscriber (a recorder), so guidance and controller
    join after the first state went out: it is re-sent until the loop answers, long before
    the 60 s watchdog (before the fix the run waited out sim.wrench_timeout at t = 0)."""
    params = {"scenario.duration": 1.0, "sim.wrench_timeout": 60.0}
    rec = runner.node("recorder", params, pre_args=["--out", str(tmp_path / "bag")])
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 1})
    assert runner.wait_for_text(sim, "subscribers matched; starting", 60), runner.logs()
    runner.node("los_guidance_node", params)
    runner.node("fsmc_controller_node", params)
    assert runner.wait(sim, 120) and sim.rc == 0, runner.logs()
    assert runner.wait(rec, 30) and rec.rc == 0, runner.logs()
    err = sim.stderr()
    assert "no wrench for" not in err, err
    assert re.search(r"first step answered after [\d.]+ s and [1-9]\d* re-sends of its state",
                     err), err
    assert "scenario done at t = 1.00 s" in err, err


def test_lockstep_sim_can_abort_on_wrench_timeout(runner):
    sim = runner.node("sim_node", {**FAST, "sim.wait_subscribers": 0,
                                   "sim.on_wrench_timeout": "abort"})
    assert runner.wait(sim, 10), "the sim did not abort"
    assert sim.rc == 4
    assert "run aborted: no wrench for t = 0.00 s within sim.wrench_timeout" in sim.stderr()


# ------------------------------------------------------------------ 4. restart


@pytest.mark.parametrize("victim", ["fsmc_controller_node", "los_guidance_node"])
def test_kill_and_restart_a_node_mid_run(runner, tmp_path, victim):
    params = {**FAST, "scenario.duration": 20.0, "scenario.t_ss": 15.0}
    bag = tmp_path / "bag"
    rec = runner.node("recorder", params, pre_args=recorder_args(bag))
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    probe = runner.probe_clock(8.0, 60.0)
    assert runner.wait(probe, 60) and probe.rc == 0, runner.logs()
    t_probe = float(probe.stdout().split()[-2])  # sim time the probe saw before the kill
    target = ctl if victim == "fsmc_controller_node" else gui
    runner.signal(target, signal.SIGKILL)
    runner.wait(target, 5)
    runner.shm_clean()
    time.sleep(1.5)  # the outage: longer than the evaluator's 1 s stall threshold
    restarted = runner.node(victim, params, name=f"{victim}_restarted")
    outage = restarted.t_start - target.signalled_at  # s wall, kill to restart, as observed
    assert runner.wait(sim, 90), f"the run did not resume\n{runner.logs()}"
    assert sim.rc == 0, runner.logs()
    assert runner.wait(rec, 10), runner.logs()
    runner.stop([gui, ctl, restarted])
    m = _evaluate(bag, tmp_path / "eval")
    assert m["t_end"] == pytest.approx(20.0)
    # where the run stalled is where the kill landed (any sim time after the probe's, however
    # fast this machine), by the sim's own account: the first wait after it that the sim
    # reported ended (/suite/events), the one the restarted node ended. The evaluator must
    # report that stall. (It can report others: a loaded machine can stall the loop > 1 s
    # elsewhere; once a 1.0 s stall showed at the step before the outage, the sim waiting for
    # the wrench of the step the kill interrupted; and once the sim's timeout warning came a
    # step early, its wrench in but the guidance's progress held 1 s in a shared-memory port
    # the killed node had locked, docs/reliability.md #18 and #38.)
    waits = [float(x) for x in re.findall(r"no wrench for t = (\d+\.\d+) s after",
                                          sim.stderr())]
    waits = [x for x in waits if x >= t_probe - 0.005]
    assert waits, f"the sim never waited for a wrench after t = {t_probe}\n{runner.logs()}"
    contents = read_bag(bag)
    ended = [w[0] * 1e-9 for w in map(parse_wrench_wait, contents.events)
             if w is not None and w[0] * 1e-9 >= t_probe - 0.005]
    assert ended, f"no end of a wait after t = {t_probe} on /suite/events\n{runner.logs()}"
    at = [st for st in m["stalls"] if abs(st[0] - ended[0]) < 0.005]
    assert at, f"the evaluator did not report the outage at {ended[0]}: {m['stalls']}"
    t_stall, wall = at[0]
    assert wall >= outage - 0.1, (m["stalls"], outage)  # nothing moved while it was dead
    # and by the bag's: the killed node's recorded messages are every step from the start up
    # to some t_last before the stall, with no hole; the steps after t_last are the samples
    # that reached the sim but not yet the recorder when SIGKILL landed. How many that is
    # depends on how far the recorder's delivery trails the sim's, i.e. on this machine's
    # load, not on the suite (docs/reliability.md #15, #25: 13 steps, 1.4 ms of wall time,
    # in a fresh clone with both cores busy); the evaluator reports them as one gap.
    dt = 0.01
    own = (["/cmd/wrench", "/controller/gains"] if victim == "fsmc_controller_node" else
           ["/guidance/los", "/guidance/reference", "/guidance/feedforward",
            "/guidance/frenet_error", "/guidance/virtual_target"])
    # (guidance has five topics: SIGKILL can also land between them, so a step counts when
    # every one of the victim's topics the evaluator needs has it)
    needed = [t for t in own if t in REQUIRED_TOPICS]
    complete = set.intersection(*(set(contents.rows[t]) for t in needed))
    t_last = max(k for k in complete if k * 1e-9 < t_stall - dt / 2) * 1e-9
    steps_back = round((t_stall - t_last) / dt)
    before = {k // 10_000_000 for k in complete if k <= round(t_last * 1e9)}
    assert before == set(range(round(t_last / dt) + 1)), (
        f"the killed node's messages have holes before its last one at {t_last}: "
        f"{sorted(set(range(round(t_last / dt) + 1)) - before)[:12]}")
    # lockstep skips no step: every state is in the bag, and no message of a node that was not
    # killed is missing. The victim's topics can lack the killed node's last message and the
    # restarted node's first ones: a writer's history (1000 samples) reaches a recorder that
    # discovers the new participant late only in part (seen: 2.6 s of wall time, 44 steps
    # lost). The evaluator reports that as one gap, from the kill on.
    n = int(round(20.0 / dt)) + 1
    assert missing_steps(contents, n, ["/auv/state"]) == {}, "lockstep skipped a step"
    # (the paper's vehicle: no actuated-vehicle topics in the run)
    lost = missing_steps(contents, n, set(contents.rows) - set(own) - set(ACTUATED))
    assert lost == {}, f"messages of nodes that were not killed are missing: {lost}"
    if steps_back >= 2 or m["gaps"]:
        assert len(m["gaps"]) == 1 and m["gaps"][0][0] == pytest.approx(t_last), m["gaps"]
    # the resumed run follows the undisturbed in-process run of the same config
    from auv_common.config import default_config_path, load_params_file
    from auv_evaluation.closed_loop import run_closed_loop

    t = trajectory(read_bag(bag))
    ref = run_closed_loop(load_params_file(default_config_path(), params))
    # row by row at the same sim time: the trajectory lacks the steps of the gap (#31)
    k = np.round(t["t"] / dt).astype(int)
    assert np.allclose(ref["t"][k], t["t"], rtol=0, atol=1e-9)
    dz = np.max(np.abs(t["z"] - ref["z"][k]))
    assert dz < 0.05, f"depth departs {dz:.3f} m from the undisturbed run"
    assert m["s_e_max_ss"] < 2.0 * float(np.max(np.hypot(ref["x_e"], ref["z_e"])[ref["t"] >= 15]))
    if victim == "los_guidance_node":
        assert "virtual target resumed" in restarted.stderr()


# ------------------------------------------------------------------ 5. signals


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_to_run_nodes_stops_everything_with_a_readable_bag(runner, tmp_path, sig):
    bag = tmp_path / "bag"
    script = runner.start("run_nodes", [RUN_NODES, "--duration", "1000", "--record", str(bag)])
    probe = runner.probe_clock(3.0, 60.0)
    assert runner.wait(probe, 60) and probe.rc == 0, runner.logs()
    runner.snapshot_children([script])
    t0 = time.monotonic()
    runner.signal(script, sig, group=False)
    assert runner.wait(script, 5), runner.logs()
    assert time.monotonic() - t0 < 3.0
    assert not runner.leftovers(), runner.leftovers()
    contents = read_bag(bag)  # metadata.yaml written: the recorder closed cleanly
    assert contents.recovered is None
    assert len(contents.rows["/auv/state"]) > 300


@pytest.mark.parametrize("exe", ["sim_node", "los_guidance_node", "fsmc_controller_node",
                                 "recorder"])
def test_sigterm_to_a_node_exits_within_3s(runner, tmp_path, exe):
    pre = ["--out", str(tmp_path / "bag")] if exe == "recorder" else []
    p = runner.node(exe, {"sim.wait_subscribers": 5}, pre_args=pre)
    assert runner.wait_for_text(p, "ready (", 60), p.stderr()  # its signal handlers are set
    assert p.running, p.stderr()
    t0 = time.monotonic()
    runner.signal(p, signal.SIGTERM, group=False)
    assert runner.wait(p, 3.0), f"{exe} still running 3 s after SIGTERM"
    assert time.monotonic() - t0 < 3.0
    if exe == "recorder":
        assert read_bag(tmp_path / "bag", require=False).recovered is None


FAKE_SIM = r"""
import rclpy
from auv_common import ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('fake_sim')
pub = node.create_publisher(ros_io.String, ros_io.TOPIC_STATUS, ros_io.QOS_LATCHED)
pub.publish(ros_io.String(data=ros_io.STATUS_RUNNING))
try:
    rclpy.spin(node)  # until SIGINT: then it leaves without a final status
except KeyboardInterrupt:
    pass
close_node(node)
"""


def test_recorder_ends_when_the_sim_leaves_without_a_final_status(runner, tmp_path):
    bag = tmp_path / "bag"
    rec = runner.node("recorder", pre_args=["--out", str(bag)])
    sim = runner.start("fake_sim", [PYTHON, "-c", FAKE_SIM])
    assert runner.wait_for_text(rec, "receiving (first message on /sim/status)", 60), \
        runner.logs()
    runner.signal(sim, signal.SIGINT)
    assert runner.wait(sim, 10), runner.logs()
    assert runner.wait(rec, 30), f"the recorder outlived the sim\n{runner.logs()}"
    assert rec.rc == 0 and "left without a final status" in rec.stderr(), runner.logs()
    contents = read_bag(bag, require=False)
    assert contents.recovered is None and contents.status == ["running"]


LATE_ANSWER = r"""
import sys, time
import rclpy
from auv_common import ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('late_loop')
status = node.create_publisher(ros_io.String, ros_io.TOPIC_STATUS, ros_io.QOS_LATCHED)
state = node.create_publisher(ros_io.Odometry, ros_io.TOPIC_STATE, ros_io.QOS_PUBLISH)
wrench = node.create_publisher(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH, ros_io.QOS_PUBLISH)
end = time.monotonic() + 60.0
while time.monotonic() < end and (state.get_subscription_count() < 1
                                  or wrench.get_subscription_count() < 1):
    rclpy.spin_once(node, timeout_sec=0.05)
status.publish(ros_io.String(data=ros_io.STATUS_RUNNING))
for k in range(5):  # states 0..4; 0..3 answered at once, the last one 1 s after "done"
    state.publish(ros_io.state_msg(k * 10_000_000, [2.0, 11.0, 0.0, 1.5, 0.0, 0.0]))
    if k < 4:
        wrench.publish(ros_io.wrench_msg(k * 10_000_000, 1.0, 0.0))
status.publish(ros_io.String(data=ros_io.STATUS_DONE))
time.sleep(float(sys.argv[1]))
wrench.publish(ros_io.wrench_msg(40_000_000, 1.0, 0.0))
print('answered', flush=True)
end = time.monotonic() + 10.0
while time.monotonic() < end and wrench.get_subscription_count() > 0:
    rclpy.spin_once(node, timeout_sec=0.05)  # until the recorder has left
close_node(node)
"""


def test_the_recorder_waits_for_the_answer_to_the_last_state(runner, tmp_path):
    """On a loaded machine the controller's answer to the last state can come after the
    recorder's grace (a fresh-clone run lost the last wrench of a 10 s run, 0.54 s after
    "done"): the recorder waits for it (at most MATCH_WAIT s), so the bag ends with it."""
    bag = tmp_path / "bag"
    rec = runner.node("recorder", pre_args=["--out", str(bag), "--grace", "0.25"])
    loop = runner.start("late_loop", [PYTHON, "-c", LATE_ANSWER, "1.0"])
    assert runner.wait(rec, 60) and rec.rc == 0, runner.logs()
    assert runner.wait(loop, 30), runner.logs()
    assert "answered" in loop.stdout(), runner.logs()
    decoded = read_mcap(bag)
    stamps = sorted(m.header.stamp.nanosec for _, m in decoded["/cmd/wrench"])
    assert stamps == [0, 10_000_000, 20_000_000, 30_000_000, 40_000_000], stamps
    assert len(decoded["/auv/state"]) == 5


def test_sigkill_of_the_recorder_loses_at_most_a_second(runner, tmp_path):
    bag = tmp_path / "bag"
    params = {"scenario.duration": 1000.0}
    rec = runner.node("recorder", params, pre_args=recorder_args(bag))
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    probe = runner.probe_clock(5.0, 60.0)
    assert runner.wait(probe, 60) and probe.rc == 0, runner.logs()
    killed_at = time.time_ns()
    runner.signal(rec, signal.SIGKILL, group=False)
    runner.wait(rec, 5)
    runner.shm_clean()
    runner.stop()
    assert not (bag / "metadata.yaml").exists()
    contents = read_bag(bag)  # no metadata: read record by record
    assert contents.recovered and "record by record" in contents.recovered
    last_rx = max(rx for rx, _ in contents.state_receipts)
    lost = (killed_at - last_rx) * 1e-9
    assert lost <= 1.0, f"lost {lost:.2f} s of data"
    m = _evaluate(bag, tmp_path / "eval", "--t-ss", "1")
    assert m["recovered"] and m["samples"] > 100
    assert gui.rc is not None and ctl.rc is not None


def test_a_recorder_behind_the_run_still_closes_a_chunk_every_flush_period(runner, tmp_path):
    """#35: a recorder that fell behind (here stopped for 2 s of the run's 9) works off its
    queued messages ahead of its flush timer; a chunk must still close every --flush seconds,
    and the bag must still hold every step once it caught up and ended on its own."""
    from mcap.reader import make_reader

    bag, flush = tmp_path / "bag", 0.1
    params = {"scenario.duration": 9.0}
    rec = runner.node("recorder", params, pre_args=[*recorder_args(bag), "--flush", str(flush)])
    runner.node("los_guidance_node", params)
    runner.node("fsmc_controller_node", params)
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    # both probes up front: the stop (2 s of the run, plus the latency of a probe's exit) stays
    # within the writers' 1000-step history, so every message must still reach the bag
    signals = {signal.SIGSTOP: runner.probe_clock(1.0, 60.0),
               signal.SIGCONT: runner.probe_clock(3.0, 60.0)}
    for sig, probe in signals.items():
        assert runner.wait(probe, 60) and probe.rc == 0, runner.logs()
        rec.signalled_at = None  # each signal is its own event for the runner
        runner.signal(rec, sig, group=False)
    assert runner.wait([sim, rec], 120) and sim.rc == 0 and rec.rc == 0, runner.logs()
    with open(next(bag.glob("*.mcap")), "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    spans = [(c.message_end_time - c.message_start_time) * 1e-9 for c in chunks
             if c.message_index_offsets]  # the first chunk holds schemas and channels only
    assert len(chunks) >= 2 and max(spans) < flush + 0.05, sorted(spans)[-5:]
    contents = read_bag(bag)
    assert missing_steps(contents, 901, ["/auv/state"]) == {}
    assert missing_steps(contents, 900, ["/cmd/wrench"]) == {}


# ------------------------------------------------------------------ 6. saturation


def test_saturation_is_enforced_and_reported(runner, tmp_path):
    bag = tmp_path / "bag"
    params = {"scenario.duration": 10.0, "scenario.t_ss": 5.0, "controller.tau_q_max": 8000.0,
              "controller.tau_u_max": 3000.0}
    rec = runner.node("recorder", params, pre_args=recorder_args(bag))
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    assert runner.wait(sim, 60) and sim.rc == 0, runner.logs()
    assert runner.wait(rec, 10)
    runner.stop([gui, ctl])
    t = trajectory(read_bag(bag))
    assert np.max(np.abs(t["tau_q"])) <= 8000.0 and np.max(np.abs(t["tau_u"])) <= 3000.0
    assert np.max(np.abs(t["tau_q"])) == 8000.0, "the limit was never reached: weak test"
    m = _evaluate(bag, tmp_path / "eval")
    assert 0.0 < m["saturated_fraction"] < 1.0


# ------------------------------------------------------------------ 7. envelope


def test_envelope_breach_ends_the_run_with_a_status(runner, tmp_path):
    bag = tmp_path / "bag"
    r = subprocess.run([str(RUN_NODES), "--duration", "20", "--record", str(bag),
                        "-p", "sim.max_pitch:=0.05"], env=runner.env, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 3, r.stderr[-3000:]
    assert "run aborted" in r.stderr and "sim.max_pitch" in r.stderr
    contents = read_bag(bag)
    assert contents.status[-1].startswith("envelope: |pitch|")
    m = _evaluate(bag, tmp_path / "eval", "--t-ss", "0.1")
    assert m["final_status"].startswith("envelope:")
    assert m["t_end"] < 20.0


def test_surface_breach_is_an_envelope_end(runner, tmp_path):
    bag = tmp_path / "bag"
    r = subprocess.run([str(RUN_NODES), "--duration", "20", "--record", str(bag),
                        "-p", "initial.z:=0.3", "-p", "path.tanh.z0:=-1.0"], env=runner.env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 3, r.stderr[-3000:]
    assert "surface breached" in read_bag(bag).status[-1]


# ------------------------------------------------------------------ 8. isolation


def test_two_runs_at_once_do_not_disturb_each_other(tmp_path):
    """Two run_nodes.sh on different domains at the same time give the same states as alone."""
    from auv_common.config import default_config_path, load_params_file
    from auv_evaluation.closed_loop import run_closed_loop

    runners = [DdsRunner(tmp_path / f"r{i}") for i in range(2)]
    try:
        procs = [r.start("run_nodes", [RUN_NODES, "--duration", "10", "--law", law,
                                       "--record", str(tmp_path / f"bag_{law}")])
                 for r, law in zip(runners, ("smc", "fsmc"), strict=True)]
        for r, p in zip(runners, procs, strict=True):
            assert r.wait(p, 120) and p.rc == 0, r.logs()
    finally:
        for r in runners:
            assert not r.close()
    cfg = load_params_file(default_config_path(), {"scenario.duration": 10.0})
    for law in ("smc", "fsmc"):
        t = trajectory(read_bag(tmp_path / f"bag_{law}"))
        ref = run_closed_loop(cfg, law)
        assert len(t["t"]) == len(ref["t"])
        for col in ("x", "z", "theta", "u", "w", "q", "tau_u", "tau_q"):
            scale = max(1.0, np.max(np.abs(ref[col])))
            assert np.max(np.abs(t[col] - ref[col])) < 1e-9 * scale, col
        assert math.isclose(t["t"][-1], 10.0)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_to_run_study_stops_everything(runner, tmp_path, sig):
    script = runner.start("run_study", [RUN_NODES.parent / "run_study.sh", "--duration", "1000",
                                        "--out", str(tmp_path / "study")])
    bag, log = tmp_path / "study" / "smc", tmp_path / "study" / "smc.log"
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and not (
            log.exists() and "subscribers matched; starting" in log.read_text()):
        time.sleep(0.2)
    time.sleep(1.0)
    assert script.running, runner.logs()
    t0 = time.monotonic()
    runner.signal(script, sig, group=False)
    assert runner.wait(script, 5), runner.logs()
    assert time.monotonic() - t0 < 3.0
    assert script.rc == 130
    assert not runner.leftovers(), runner.leftovers()
    assert read_bag(bag).recovered is None  # the recorder closed its bag
