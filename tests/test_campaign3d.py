"""auv-campaign on a 3-D mission (examples/remus/lawnmower_campaign.yaml): the draws of the
REMUS campaign on the lawnmower's base, every 3-D law on the same draws, trial k equal to
auv-mission3d of the command the report prints for it, success by the per-leg targets with
the mission's end required, and the report's 3-D columns."""

from __future__ import annotations

import json
import math
import shlex

import pytest

from auv_campaign.cli import main as campaign_main
from auv_campaign.cli import offline_command
from auv_campaign.runner import plan_chunks, run_chunk, trial_record
from auv_campaign.sampling import CampaignError, load_campaign
from auv_campaign.scoring import scoring
from auv_evaluation.mission3d import BOUNDS3, METRICS3
from auv_evaluation.mission3d import main as mission3d_main
from dds_helpers import ROOT

EXAMPLE = ROOT / "examples" / "remus" / "lawnmower_campaign.yaml"


@pytest.fixture(scope="module")
def campaign():
    return load_campaign(EXAMPLE, trials=3)


@pytest.fixture(scope="module")
def records(campaign):
    return [r for c in plan_chunks(campaign, 3) for r in run_chunk(c)]


def test_a_3d_base_runs_every_3d_law_on_the_remus_draws(campaign):
    assert campaign.laws == ("robust", "pid_los", "smc", "fsmc")
    assert scoring(campaign.base).kind == "3d"
    assert campaign.base["path3d.type"] == "lawnmower"
    draw = campaign.draw(2)
    assert 0.0 <= draw["current.speed"] <= 0.5 and abs(draw["current.direction"]) <= math.pi
    assert sum(name.startswith("plant.scale.") for name in draw) == 32
    cfg = campaign.config(2)
    assert cfg["current.speed"] == draw["current.speed"]
    assert cfg["guidance3d.delta_h"] == campaign.base["guidance3d.delta_h"]


def test_trial_k_equals_auv_mission3d_of_its_printed_command(campaign, records, capsys):
    assert len(records) == 12
    for r in records:
        argv = shlex.split(offline_command(campaign, r["trial"], r["law"]))
        assert argv[0] == "auv-mission3d"
        capsys.readouterr()
        assert mission3d_main(argv[1:]) == 0  # as printed: the result on stdout, no files
        out = capsys.readouterr().out
        ref = json.loads(out[out.index("\n[") + 1:])[0]
        assert ref["ending"] == r["ending"] == "mission complete"
        assert ref["t_end"] == r["t_end"]
        for key in METRICS3:
            assert r[key] == ref["worst_leg"][key], (r["trial"], r["law"], key)
        ok = (ref["worst_leg"]["max_cross_track"] <= 0.10
              and ref["worst_leg"]["max_depth_error"] <= 0.10
              and ref["worst_leg"]["fins_at_limit_fraction"] == 0.0)
        assert r["success"] is ok and (not ok) == bool(r["spec_failures"]), r


def test_a_mission_that_does_not_reach_its_end_fails(records):
    r = records[0]
    metrics = {key: r[key] for key in METRICS3}
    sc = scoring({"path3d.type": "lawnmower"})
    good = trial_record(0, "robust", {}, metrics, r["t_end"], "mission complete", sc)
    cut = trial_record(0, "robust", {}, metrics, 500.0, "ran", sc)
    assert good["success"] is (not good["spec_failures"])
    assert not cut["success"]
    assert cut["spec_failures"][0] == "mission not ended at t = 500.00 s (ran)"


def test_a_2d_law_on_a_3d_base_is_named(tmp_path):
    with pytest.raises(CampaignError, match="law: expected one of all, robust, pid_los, smc, "
                                            "fsmc for a 3D base, got 'smc_bl'"):
        load_campaign(EXAMPLE, law="smc_bl")
    with pytest.raises(CampaignError, match="got 'pid_los'"):
        load_campaign(ROOT / "examples" / "remus" / "robustness.yaml", law="pid_los")


def test_the_report_judges_by_the_legs_targets(tmp_path, capsys):
    out = tmp_path / "report"
    assert campaign_main([str(EXAMPLE), "--trials", "2", "--out", str(out),
                          "--no-progress"]) == 0
    doc = json.loads((out / "campaign.json").read_text())
    assert doc["campaign"]["spec_bounds"] == BOUNDS3 and doc["campaign"]["spec_inclusive"]
    assert {r["law"] for r in doc["trials"]} == {"robust", "pid_los", "smc", "fsmc"}
    assert set(METRICS3) <= set(doc["trials"][0])
    md = (out / "campaign.md").read_text()
    for text in ("## Success rate against the 3-D mission's targets", "cross-track ≤ 0.1 m",
                 "fins never at their limits", "| ROBUST | 2 |", "| PID_LOS | 2 |",
                 "max cross-track on a leg [m]", "auv-mission3d"):
        assert text in md, text
    assert "| ROBUST | 2 |" in capsys.readouterr().out
    for png in ("hist_max_cross_track.png", "hist_more.png", "scatter_max_cross_track.png"):
        assert (out / png).stat().st_size > 10_000 and f"]({png})" in md
