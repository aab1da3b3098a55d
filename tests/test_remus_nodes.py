"""The REMUS 100 (plant.model remus100) in the node suite: 6-DOF /auv/state, the true state on
/auv/state_true, actuator commands on /cmd/actuators, the actuators on /auv/actuators.

Lockstep only: every window comes from the run itself, not from this machine's speed.
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
import yaml

from auv_common.exits import Exit
from dds_helpers import PYTHON, ROOT, RUN_NODES, VENV_BIN, missing_steps, read_mcap

pytestmark = pytest.mark.processes

REMUS = ROOT / "examples" / "remus" / "variable_depth.yaml"

# Answers each /auv/state with one command stamped like it: 'wrench' a zero wrench,
# 'actuators' the fins at 0.01 rad and the propeller at 100 rad/s, NaN every tenth step;
# 'both' a REMUS 100 controller's pair (actuators, then the wrench), 2 s late at step 20.
ANSWERER = r"""
import sys, time
import rclpy
from auv_common import ros_io
from auv_common.ros_runtime import close_node
kind = sys.argv[1]
rclpy.init()
node = rclpy.create_node('answerer')
topic, msg_type = ((ros_io.TOPIC_WRENCH, ros_io.WrenchStamped) if kind == 'wrench'
                   else (ros_io.TOPIC_ACTUATOR_CMD, ros_io.JointState))
