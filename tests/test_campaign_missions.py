"""Campaigns over waypoint missions: per-waypoint depth draws, the batched engine on the
waypoint path against the scalar loop, missions that end are not counted as diverged."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from auv_campaign.batch import run_batch
from auv_campaign.runner import Chunk, run_chunk
from auv_campaign.sampling import CampaignError, load_campaign
from auv_evaluation.closed_loop import run_closed_loop
from auv_evaluation.metrics import compute_metrics
from auv_los_guidance.paths import path_from_config

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "examples" / "missions" / "random_ridges.yaml"
STATE = ("x", "z", "theta", "u", "w", "q", "s", "tau_u", "tau_q")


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


@pytest.mark.parametrize("law", ["smc", "fsmc"])
def test_batch_matches_the_scalar_loop_on_random_missions(camp, law):
    cfgs = [camp.config(k) for k in range(4)]
    res = run_batch(cfgs, law, capture=True)
    for i, cfg in enumerate(cfgs):
        ref = run_closed_loop(cfg, law)
        tr = res.trial_trajectory(i)
        assert len(tr["t"]) == len(ref["t"]), i  # ends on the same step: the mission's end
        assert ref["t"][-1] < cfg["scenario.duration"] - 1.0
        assert ref["s"][-1] >= path_from_config(cfg).length > ref["s"][-2]
        for c in STATE:
            np.testing.assert_allclose(tr[c], ref[c], rtol=0,
                                       atol=1e-6 * max(1.0, float(np.max(np.abs(ref[c])))))
        m_ref = compute_metrics(ref, law, cfg["scenario.t_ss"], cfg["guidance.U_d"])
        m = res.trial_metrics(i)
        for key, want in m_ref.items():
            if key != "law":
                assert m[key] == pytest.approx(want, rel=1e-6, abs=1e-9), (i, key)
    assert not res.diverged.any()  # ended missions are complete, not lost


def test_run_chunk_folds_waypoint_draws(camp):
    recs = run_chunk(Chunk("fsmc", (0, 1), (camp.draw(0), camp.draw(1)), camp.base))
    assert [r["trial"] for r in recs] == [0, 1] and not any(r["diverged"] for r in recs)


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
