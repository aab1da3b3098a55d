"""Campaigns over waypoint missions: per-waypoint depth draws, trials that end with their
mission (not counted as diverged) and equal auv-offline's run of the same draw."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from auv_campaign.runner import Chunk, run_chunk
from auv_campaign.sampling import CampaignError, load_campaign
from auv_common.paths import path_from_config
from auv_evaluation.closed_loop import run_closed_loop
from auv_evaluation.metrics import METRIC_ARRAYS, compute_metrics

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "examples" / "missions" / "random_ridges.yaml"


@pytest.fixture(scope="module")
def camp():
    return load_campaign(CAMPAIGN, trials=4)


def test_each_waypoint_depth_is_drawn_per_trial(camp):
    base_z = camp.base["path.waypoints.z"]
    cfgs = [camp.config(k) for k in range(4)]
    zs = np.array([c["path.waypoints.z"] for c in cfgs])
    assert zs.shape == (4, len(base_z))
    assert np.all(zs.std(axis=0) > 0.0)  # every waypoint moves, independently
    for k, c in enumerate(cfgs):
        draw = camp.draw(k)
        assert [draw[f"path.waypoints.z[{i}]"] for i in range(len(base_z))] == \
            c["path.waypoints.z"]
        assert c["path.waypoints.x"] == camp.base["path.waypoints.x"]
        assert 15.0 <= c["path.waypoints.z"][4] <= 25.0  # clip
        assert abs(c["path.waypoints.z"][2] - base_z[2] + 0.5) <= 1.5  # offset [-2, 1]
    assert load_campaign(CAMPAIGN, trials=4).draw(3) == camp.draw(3)  # reproducible


def test_trials_end_with_their_mission_as_auv_offline_does(camp):
    """A chunk of random missions under both laws: each record is the metrics of the full
    run auv-offline makes of that draw, which ends at the last waypoint (not diverged)."""
    recs = run_chunk(Chunk(("smc", "fsmc"), (0, 1, 2, 3), tuple(camp.draw(k) for k in range(4)),
                           camp.base))
    assert [(r["trial"], r["law"]) for r in recs] == [(k, law) for k in range(4)
                                                      for law in ("smc", "fsmc")]
    for r in recs:
        cfg = camp.config(r["trial"])
        ref = run_closed_loop(cfg, r["law"])
        assert ref["t"][-1] < cfg["scenario.duration"] - 1.0  # the mission ended the run
        assert ref["s"][-1] >= path_from_config(cfg).length > ref["s"][-2]
        m_ref = compute_metrics(ref, r["law"], cfg["scenario.t_ss"], cfg["guidance.U_d"])
        for key in METRIC_ARRAYS:
            assert r[key] == pytest.approx(m_ref[key], rel=1e-12, abs=1e-15), (r["trial"], key)
        assert r["t_end"] == ref["t"][-1] and not r["diverged"]  # complete, not lost


def test_run_chunk_folds_waypoint_draws(camp):
    recs = run_chunk(Chunk(("fsmc",), (0, 1), (camp.draw(0), camp.draw(1)), camp.base))
    assert [r["trial"] for r in recs] == [0, 1] and not any(r["diverged"] for r in recs)
    assert [r["draw"] for r in recs] == [camp.draw(0), camp.draw(1)]


@pytest.mark.parametrize("entry, message", [
    ('"path.waypoints.z[9]": {dist: uniform, offset: [-1, 1]}', r"has 6 elements"),
    ('"initial.z[0]": {dist: uniform, offset: [-1, 1]}', r"not an array parameter"),
    ('"path.waypoints.x[3]": {dist: fixed, value: 54.0}',  # onto waypoint 2 (54, 6)
     r"trial 0: parameters 'path.waypoints.x', 'path.waypoints.z': waypoints 2 and 3 are "
     r"equal"),
])
def test_bad_waypoint_campaigns_are_named(tmp_path, entry, message):
    f = tmp_path / "c.yaml"
    f.write_text(f"base: {ROOT / 'examples/missions/ridge_crossing.yaml'}\ntrials: 2\n"
                 f"parameters:\n  {entry}\n")
    with pytest.raises(CampaignError, match=message):
        load_campaign(f)


def test_star_expands_to_every_waypoint(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(f"base: {ROOT / 'examples/missions/ridge_crossing.yaml'}\ntrials: 2\n"
                 "parameters:\n  \"path.waypoints.z[*]\": {dist: uniform, offset: [-0.5, 0.5]}\n")
    camp = load_campaign(f)
    assert [d.name for d in camp.parameters] == [f"path.waypoints.z[{i}]" for i in range(6)]
