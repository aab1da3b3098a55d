"""The suite driven the way ROS users drive it, against live nodes in lockstep: a gain set
through SetParameters (rclpy's own parameter client) mid-run, a mission sent as a
nav_msgs/Path mid-run, and /diagnostics from every node in the bag."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from auv_common import events, ros_io
from auv_common.config import default_config_path, load_params_file, read_params_file
from auv_common.paths import WaypointPath

PYTHON = sys.executable
K4_NEW = 1.5  # 1/s: the paper file's k4 is 4.0

# Waits for the run's /clock to pass argv[1] s, then sets what argv[3] lists (JSON: [[name,
# value], ...], one call each) on node argv[2] and prints each call's (successful, reason,
# the clock when the call was sent).
PARAM_PROBE = r"""
import json, sys, time
import rclpy
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from auv_common import ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('param_probe')
t_set, target, calls = float(sys.argv[1]) * 1e9, sys.argv[2], json.loads(sys.argv[3])
end = time.monotonic() + float(sys.argv[4])  # a cap only
clock = [0]
node.create_subscription(ros_io.Clock, ros_io.TOPIC_CLOCK,
                         lambda m: clock.__setitem__(0, ros_io.stamp_ns(m.clock)),
                         ros_io.QOS_RELIABLE)
def until(cond):
    while time.monotonic() < end and not cond():
        rclpy.spin_once(node, timeout_sec=0.02)
    return cond()
client = AsyncParameterClient(node, target)
assert until(client.services_are_ready), 'no parameter services'
assert until(lambda: clock[0] >= t_set), f'clock at {clock[0]}'
out = []
for name, value in calls:
    sent = clock[0]  # the run's time when the call leaves; spinning for the answer moves it
    fut = client.set_parameters([Parameter(name, value=value)])
    assert until(fut.done), 'no answer'
    r = fut.result().results[0]
    out.append([name, r.successful, r.reason, sent])
print('RESULT ' + json.dumps(out), flush=True)
close_node(node)
"""

# Publishes the missions of argv[1] (JSON: [[t_s, frame, [x...], [z...]], ...]) on
# /mission/path the way a planner does, each once the run's /clock passed its t_s and argv[3]
# readers (guidance, recorder, ...) have matched; stays.
MISSION_PROBE = r"""
import json, sys, time
import rclpy
from auv_common import ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('mission_probe')
missions = json.loads(sys.argv[1])
end = time.monotonic() + float(sys.argv[2])
clock = [0]
node.create_subscription(ros_io.Clock, ros_io.TOPIC_CLOCK,
                         lambda m: clock.__setitem__(0, ros_io.stamp_ns(m.clock)),
                         ros_io.QOS_RELIABLE)
pub = node.create_publisher(ros_io.PathMsg, ros_io.TOPIC_MISSION,
                            ros_io.qos_for(ros_io.TOPIC_MISSION, 'publish'))
def until(cond):
    while time.monotonic() < end and not cond():
        rclpy.spin_once(node, timeout_sec=0.02)
    return cond()
assert until(lambda: pub.get_subscription_count() >= int(sys.argv[3])), 'mission readers'
for t_s, frame, xs, zs in missions:
    assert until(lambda: clock[0] >= t_s * 1e9), f'clock at {clock[0]}'
    msg = ros_io.mission_msg(clock[0], xs, zs)
    msg.header.frame_id = frame
    pub.publish(msg)
    print(f'SENT at {clock[0]}', flush=True)
