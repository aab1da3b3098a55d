"""auv-campaign on the REMUS 100 (examples/remus/robustness.yaml): true-plant scales, current
and a noise seed per trial; trial k equals auv-offline of the command the report prints for it;
success is the REMUS 100 targets, fins included, from the in-process log's actuator columns."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import numpy as np
import pytest

from auv_campaign.cli import main as campaign_main
from auv_campaign.cli import offline_command
from auv_campaign.runner import Chunk, run_chunk
from auv_campaign.sampling import SAMPLEABLE, CampaignError, load_campaign, trial_config
from auv_common.config import REMUS_SCALED
from auv_evaluation.closed_loop import COLUMNS, run_closed_loop, run_metrics, setup
from auv_evaluation.metrics import REMUS_BOUNDS, actuator_metrics
from auv_evaluation.offline import config_from_args
from auv_evaluation.remus_loop import COLUMNS as ACTUATORS
from auv_evaluation.remus_loop import RATES
from auv_vehicles import load_coefficients

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "remus" / "robustness.yaml"
DURATION, T_SS = 20.0, 10.0  # s: a short run of every draw (the compiled loop: ~0.1 s each)


@pytest.fixture(scope="module")
def campaign():
    return load_campaign(EXAMPLE, trials=40, duration=DURATION, t_ss=T_SS)


def test_the_campaign_draws_every_scale_a_current_and_a_noise_seed(campaign):
    names = {d.name for d in campaign.parameters}
    assert names == {f"plant.scale.{n}" for n in REMUS_SCALED} | {
        "current.speed", "current.direction", "noise.seed"}
    draws = [campaign.draw(k) for k in range(campaign.n_trials)]
    scales = np.array([[d[f"plant.scale.{n}"] for n in REMUS_SCALED] for d in draws])
    assert 0.8 <= scales.min() < 0.85 and 1.15 < scales.max() <= 1.2
    speeds = np.array([d["current.speed"] for d in draws])
    assert 0.0 <= speeds.min() < 0.1 and 0.4 < speeds.max() <= 0.5
    seeds = [d["noise.seed"] for d in draws]
    assert all(s == int(s) for s in seeds) and len(set(seeds)) == len(seeds)
    cfg = campaign.config(3)
    assert isinstance(cfg["noise.seed"], int) and cfg["noise.seed"] == seeds[3]


def test_a_trial_scales_the_true_plant_not_the_controllers_model(campaign):
    su = setup(campaign.config(0), "robust")
    draw = campaign.draw(0)
    c = load_coefficients()
    file_model, true_model = su.plant.alloc.model, su.plant.sim.model
    assert file_model.fin_k_s == pytest.approx(0.5 * c["rho"] * c["A_s"] * c["CL_delta_s"])
    assert true_model.fin_k_s == pytest.approx(file_model.fin_k_s
                                               * draw["plant.scale.CL_delta_s"], rel=1e-12)
    assert true_model.a55 == pytest.approx(-c["M_qdot"] * draw["plant.scale.M_qdot"])
    assert file_model.a55 == -c["M_qdot"]


def test_a_paper_parameter_on_the_remus_base_is_named(tmp_path):
    for pattern, match in (("plant.m11", r"'plant.m11' is not a parameter of plant.model "
                                         r"'remus100'"),
                           ("disturbance.*", r"'disturbance.\*' matches no sampleable "
                                             r"parameter .* of plant.model 'remus100'")):
        f = tmp_path / "c.yaml"
        f.write_text(f"base: {EXAMPLE.parent / 'variable_depth.yaml'}\n"
                     f"parameters:\n  \"{pattern}\": {{dist: uniform, rel: 0.1}}\n")
        with pytest.raises(CampaignError, match=match):
            load_campaign(f)
    assert "noise.seed" in SAMPLEABLE and "sim.substeps" not in SAMPLEABLE


@pytest.fixture(scope="module")
def records(campaign):
    trials = (0, 1, 2, 3)
    return run_chunk(Chunk(("robust", "fsmc"), trials, tuple(campaign.draw(k) for k in trials),
                           campaign.base))


def test_trial_k_equals_auv_offline_of_its_printed_command(campaign, records):
    """States to 1e-9 over the run, actuator columns included; metrics, the fins' too, and
    the verdict against the REMUS 100 targets the same."""
    for r in records:
        k, law = r["trial"], r["law"]
        cfg = trial_config(campaign.base, campaign.draw(k))
        offline_cfg = config_from_args(shlex.split(offline_command(campaign, k, law))[1:])[0]
        got, ref = run_closed_loop(cfg, law), run_closed_loop(offline_cfg, law)
        assert len(got["t"]) == len(ref["t"]) == int(round(DURATION / 0.01)) + 1
        for name in COLUMNS + ACTUATORS + RATES:
            np.testing.assert_allclose(got[name], ref[name], rtol=0, atol=1e-9,
                                       err_msg=f"trial {k} {law}, {name}")
        m, t_end, ending = run_metrics(offline_cfg, law)
        assert ending == "ran" and r["t_end"] == t_end
        for key in REMUS_BOUNDS:
            assert r[key] == pytest.approx(m[key], rel=1e-12, abs=1e-15), (k, law, key)
        fins = actuator_metrics(ref, T_SS, np.radians(15.0), np.radians(300.0))
        assert r["stern_plane_at_limit_fraction"] == fins["stern_plane_at_limit_fraction"]
        assert r["delta_s_rate_median_of_limit"] == pytest.approx(
            fins["delta_s_rate_median_of_limit"], rel=1e-12)
        ok = (m["s_e_max_ss"] <= 0.05 and m["stern_plane_at_limit_fraction"] == 0.0
              and m["delta_s_rate_median_of_limit"] <= 0.2)
        assert r["success"] is ok and (not ok) == bool(r["spec_failures"]), r


def test_the_log_holds_the_actuators_and_their_rates(campaign):
    traj = run_closed_loop(campaign.config(1), "robust", duration=2.0)
    assert 0.0 < np.max(np.abs(traj["delta_s"])) <= np.radians(15.0)
    assert np.all(traj["n"] > 0.0)
    for name, rate in zip(ACTUATORS, RATES):
        assert traj[rate][0] == 0.0
        np.testing.assert_allclose(traj[rate][1:], np.diff(traj[name]) / 0.01, rtol=1e-12)


def test_the_report_judges_by_the_remus_targets(tmp_path, capsys):
    out = tmp_path / "report"
    rc = campaign_main([str(EXAMPLE), "--trials", "3", "--law", "robust", "--duration",
                        str(DURATION), "--t-ss", str(T_SS), "--out", str(out),
                        "--no-progress"])
    assert rc == 0
    doc = json.loads((out / "campaign.json").read_text())
    assert doc["campaign"]["spec_bounds"] == REMUS_BOUNDS and doc["campaign"]["spec_inclusive"]
    rec = doc["trials"][0]
    assert set(REMUS_BOUNDS) <= set(rec) and "plant.scale.CL_delta_s" in rec["draw"]
    md = (out / "campaign.md").read_text()
    for text in ("## Success rate against the REMUS 100 targets", "stern plane never at its "
                 "limit", "s_e ≤ 0.05 m", "| ROBUST | 3 |"):
        assert text in md, text
    assert "REMUS 100 targets" in capsys.readouterr().out
    for png in ("hist_s_e_max_ss.png", "scatter_s_e_max_ss.png"):
        assert (out / png).stat().st_size > 10_000 and f"]({png})" in md


def test_a_strong_head_current_does_not_wind_the_command_filter_up():
    """Trial 171 (0.48 m/s head current): the transient overshoots the path; with the
    compensation xi unbounded the raw q_d far beyond the filter's limit wound xi up until
    sigma_bar steered away and the vehicle dived to 146 m (max s_e 132 m)."""
    c = load_campaign(EXAMPLE)
    m, _, ending = run_metrics(c.config(171), "robust")
    assert ending == "ran" and m["s_e_max_ss"] < 0.1 and m["max_depth"] < 16.0, m
