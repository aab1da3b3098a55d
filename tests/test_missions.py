"""Waypoint missions: the example missions end at their last waypoint in-process, bad
waypoint lists stop the nodes at start, and a mission over DDS in lockstep ends on the same
step with the same states as the in-process loop."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auv_common.config import default_config_path, load_params_file
from auv_common.paths import path_from_config
from auv_evaluation.bag import read_bag, trajectory
from auv_evaluation.closed_loop import run_closed_loop
from auv_evaluation.metrics import compute_metrics

ROOT = Path(__file__).resolve().parents[1]
# the missions are the params files there (a campaign file over missions sits beside them)
MISSIONS = sorted(p for p in (ROOT / "examples" / "missions").glob("*.yaml")
                  if "ros__parameters" in p.read_text())
# a short mission for DDS: 51 m at U_d = 2 m/s, two turns (down, then level)
SHORT = {"path.type": "waypoints", "path.waypoints.x": [0.0, 15.0, 35.0, 50.0],
         "path.waypoints.z": [10.0, 10.0, 14.0, 14.0], "path.waypoints.radius": 10.0,
         "initial.x": 0.0, "initial.z": 11.0, "guidance.s0": 0.0,
         "scenario.duration": 60.0, "scenario.t_ss": 10.0}
STATE = ("x", "z", "theta", "u", "w", "q")


def test_examples_ship_two_missions_one_steeper_than_the_paper():
    names = {p.name for p in MISSIONS}
    assert {"survey_dive.yaml", "ridge_crossing.yaml"} <= names
    paper = path_from_config(load_params_file(default_config_path()))
    paper_slope = max(abs(math.tan(paper.point(s).nu_F)) for s in np.linspace(0, 150, 601))
    ridge = path_from_config(load_params_file(ROOT / "examples/missions/ridge_crossing.yaml"))
    ridge_slope = max(abs(math.tan(ridge.point(s).nu_F)) for s in np.linspace(0, ridge.length,
                                                                             601))
    assert ridge_slope > 3.0 * paper_slope  # 0.58 against the tanh's 0.17


@pytest.mark.parametrize("mission", MISSIONS, ids=lambda p: p.stem)
@pytest.mark.parametrize("law", ["smc", "fsmc"])
def test_mission_ends_at_its_last_waypoint(mission, law):
    cfg = load_params_file(mission)
    path = path_from_config(cfg)
    traj = run_closed_loop(cfg, law)
    t_end = traj["t"][-1]
    assert t_end < cfg["scenario.duration"] - 1.0  # ended by the mission, not the clock
    assert traj["s"][-1] >= path.length > traj["s"][-2]  # the first step at the end
    end = math.hypot(traj["x"][-1] - path.x[-1], traj["z"][-1] - path.z[-1])
    assert end < 0.1, f"vehicle {end:.3f} m from the last waypoint"
    assert traj["z"].min() > 0.0
    m = compute_metrics(traj, law, cfg["scenario.t_ss"], cfg["guidance.U_d"])
    assert m["s_e_max_ss"] < 0.05 and m["U_e_max_ss"] < 0.05 and m["final_depth_error"] < 0.05


def test_paper_scenario_unchanged_by_missions(paper_cfg):
    """The paper's run still runs to its duration (the tanh path has no end)."""
    traj = run_closed_loop(paper_cfg, "fsmc", 5.0)
    assert len(traj["t"]) == 501 and traj["t"][-1] == pytest.approx(5.0)


@pytest.mark.parametrize("exe", ["los_guidance_node", "sim_node"])
def test_bad_waypoint_list_stops_the_node_naming_it(runner, exe):
    bad = dict(SHORT, **{"path.waypoints.radius": 200.0})
    p = runner.node(exe, bad)
    assert runner.wait(p, 60.0), runner.logs()
    assert p.rc == 2, runner.logs()
    err = p.stderr()
    assert "bad configuration: parameter 'path.waypoints.radius' = 200" in err, err
    assert "at waypoint 1 is too sharp" in err, err


def test_mission_over_dds_lockstep_matches_in_process(runner, tmp_path):
    from dds_helpers import run_lockstep

    law = "fsmc"
    params = dict(SHORT, **{"controller.law": law})
    run = run_lockstep(runner, tmp_path / "bag", params)
    contents = read_bag(run.bag)
    assert contents.status[-1].startswith("done: mission complete at waypoint 3 at t = "), \
        contents.status
    traj = trajectory(contents)
    cfg = load_params_file(default_config_path(), params)
    ref = run_closed_loop(cfg, law)
    assert 20.0 < ref["t"][-1] < 30.0  # the in-process loop ended the mission too
    assert len(traj["t"]) == len(ref["t"]), (len(traj["t"]), len(ref["t"]), run.logs)
    np.testing.assert_allclose(traj["t"], ref["t"], rtol=0, atol=1e-9)
    diff = {c: float(np.max(np.abs(traj[c] - ref[c]))) for c in STATE}
    assert max(diff.values()) < 1e-9, diff
    assert traj["s"][-1] >= path_from_config(cfg).length > traj["s"][-2]
    assert f"t = {ref['t'][-1]:.2f} s" in contents.status[-1]

    # auv-evaluate --config: nearest-point errors beside the virtual-target ones
    from auv_evaluation.evaluate import evaluate_bag

    _, m, _ = evaluate_bag(run.bag, cfg=cfg)
    near = m["nearest"]
    assert near["s_e_nearest_minus_target_max"] <= 1e-12  # nearest is never farther
    assert near["samples_on_target"] > 0.5 * len(traj["t"])
    # where the target is the nearest point (|x_e| < 1 mm) they agree to second order in x_e
    assert near["s_e_diff_max_on_target"] < 1e-4
    assert near["s_e_max_ss"] <= m["s_e_max_ss"] + 1e-12


MISSION_KEYS = {"scenario.duration", "scenario.t_ss", "initial.x", "initial.z", "path.type",
                "path.waypoints.x", "path.waypoints.z", "path.waypoints.radius", "guidance.s0"}


@pytest.mark.parametrize("mission", MISSIONS, ids=lambda p: p.stem)
def test_mission_files_are_the_paper_scenario_but_the_mission(mission):
    """Same parameter set as the paper's file (a parameter added there must be added here),
    same values except the mission's own."""
    from auv_common.config import read_params_file

    paper, mine = read_params_file(default_config_path()), read_params_file(mission)
    assert set(mine) == set(paper), set(mine) ^ set(paper)
    differ = {k for k in paper if paper[k] != mine[k]}
    assert differ <= MISSION_KEYS, differ - MISSION_KEYS