pub = node.create_publisher(msg_type, topic, ros_io.QOS_PUBLISH)
pub_wrench = node.create_publisher(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH, ros_io.QOS_PUBLISH)
sent = [0, 0]
def on_state(msg):
    t_ns = ros_io.stamp_ns(msg.header.stamp)
    if kind == 'both':
        if t_ns == 200_000_000 and not sent[1]:
            sent[1] = 1
            time.sleep(2.0)
        pub.publish(ros_io.actuators_msg(t_ns, (0.0, 0.01, 100.0)))
        pub_wrench.publish(ros_io.wrench_msg(t_ns, 1.0, 0.1))
    elif kind == 'wrench':
        pub.publish(ros_io.wrench_msg(t_ns, 0.0, 0.0))
    else:
        bad = (t_ns // 10_000_000) % 10 == 5
        pub.publish(ros_io.actuators_msg(t_ns, (float('nan') if bad else 0.01, 0.01, 100.0)))
        sent[1] += bad
    sent[0] += 1
node.create_subscription(ros_io.Odometry, ros_io.TOPIC_STATE, on_state, ros_io.QOS_RELIABLE)
status = ['']
node.create_subscription(ros_io.String, ros_io.TOPIC_STATUS,
                         lambda m: status.__setitem__(0, m.data), ros_io.QOS_LATCHED)
end = time.monotonic() + 120.0  # a cap only: the run's end is the status
seen = False
while time.monotonic() < end and status[0] in ('', 'running'):
    rclpy.spin_once(node, timeout_sec=0.05)
    writers = node.count_publishers(ros_io.TOPIC_STATE)
    if seen and writers == 0:
        break
    seen = seen or writers > 0
print(f'answered {sent[0]} nan {sent[1]}', flush=True)
close_node(node)  # not at interpreter exit: docs/reliability.md #32
"""


def _with_true_scales(path, scales: dict, current: dict | None = None) -> None:
    """The REMUS example with plant.scale.* set (the true plant's coefficients off the file's)
    and the current.* of ``current``."""
    doc = yaml.safe_load(REMUS.read_text())
    doc["/**"]["ros__parameters"]["plant"]["scale"] = scales
    doc["/**"]["ros__parameters"]["current"].update(current or {})
    path.write_text(yaml.safe_dump(doc))


def test_remus_lockstep_over_dds_equals_the_in_process_loop(runner, tmp_path):
    """run_nodes.sh on the REMUS example with true-plant scales and a following current: the
    bag's true states, the guidance's u_d (the speed policy raises it from the water track),
    the law's wrenches and the actuators are auv-offline's to 1e-12 (the sim scales the plant,
    the controller's allocation keeps the file's model), every step of the actuated topics is
    in it, and /auv/state is the noisy measurement of /auv/state_true."""
    from auv_common.config import load_params_file
    from auv_evaluation.bag import read_bag, trajectory
    from auv_evaluation.closed_loop import run_closed_loop, run_metrics
    from auv_evaluation.vehicles import failures

    bag, duration = tmp_path / "bag", 3.0
    config = tmp_path / "scaled.yaml"
    _with_true_scales(config, {"CL_delta_s": 0.85, "M_qdot": 1.15, "KT_0": 0.9},
                      {"speed": 0.4, "direction": 0.0})  # with the vehicle: the policy acts
    p = runner.start("run_nodes", [RUN_NODES, "--config", config, "--duration", str(duration),
                                   "--record", bag])
    assert runner.wait(p, 300) and p.rc == 0, runner.logs()
    contents = read_bag(bag)
    n = int(round(duration / 0.01)) + 1
    for topic in ("/auv/state", "/auv/state_true", "/auv/actuators"):
        assert missing_steps(contents, n, [topic]) == {}, topic
    assert missing_steps(contents, n - 1, ["/cmd/actuators", "/cmd/wrench"]) == {}
    t = trajectory(contents)
    ref = run_closed_loop(load_params_file(config, {"scenario.duration": duration}))
    unscaled = run_closed_loop(load_params_file(REMUS, {"scenario.duration": duration}))
    assert len(t["t"]) == len(ref["t"]) == n
    for col in ("x", "z", "theta", "u", "w", "q", "tau_u", "tau_q", "s", "nu_los", "q_d", "u_d",
                "delta_r", "delta_s", "n", "delta_r_dot", "delta_s_dot"):
        scale = max(1.0, float(np.max(np.abs(ref[col]))))
        assert np.max(np.abs(t[col] - ref[col])) <= 1e-12 * scale, col
    assert np.max(np.abs(unscaled["delta_s"] - ref["delta_s"])) > 1e-4  # the scales acted
    assert np.min(ref["u_d"][1:]) > 1.5 + 2.5 * 0.4  # the speed policy acted: U_d + 3 c_hat
    # the fins moved, within their limits, and the propeller turned
    assert 0.0 < np.max(np.abs(t["delta_s"])) <= np.radians(15.0) + 1e-12
    assert np.all(t["n"] > 0.0)
    # the measurement is the truth plus the configured noise (position 0.05 m, depth 0.01 m)
    msgs = read_mcap(bag)
    meas = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m
            for _, m in msgs["/auv/state"]}
    true = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m
            for _, m in msgs["/auv/state_true"]}
    dx = np.array([meas[k].pose.pose.position.x - true[k].pose.pose.position.x for k in true])
    dz = np.array([meas[k].pose.pose.position.z - true[k].pose.pose.position.z for k in true])
    assert 0.035 < np.std(dx) < 0.065 and 0.007 < np.std(dz) < 0.013
    # the water track: every step, the true velocity through the water plus its 0.01 m/s noise
    from auv_common.ros_io import state6_from_msg, water_from_msg
    from auv_vehicles.remus100 import current_ned, water_velocity

    water = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m
             for _, m in msgs["/auv/water_velocity"]}
    assert sorted(water) == sorted(true) and len(water) == n
    v_c = current_ned(0.4, 0.0, 0.0)
    dw = np.array([np.subtract(water_from_msg(water[k]),
                               water_velocity(state6_from_msg(true[k]), v_c)) for k in true])
    assert np.all((0.007 < np.std(dw, axis=0)) & (np.std(dw, axis=0) < 0.013))
    assert np.all(np.abs(np.mean(dw, axis=0)) < 0.003)
    # auv-evaluate: the actuators' figure and the stern plane's figures of merit
    out = tmp_path / "eval"
    r = subprocess.run([str(VENV_BIN / "auv-evaluate"), str(bag), "--out", str(out),
                        "--t-ss", "1", "--config", str(config)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (out / "fig11_actuators.png").read_bytes()[:4] == b"\x89PNG"
    m = json.loads((out / "metrics.json").read_text())[0]
    # with the run's path, the bag's metrics are auv-offline's: the true path errors
    offline, _, _ = run_metrics(load_params_file(config, {"scenario.duration": duration,
                                                          "scenario.t_ss": 1.0}))
    for key in ("s_e_max_ss", "iae_s_e", "final_depth_error", "tv_tau_q_ss"):
        assert m[key] == pytest.approx(offline[key], rel=1e-9, abs=1e-12), key
    act = m["actuators"]
    for key in ("delta_s_max", "stern_plane_at_limit_fraction", "delta_s_rate_median"):
        assert act[key] == pytest.approx(offline[key], rel=1e-9, abs=1e-12), key
    # judged by the REMUS 100 targets, as auv-offline judges the run
    assert m["spec"]["name"] == "the REMUS 100 targets"
    assert ([f.split(" = ")[0] for f in m["spec_failures"]]
            == [f.split(" = ")[0] for f in failures(offline, "remus100")])
    assert "The REMUS 100 targets (t ≥ t_ss): s_e_max_ss ≤ 0.05" in (out / "report.md").read_text()
    late = t["t"] >= 1.0
    assert act["delta_s_max"] == pytest.approx(np.max(np.abs(t["delta_s"][late])))
    assert act["delta_s_rate_median"] == pytest.approx(
        np.median(np.abs(np.diff(t["delta_s"]) / 0.01)[late[1:]]), rel=1e-9)


@pytest.mark.parametrize("sim_model, answer, takes, came", [
    ("remus100", "wrench", "/cmd/actuators", "/cmd/wrench"),
    ("paper", "actuators", "/cmd/wrench", "/cmd/actuators"),
])
def test_a_sim_says_when_only_the_other_kind_of_command_comes(runner, sim_model, answer,
                                                               takes, came):
    params = {"sim.wrench_timeout": 1.0, "sim.on_wrench_timeout": "abort",
              "sim.wait_subscribers": 1, "scenario.duration": 5.0}
    helper = runner.start("answerer", [PYTHON, "-c", ANSWERER, answer])
    files = {"params_file": REMUS} if sim_model == "remus100" else {}  # else the paper's
    sim = runner.node("sim_node", params, **files)
    assert runner.wait(sim, 60) and sim.rc == Exit.WRENCH_TIMEOUT, runner.logs()
    runner.wait(helper, 30)
    log = sim.stderr()
    assert (f"plant.model {sim_model} takes" in log and f"on {takes}, but only {came} came"
            in log), log


def test_a_non_finite_actuator_command_never_reaches_the_fins(runner, tmp_path):
    """NaN in every tenth /cmd/actuators: the sim rejects it, holds the last finite command,
    and the run goes on to its end with finite states."""
    params = {"sim.wait_subscribers": 1, "scenario.duration": 2.0}
    helper = runner.start("answerer", [PYTHON, "-c", ANSWERER, "actuators"])
    sim = runner.node("sim_node", params, params_file=REMUS)
    assert runner.wait([sim, helper], 120) and sim.rc == 0, runner.logs()
    nan = int(helper.stdout().split("nan ")[1])
    log = sim.stderr()
    assert "non-finite actuator command" in log and nan >= 15
    assert "scenario done at t = 2.00 s" in log and f"{nan} actuator commands rejected" in log


def test_a_slow_answer_of_both_kinds_is_waited_for_without_a_mismatch(runner):
    """A REMUS 100 controller publishes /cmd/actuators and, for the record, /cmd/wrench: a
    step answered late (2 s, beyond sim.wrench_timeout) is a wait, never "only /cmd/wrench
    came" (the sim stops reading wrenches once an actuator command came)."""
    params = {"sim.wrench_timeout": 1.0, "sim.wait_subscribers": 1, "scenario.duration": 0.5}
    helper = runner.start("answerer", [PYTHON, "-c", ANSWERER, "both"])
    sim = runner.node("sim_node", params, params_file=REMUS)
    assert runner.wait(sim, 60) and sim.rc == 0, runner.logs()
    runner.wait(helper, 30)
    log = sim.stderr()
    assert "no actuator command for t = 0.20 s" in log and "resuming" in log, log
    assert "but only" not in log, log