until(lambda: False)
close_node(node)
"""


def _lockstep_with(runner, bag: Path, params: dict, probe, scene: bool = False):
    """Recorder, guidance, controller (and the scene node) and sim in lockstep, with
    ``probe`` started beside them; (sim, recorder, probe, others)."""
    from dds_helpers import recorder_args

    rec = runner.node("recorder", params, pre_args=recorder_args(bag))
    others = [runner.node("los_guidance_node", params),
              runner.node("fsmc_controller_node", params)]
    if scene:
        others.append(runner.node("scene_node", params))
    p = probe()
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 1 + len(others)})
    return sim, rec, p, others


def _finish(runner, sim, rec, probe, others, timeout: float = 240.0) -> None:
    try:
        assert runner.wait(sim, timeout), f"sim did not finish\n{runner.logs()}"
        assert sim.rc == 0, runner.logs()
        assert runner.wait(rec, 15.0) and rec.rc == 0, runner.logs()
    finally:
        runner.stop([*others, probe, rec, sim])


def _by_stamp(msgs: dict, topic: str) -> dict[int, object]:
    from dds_helpers import stamp_ns

    return {stamp_ns(m): m for _, m in msgs.get(topic, [])}


def test_k4_set_on_a_live_controller_acts_from_the_step_its_event_names(runner, tmp_path):
    """controller.k4 set mid-run through SetParameters: a value out of range and the law
    (read-only) are refused with their reasons and change nothing; the good value is one
    line on /suite/events with the stamp of the first step that used it, in /parameter_events
    of the bag, and the bag's every wrench is the law replayed over the bag's own inputs with
    k4 switched at that stamp (to 1e-12); without the switch the wrenches after it differ."""
    from auv_fsmc_controller.controller import controller_from_config
    from dds_helpers import read_mcap

    params = {"controller.law": "fsmc", "scenario.duration": 6.0, "scenario.t_ss": 3.0}
    calls = [["controller.k4", -1.0], ["controller.law", "smc"], ["controller.k4", K4_NEW]]
    bag = tmp_path / "bag"
    sim, rec, probe, others = _lockstep_with(
        runner, bag, params, lambda: runner.start(
            "param_probe", [PYTHON, "-c", PARAM_PROBE, "2.0", "fsmc_controller_node",
                            json.dumps(calls), "200"]))
    _finish(runner, sim, rec, probe, others)
    out = probe.stdout()
    assert "RESULT " in out, runner.logs()
    results = json.loads(out.split("RESULT ", 1)[1].splitlines()[0])
    (n1, ok1, why1, _), (n2, ok2, why2, _), (n3, ok3, _, clock_sent) = results
    assert not ok1 and "'controller.k4' = -1.0: out of range" in why1, why1
    assert not ok2 and "read-only" in why2, why2
    assert ok3

    msgs = read_mcap(bag)
    lines = [m.data for _, m in msgs[ros_io.TOPIC_EVENTS]]
    changes = [c for c in map(events.parse_parameter_change, lines) if c is not None]
    cfg = load_params_file(default_config_path(), params)
    assert [(c.node, c.name, float(c.value), float(c.old)) for c in changes] == [
        ("fsmc_controller_node", "controller.k4", K4_NEW, cfg["controller.k4"])], lines
    t_change = changes[0].t_ns
    assert t_change >= clock_sent, (t_change, clock_sent)  # not before it was sent
    assert any("refused" in x and "controller.law" in x and "chosen when the node starts" in x
               for x in lines), lines  # the read-only parameter says why
    assert any("refused" in x and "out of range" in x for x in lines), lines
    changed = [p for _, e in msgs[ros_io.TOPIC_PARAMETER_EVENTS] for p in e.changed_parameters
               if e.node == "/fsmc_controller_node"]
    assert [(p.name, p.value.double_value) for p in changed] == [("controller.k4", K4_NEW)]

    states, wrenches = _by_stamp(msgs, ros_io.TOPIC_STATE), _by_stamp(msgs, ros_io.TOPIC_WRENCH)
    los, ref = _by_stamp(msgs, ros_io.TOPIC_LOS), _by_stamp(msgs, ros_io.TOPIC_REFERENCE)
    ff = _by_stamp(msgs, ros_io.TOPIC_FEEDFORWARD)
    stamps = sorted(wrenches)
    assert stamps[0] < t_change < stamps[-1] and t_change in wrenches

    def replay(switch: bool) -> np.ndarray:
        law = controller_from_config(cfg)
        out = []
        for t_ns in stamps:
            if switch and t_ns == t_change:
                law.retune({**cfg, "controller.k4": K4_NEW})
            c = law.update(t_ns * 1e-9, ros_io.state_from_msg(states[t_ns]),
                           ros_io.ControllerReference(los[t_ns], ref[t_ns], ff[t_ns]))
            out.append((c.tau_u, c.tau_q))
        return np.array(out)

    bag_tau = np.array([(wrenches[t].wrench.force.x, wrenches[t].wrench.torque.y)
                        for t in stamps])
    k = stamps.index(t_change)
    np.testing.assert_allclose(replay(True), bag_tau, rtol=1e-12, atol=1e-9)
    unswitched = replay(False)
    np.testing.assert_allclose(unswitched[:k], bag_tau[:k], rtol=1e-12, atol=1e-9)
    assert np.max(np.abs(unswitched[k:, 1] - bag_tau[k:, 1])) > 1.0  # N m: k4 acted

    # /diagnostics of every node of the run, each at least once, with its key-values
    diag = {s.name: s for _, d in msgs[ros_io.TOPIC_DIAGNOSTICS] for s in d.status}
    assert {"sim_node", "los_guidance_node", "fsmc_controller_node", "recorder"} <= set(diag)
    keys = {s.name: {kv.key for kv in s.values} for _, d in msgs[ros_io.TOPIC_DIAGNOSTICS]
            for s in d.status}
    assert {"step_rate", "envelope_used", "longest_wait_s"} <= keys["sim_node"]
    assert {"saturated_fraction", "kappa_u"} <= keys["fsmc_controller_node"]
    assert {"written", "dropped"} <= keys["recorder"]

    # auv-evaluate lists the change and marks it in the figures
    from auv_evaluation.evaluate import main as evaluate

    assert evaluate([str(bag), "--out", str(tmp_path / "eval")]) == 0
    report = (tmp_path / "eval" / "report.md").read_text()
    assert f"controller.k4 = {K4_NEW!r}" in report and f"t = {t_change * 1e-9:.2f} s" in report
    m = json.loads((tmp_path / "eval" / "fsmc_metrics.json").read_text())
    assert m["parameter_changes"] == [{"t": t_change * 1e-9, "node": "fsmc_controller_node",
                                       "name": "controller.k4", "value": repr(K4_NEW),
                                       "old": repr(cfg["controller.k4"])}]


def test_a_mission_sent_mid_run_is_followed_to_mission_complete(runner, tmp_path):
    """The paper's tanh run (no end) gets a nav_msgs/Path mission at t = 2 s, as a planner
    sends it: the guidance takes it from the next state (one line on /suite/events), the
    virtual target restarts at the point nearest the vehicle, the vehicle follows it and the
    sim ends the run at its last waypoint. A mission that cannot be joined (a turn too sharp
    for the radius), an empty one and one in another frame are rejected before it, each with
    its reason, and the path is kept. The scene node draws the mission it took (/scene/path)
    and samples on it from the step it was taken."""
    from auv_live.scene import path_samples, scene_of
    from dds_helpers import read_mcap, stamp_ns

    xs, zs = [5.0, 25.0, 45.0, 60.0], [11.0, 11.0, 14.0, 14.0]
    params = {"controller.law": "fsmc", "scenario.duration": 80.0, "scenario.t_ss": 10.0,
              "path.waypoints.radius": 10.0}
    bag = tmp_path / "bag"
    missions = [[1.0, "world_ned", [5.0, 25.0, 25.0], [11.0, 11.0, 20.0]],  # 90 deg, R 10
                 [1.2, "world_ned", [], []],
                 [1.4, "odom", xs, zs],
                 [2.0, "world_ned", xs, zs]]
    sim, rec, probe, others = _lockstep_with(
        runner, bag, params, lambda: runner.start(
            "mission_probe", [PYTHON, "-c", MISSION_PROBE, json.dumps(missions), "300", "3"]),
        scene=True)
    _finish(runner, sim, rec, probe, others)
    msgs = read_mcap(bag)
    status = [m.data for _, m in msgs[ros_io.TOPIC_STATUS]]
    assert status[-1].startswith("done: mission complete at waypoint 3 at t = "), status
    lines = [m.data for _, m in msgs[ros_io.TOPIC_EVENTS]]
    taken = [t for t in map(events.parse_mission_taken, lines) if t is not None]
    assert [(t.node, t.no) for t in taken] == [("los_guidance_node", 1)], lines
    rejected = [x for x in lines if "mission rejected" in x]
    assert len(rejected) == 3, lines
    assert "waypoint 1" in rejected[0] and "radius" in rejected[0], rejected
    assert "poses: the path is empty" in rejected[1], rejected
    assert "header.frame_id 'odom'" in rejected[2], rejected
    assert all("the current path is kept" in x for x in rejected)
    t_mission = taken[0].t_ns
    path = WaypointPath(xs, zs, 10.0)
    assert taken[0].describes(len(xs), path.length), taken
    progress = sorted(_by_stamp(msgs, ros_io.TOPIC_PROGRESS).items())
    before = [p.vector for t, p in progress if t < t_mission]
    after = [(t, p.vector) for t, p in progress if t >= t_mission]
    assert before and all(math.isinf(v.y) for v in before)  # the tanh path: no end
    assert all(v.y == pytest.approx(path.length) for _, v in after)
    # the virtual target restarted at the point nearest the vehicle at that step
    states = _by_stamp(msgs, ros_io.TOPIC_STATE)
    x, z = ros_io.state_from_msg(states[t_mission])[:2]
    grid = np.linspace(0.0, path.length, 4001)
    d = [math.hypot(path.point(s).x_F - x, path.point(s).z_F - z) for s in grid]
    s_near = grid[int(np.argmin(d))]
    assert after[0][1].x == pytest.approx(s_near, abs=0.05)
    # followed: the run ends at the first step whose target reached the end, near it
    last_t = max(states)
    xe, ze = ros_io.state_from_msg(states[last_t])[:2]
    assert math.hypot(xe - xs[-1], ze - zs[-1]) < 0.3
    assert after[-1][1].x >= path.length > after[-2][1].x
    errors = [p.point for t, p in _by_stamp(msgs, ros_io.TOPIC_FRENET_ERROR).items()
              if t > t_mission + 10_000_000_000]
    # m, 10 s after the switch, turns included (the paper's tanh run: 0.05 after t_ss)
    assert max(math.hypot(e.x, e.z) for e in errors) < 0.25

    # the scene: the run's path at start, the mission's from the step it was taken
    cfg = load_params_file(default_config_path(), params)
    drawn = [m for _, m in msgs[ros_io.TOPIC_SCENE_PATH]]
    assert len(drawn) == 2 and stamp_ns(drawn[1]) == t_mission, [stamp_ns(m) for m in drawn]
    step = read_params_file(default_config_path(), "scene_node")["scene.path_step"]
    want = path_samples(path, 0.0, path.length, step)
    assert [(p.pose.position.x, p.pose.position.z) for p in drawn[1].poses] == [
        (x, z) for x, z, _ in want]
    targets = _by_stamp(msgs, ros_io.TOPIC_VIRTUAL_TARGET)
    markers = sorted((stamp_ns(m.markers[0]), m) for _, m in msgs[ros_io.TOPIC_SCENE_MARKERS])
    assert markers[0][0] < t_mission < markers[-1][0]
    after_scene = [(t, m) for t, m in markers if t >= t_mission + 1_000_000_000]
    assert len(after_scene) > 100
    for t, m in after_scene:  # the aim point on the mission's tangent
        tgt = targets[t].point
        aim = scene_of(path, ros_io.state_from_msg(states[t]), tgt.y, tgt.x, tgt.z,
                       cfg["guidance.delta_z"], cfg["guidance.U_d"])
        got = m.markers[3].pose.position
        assert (got.x, got.z) == pytest.approx((aim.x_aim, aim.z_aim), abs=1e-9), t


def test_the_example_mission_sender_is_answered_by_a_running_guidance(runner, tmp_path):
    """examples/send_mission.py against a live run: a mission that cannot be joined exits 1
    with the guidance's reason, a good one exits 0 with the line that took it, and the run
    then ends at that mission's last waypoint."""
    from dds_helpers import ROOT

    params = {"controller.law": "fsmc", "scenario.duration": 120.0,
              "path.waypoints.radius": 10.0}
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 2})
    script = [PYTHON, str(ROOT / "examples" / "send_mission.py"), "--timeout", "60"]
    try:
        assert runner.wait_for_text(sim, "subscribers matched", 60.0), runner.logs()
        bad = runner.start("sender_bad", [*script, "--x", "5", "25", "25", "--z", "11", "11",
                                          "20"])
        assert runner.wait(bad, 90.0) and bad.rc == 1, runner.logs()
        assert "mission rejected" in bad.stdout() and "waypoint 1" in bad.stdout()
        good = runner.start("sender_good", [*script, "--x", "10", "30", "50", "--z", "11",
                                            "11", "13"])
        assert runner.wait(good, 90.0) and good.rc == 0, runner.logs()
        assert "los_guidance_node: mission 1 from t_ns=" in good.stdout(), good.stdout()
        assert runner.wait(sim, 180.0) and sim.rc == 0, runner.logs()
        assert "mission complete at waypoint 2" in sim.stderr(), runner.logs()
    finally:
        runner.stop([gui, ctl, sim])


