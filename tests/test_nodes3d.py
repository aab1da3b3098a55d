"""A 3-D mission (path3d.*, docs/guidance3d.md) in the node suite: run_nodes.sh on the
lawnmower equals the in-process 3-D loop, the 3-D guidance's topics are in the bag at every
step, a mission ends at the step the in-process loop ends it, and a 3-D file on the paper's
vehicle stops the nodes naming plant.model.

Lockstep only: every window comes from the run itself, not from this machine's speed.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_common import ros_io
from auv_common.config import read_params_file
from auv_common.exits import Exit
from auv_common.params3d import load_config3
from auv_evaluation.closed_loop3d import run_mission3
from auv_evaluation.evaluate import main as evaluate_main
from auv_evaluation.figures3d import FIGURES3
from auv_evaluation.mission3d import run
from auv_live.scene import path3_from_run
from dds_helpers import ROOT, RUN_NODES, VENV_BIN, read_mcap

pytestmark = pytest.mark.processes

LAWNMOWER = ROOT / "examples" / "remus" / "lawnmower.yaml"
HELIX = ROOT / "examples" / "remus" / "helix.yaml"
STATE12 = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")


def _by_stamp(msgs, topic, decode):
    return {ros_io.stamp_ns(m.header.stamp): decode(m) for _, m in msgs[topic]}


def _run(runner, bag, *args, config=LAWNMOWER):
    p = runner.start("run_nodes", [RUN_NODES, "--config", config, "--record", bag, *args])
    assert runner.wait(p, 300) and p.rc == 0, runner.logs()
    return read_mcap(bag)


@pytest.mark.parametrize(("config", "law"), [(LAWNMOWER, "robust"), (LAWNMOWER, "pid_los"),
                                             (LAWNMOWER, "smc"), (LAWNMOWER, "fsmc"),
                                             (HELIX, "robust")])
def test_3d_lockstep_over_dds_equals_the_in_process_loop(runner, tmp_path, config, law):
    """The bag's true states, the law's yaw moment and the horizontal plane's guidance are
    the in-process loop's (interpreted) to 1e-12, at every one of the run's steps."""
    duration = 3.0
    msgs = _run(runner, tmp_path / "bag", "--duration", str(duration), "-p",
                f"control3d.law:={law}", config=config)
    ref, ending = run_mission3(load_config3(config), law, duration, "python")
    n = len(ref["t"])
    assert ending == "ran" and n == int(round(duration / 0.01)) + 1
    true = _by_stamp(msgs, ros_io.TOPIC_STATE_TRUE, ros_io.state6_from_msg)
    stamps = [int(round(t * 1e9)) for t in ref["t"]]
    assert sorted(true) == stamps
    got = np.array([true[k] for k in stamps])
    for j, col in enumerate(STATE12):
        scale = max(1.0, float(np.max(np.abs(ref[col]))))
        assert np.max(np.abs(got[:, j] - ref[col])) <= 1e-12 * scale, col
    assert np.ptp(got[:, 5]) > 1e-3  # it steered
    answered = stamps[:-1]  # the last state is not answered: the run ends there
    for topic, decode, col in (
            (ros_io.TOPIC_WRENCH, lambda m: m.wrench.torque.z, "tau_r"),
            (ros_io.TOPIC_REFERENCE, lambda m: m.twist.angular.z, "r_d"),
            (ros_io.TOPIC_LOS_HORIZONTAL, lambda m: m.vector.x, "chi_los"),
            (ros_io.TOPIC_HEADING, lambda m: m.vector.x, "psi_d"),
            (ros_io.TOPIC_PITCH, lambda m: m.vector.x, "theta_d")):
        vals = _by_stamp(msgs, topic, decode)
        assert set(answered) <= set(vals), topic
        diff = max(abs(vals[k] - ref[col][i]) for i, k in enumerate(answered))
        assert diff <= 1e-12 * max(1.0, float(np.max(np.abs(ref[col])))), (topic, diff)
    # the live view's scene in 3-D: the vehicle where /auv/state puts it, y and heading too
    meas = _by_stamp(msgs, ros_io.TOPIC_STATE, ros_io.state6_from_msg)
    markers = [(ros_io.stamp_ns(m.markers[0].header.stamp), m.markers[0].pose)
               for _, m in msgs[ros_io.TOPIC_SCENE_MARKERS]]
    assert len(markers) >= 50  # 20 Hz of 3 s
    for k, pose in markers:
        assert (pose.position.x, pose.position.y, pose.position.z) == meas[k][:3]
    assert abs(markers[0][1].position.y - 2.0) < 0.5  # starts 2 m to starboard
    (path_msg,) = [m for _, m in msgs[ros_io.TOPIC_SCENE_PATH]]
    step = read_params_file(config)["scene.path_step"]  # auv_live's, not the core's
    assert len(path_msg.poses) == len(path3_from_run({
        **load_config3(config), "scenario.duration": duration, "scene.path_step": step}))
    pose = _by_stamp(msgs, ros_io.TOPIC_TARGET_POSE, lambda m: m.pose.position)
    target = np.array([(pose[k].x, pose[k].y, pose[k].z) for k in answered])
    assert np.allclose(target, np.column_stack([ref[c][:-1] for c in ("x_F", "y_F", "z_F")]),
                       rtol=0, atol=1e-12)


ONE_LEG = {"path3d.lawnmower.legs": 1, "path3d.lawnmower.leg_length": 50.0,
           "path3d.lawnmower.depths": [10.0]}  # 50 m: 34 s, scored from 20 s


def test_a_3d_mission_ends_at_the_step_of_the_in_process_loop(runner, tmp_path):
    """One 50 m leg of the lawnmower: the sim stops where the virtual target reaches its end,
    at the in-process loop's last step, and says so on /sim/status; auv-evaluate --config
    scores the bag's leg as auv-mission3d scores the in-process run, and draws its figures."""
    bag = tmp_path / "bag"
    msgs = _run(runner, bag, *[a for k, v in ONE_LEG.items()
                               for a in ("-p", f"{k}:={json.dumps(v)}")])
    cfg = load_config3(LAWNMOWER, ONE_LEG)
    ref, ending = run_mission3(cfg, "robust")  # compiled, the same bits (test_mission3d)
    assert ending == "mission complete" and 20.0 < ref["t"][-1] < 60.0
    stamps = sorted(_by_stamp(msgs, ros_io.TOPIC_STATE_TRUE, ros_io.state6_from_msg))
    assert stamps[-1] == int(round(ref["t"][-1] * 1e9)) and len(stamps) == len(ref["t"])
    status = [m.data for _, m in msgs[ros_io.TOPIC_STATUS]]
    assert status[-1].startswith("done: mission complete at waypoint 1 at t = "
                                 f"{ref['t'][-1]:.2f} s"), status
    out = tmp_path / "eval"
    assert evaluate_main([str(bag), "--out", str(out)]) == 2  # a 3-D bag needs its file
    tmp_cfg = tmp_path / "one_leg.yaml"
    doc = yaml.safe_load(LAWNMOWER.read_text())
    doc["/**"]["ros__parameters"]["path3d"]["lawnmower"].update(
        legs=1, leg_length=50.0, depths=[10.0])
    tmp_cfg.write_text(yaml.safe_dump(doc))
    assert evaluate_main([str(bag), "--out", str(out), "--config", str(tmp_cfg)]) == 0
    (got,) = json.loads((out / "metrics.json").read_text())
    _, mission = run(cfg, "robust")
    assert got["law"] == "robust" and got["final_status"].startswith("done: mission complete")
    (leg,) = got["legs"]
    (want,) = mission["legs"]
    assert want["scored"] > 10.0 and leg.keys() == want.keys()
    for key, value in want.items():
        assert leg[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
    for png in FIGURES3:
        assert (out / png).read_bytes()[:4] == b"\x89PNG", png
    assert "| 0 | 20.0 |" in (out / "report.md").read_text()


def test_a_3d_file_on_the_papers_vehicle_stops_naming_plant_model(runner, tmp_path):
    p = runner.start("run_nodes", [RUN_NODES, "--config", LAWNMOWER, "--duration", "1",
                                   "-p", "plant.model:=paper"])
    assert runner.wait(p, 120), runner.logs()
    assert p.rc == Exit.BAD_CONFIG, runner.logs()
    assert "a 3-D mission (path3d.*) needs 'remus100'" in runner.logs()


def test_a_3d_bag_replays_into_an_equal_bag(runner, tmp_path):
    """auv-replay of a 3-D mission's bag into a recorder: every replayed topic, the 3-D
    guidance's included, comes through, and the copy reads as the same 3-D trajectory."""
    import sys

    from auv_common.ros_io import NOT_REPLAYED
    from auv_evaluation.bag import read_bag
    from auv_evaluation.evaluate3d import evaluate_bag3

    bin_dir = Path(sys.executable).parent
    bag, copy = tmp_path / "bag", tmp_path / "copy"
    _run(runner, bag, "--duration", "3")
    rec = runner.start("recorder", [bin_dir / "recorder", "--out", copy, "--ros-args",
                                    "--params-file", LAWNMOWER])
    rep = runner.start("replay", [bin_dir / "auv-replay", bag, "--rate", "1",
                                  "--wait-subscribers", "1"])
    assert runner.wait(rep, 120) and rep.rc == 0, runner.logs()
    assert runner.wait(rec, 60) and rec.rc == 0, runner.logs()
    a, b = read_bag(bag), read_bag(copy)
    skip = {"/diagnostics": 0, **dict.fromkeys(NOT_REPLAYED, 0)}
    assert {**b.counts, **skip} == {**a.counts, **skip}
    for topic in ros_io.GUIDANCE3_TOPICS:
        assert a.counts[topic] == 301, topic
    cfg = load_config3(LAWNMOWER)
    (_, ta), (_, tb) = evaluate_bag3(bag, cfg, "a"), evaluate_bag3(copy, cfg, "b")
    assert ta.keys() == tb.keys() and len(ta["t"]) == 301
    for col in ta:
        assert np.array_equal(ta[col], tb[col]), col


def test_a_3d_file_with_the_speed_policy_stops_the_guidance_naming_it(runner):
    """The speed policy is the 2-D guidance's: a 3-D mission with guidance.current_gain > 0
    stops los_guidance_node at start, naming the parameter."""
    p = runner.start("guidance", [VENV_BIN / "los_guidance_node", "--ros-args", "--params-file",
                                  str(LAWNMOWER), "-p", "guidance.current_gain:=3.0"])
    assert runner.wait(p, 30), "node did not stop on a bad parameter"
    assert p.rc == Exit.BAD_CONFIG, p.stderr()
    lines = [line for line in p.stderr().splitlines() if "bad configuration" in line]
    assert len(lines) == 1 and "'guidance.current_gain' = 3.0" in lines[0], p.stderr()