def test_run_study_passes_on_the_sims_line_when_discovery_cannot_happen(runner, tmp_path):
    """With ROS_AUTOMATIC_DISCOVERY_RANGE=OFF (and no static peers) no node meets another:
    within seconds the sim says how many state subscribers it has of how many and what in
    the environment decides discovery, and run_study.sh prints that line while it waits."""
    from dds_helpers import ROOT

    study = runner.start("study_no_discovery",
                         [str(ROOT / "scripts" / "run_study.sh"), "--duration", "1",
                          "--out", str(tmp_path / "study")],
                         env={"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"})
    try:
        assert runner.wait_for_text(study, "study: smc: after 3 s /auv/state has", 120.0), \
            runner.logs()
        err = study.stderr()
        assert "subscribers (sim.wait_subscribers)" in err, err
        assert "ROS_AUTOMATIC_DISCOVERY_RANGE=OFF (no discovery at all" in err, err
    finally:
        runner.stop([study])


# Publishes the states of argv[1] (JSON: [[t_ns, world frame, body frame, [x, z, theta, u,
# w, q] in NED / FRD], ...]) in order, each written in the convention its frame ids name,
# until the controller answers its stamp; prints the wrenches (t_ns, tau_u, tau_q).
FRAME_DRIVER = r"""
import json, sys, time
import rclpy
from auv_common import frames, ros_io
from auv_common.ros_runtime import close_node
rclpy.init()
node = rclpy.create_node('frame_driver')
pub = node.create_publisher(ros_io.Odometry, ros_io.TOPIC_STATE, ros_io.QOS_PUBLISH)
got = {}
node.create_subscription(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH, lambda m: got.setdefault(
    ros_io.stamp_ns(m.header.stamp), (m.wrench.force.x, m.wrench.torque.y)), ros_io.QOS_RELIABLE)
for t_ns, world, body, state in json.loads(sys.argv[1]):
    m = ros_io.state_msg(t_ns, state)
    m.header.frame_id, m.child_frame_id = world, body
    conv = [frames.convention_of(f) for f in (world, body)]
    if None not in conv:  # the conversion is its own inverse: NED / FRD -> this convention
        frames.odometry_to_ned(m, *conv)
    end = time.monotonic() + 60.0
    while time.monotonic() < end and t_ns not in got:
        pub.publish(m)  # again every 0.2 s until answered: no assumption on matching
        until = time.monotonic() + 0.2
        while time.monotonic() < until and t_ns not in got:
            rclpy.spin_once(node, timeout_sec=0.02)
print('WRENCHES ' + json.dumps(sorted(got.items())), flush=True)
close_node(node)
"""


def _drive(runner, states: list) -> tuple[dict[int, tuple[float, float]], str, str]:
    gui = runner.node("los_guidance_node")
    ctl = runner.node("fsmc_controller_node")
    drv = runner.start("frame_driver", [PYTHON, "-c", FRAME_DRIVER, json.dumps(states)])
    try:
        assert runner.wait(drv, 180) and drv.rc == 0, runner.logs()
    finally:
        runner.stop([gui, ctl, drv])
    out = drv.stdout().split("WRENCHES ", 1)[1].splitlines()[0]
    return {t: tuple(w) for t, w in json.loads(out)}, gui.stderr(), ctl.stderr()


def test_the_nodes_fly_a_rep103_state_as_its_ned_twin_and_reject_an_unplaced_frame(runner):
    """The same states sent once in the suite's frames (world_ned, base_link_frd) and once in
    REP-103's (odom ENU, base_link FLU) get the same wrenches (to 1e-12): the nodes convert
    what they receive. A state in a frame no convention names is rejected on /suite/events
    naming the frame id, and gets a zero wrench (never flown)."""
    s0, s1 = [2.0, 11.0, 0.02, 1.5, 0.05, 0.01], [2.015, 11.001, 0.021, 1.51, 0.049, 0.012]
    ned = [[0, "world_ned", "base_link_frd", s0], [10_000_000, "world_ned", "base_link_frd", s1]]
    rep103 = [[0, "odom", "base_link", s0], [10_000_000, "odom", "base_link", s1],
              [20_000_000, "auv_world", "base_link", s1]]
    a, _, _ = _drive(runner, ned)
    b, gui_log, ctl_log = _drive(runner, rep103)
    for t in (0, 10_000_000):
        np.testing.assert_allclose(b[t], a[t], rtol=1e-12, atol=1e-9)
    assert abs(a[10_000_000][1]) > 1.0  # a wrench, not the zero one
    assert b[20_000_000] == (0.0, 0.0)
    assert "frame id 'auv_world' names no known convention" in gui_log, gui_log
    assert "state rejected, zero wrench" in ctl_log, ctl_log


def test_a_node_that_only_reads_a_gain_at_start_refuses_it_at_runtime(runner):
    """controller.tau_u_max is tunable on the controller, but the sim reads it (its plant's
    actuator limit) at start only: set on the sim it is refused as read-only, not accepted
    and ignored; the descriptor says why."""
    sim = runner.node("sim_node")  # lockstep, waiting for its subscribers: enough to ask it
    calls = [["controller.tau_u_max", 100.0]]
    probe = runner.start("param_probe", [PYTHON, "-c", PARAM_PROBE, "-1", "sim_node",
                                         json.dumps(calls), "60"])
    try:
        assert runner.wait(probe, 90) and probe.rc == 0, runner.logs()
    finally:
        runner.stop([sim, probe])
    out = probe.stdout()
    (name, ok, why, _), = json.loads(out.split("RESULT ", 1)[1].splitlines()[0])
    assert not ok and "read-only" in why, why
