"""auv-campaign: sampling, a trial against auv-offline of its printed command, split
invariance, the report.

A trial runs the one closed loop of auv-offline (auv_evaluation.closed_loop): trial k of the
campaign must equal ``auv-offline`` with the command the report prints for it, in every
state to 1e-9 over the full 100 s run (both lose-control trials, like trial 10 whose torque
saturates and whose vehicle tumbles, and regular ones), and its metrics to 1e-12.
"""

from __future__ import annotations

import json
import math
import shlex
import sys
from pathlib import Path

import numpy as np
import pytest

from auv_campaign.cli import main as campaign_main
from auv_campaign.cli import offline_command
from auv_campaign.runner import Chunk, execute, plan_chunks, run_chunk
from auv_campaign.sampling import CampaignError, load_campaign, trial_config
from auv_common.config import default_config_path, load_params_file
from auv_evaluation.closed_loop import COLUMNS, run_closed_loop, run_metrics
from auv_evaluation.metrics import METRIC_ARRAYS, METRIC_KEYS, compute_metrics
from auv_evaluation.offline import config_from_args
from auv_evaluation.offline import main as offline_main

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "robustness.yaml"
STATES = ("x", "z", "theta", "u", "w", "q")
REGULAR = (0, 3, 4, 6)  # trials of the example campaign that track the path
LOST = (10,)  # loses control under both laws (compared on metrics only)


@pytest.fixture(scope="module")
def campaign():
    return load_campaign(EXAMPLE)


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


# --- sampling -----------------------------------------------------------------------------


def test_trial_draw_independent_of_batch_size():
    small, large = load_campaign(EXAMPLE, trials=10), load_campaign(EXAMPLE, trials=100)
    for k in (0, 3, 9):
        assert small.draw(k) == large.draw(k)
    chunks = plan_chunks(large, chunk_size=7)
    by_trial = {t: d for c in chunks for t, d in zip(c.trials, c.draws)}
    assert all(c.laws == ("smc", "fsmc", "robust") for c in chunks)
    assert by_trial[9] == small.draw(9)
    assert small.draw(1) != small.draw(2)
    assert load_campaign(EXAMPLE, seed=1).draw(3) != small.draw(3)


def test_draws_follow_the_campaign_file(campaign):
    base = load_params_file(default_config_path())
    for k in range(50):
        d = campaign.draw(k)
        for name in ("plant.m11", "plant.m22", "plant.d33", "plant.B", "plant.l_cb"):
            assert 0.8 * base[name] <= d[name] <= 1.2 * base[name]
        assert d["plant.du2"] == 0.0 and d["plant.dq3"] == 0.0  # zero coefficients stay zero
        assert d["disturbance.tau_Ez"] == 2.0 * base["disturbance.tau_Ez"]
        assert 10.0 <= d["initial.z"] <= 12.0 and 1.2 <= d["initial.u"] <= 1.8
        assert "nominal.m11" not in d  # the controller keeps the nominal model
    assert campaign.laws == ("smc", "fsmc", "robust")  # law: all (issue 11's column)


@pytest.mark.parametrize("body, message", [
    ("parameters: {plant.nope: 1.0}", "matches no sampleable"),
    ("parameters: {sim.dt: {dist: uniform, low: 0.01, high: 0.02}}", "cannot vary per trial"),
    ("parameters: {plant.m11: {dist: gamma, rel: 0.2}}", "dist must be"),
    ("parameters: {plant.m11: {dist: uniform, rel: 0.2, sigma: 1}}", "unexpected key 'sigma'"),
    ("parameters: {plant.m11: {dist: uniform, rel: 0.2, factor: [1, 2]}}", "uniform needs"),
    ("parameters: {initial.u: {dist: uniform, low: -1.0, high: -0.5}}", "initial.u"),
    ("law: pid", "law: expected"),
    ("trials: 0", "trials: expected"),
    ("surprise: 1", "unknown key"),
])
def test_campaign_file_errors(tmp_path, body, message):
    f = tmp_path / "c.yaml"
    f.write_text(f"base: paper\n{body}\n")
    with pytest.raises(CampaignError, match=message):
        load_campaign(f)


# --- a trial is auv-offline of its command -------------------------------------------------


@pytest.fixture(scope="module")
def trials_and_offline(campaign):
    """Trials REGULAR + LOST: the campaign's config and the printed command's, both laws."""
    out = {}
    for k in REGULAR + LOST:
        cfg = trial_config(campaign.base, campaign.draw(k))
        for law in ("smc", "fsmc"):
            argv = shlex.split(offline_command(campaign, k, law))[1:]
            out[k, law] = (cfg, config_from_args(argv)[0])
    return out


def test_trial_config_is_the_printed_commands_config(trials_and_offline):
    for (k, law), (cfg, offline_cfg) in trials_and_offline.items():
        assert {n: cfg[n] for n in offline_cfg} == offline_cfg, (k, law)


@pytest.mark.parametrize("law", ["smc", "fsmc"])
def test_trial_states_equal_auv_offline_over_the_full_run(trials_and_offline, law):
    n = int(round(100.0 / 0.01)) + 1
    for k in REGULAR + LOST:
        cfg, offline_cfg = trials_and_offline[k, law]
        got, ref = run_closed_loop(cfg, law), run_closed_loop(offline_cfg, law)
        assert len(got["t"]) == len(ref["t"]) == n
        for name in COLUMNS:
            np.testing.assert_allclose(got[name], ref[name], rtol=0, atol=1e-9,
                                       err_msg=f"trial {k}, {name}")


def test_chunk_records_equal_the_metrics_of_the_offline_run(campaign, trials_and_offline):
    laws = ("smc", "fsmc", "smc_bl")
    trials = REGULAR[:2] + LOST
    recs = run_chunk(Chunk(laws, trials, tuple(campaign.draw(k) for k in trials),
                           campaign.base))
    assert [(r["trial"], r["law"]) for r in recs] == [(k, law) for k in trials for law in laws]
    for r in recs:
        cfg = trial_config(campaign.base, campaign.draw(r["trial"]))
        traj = run_closed_loop(cfg, r["law"])
        m = compute_metrics(traj, r["law"], cfg["scenario.t_ss"], cfg["guidance.U_d"])
        for key in METRIC_ARRAYS:
            assert r[key] == pytest.approx(m[key], rel=1e-12, abs=1e-15), (r["trial"], key)
        assert r["t_end"] == traj["t"][-1] and not r["diverged"]
    assert {r["trial"] for r in recs if not r["success"]} >= set(LOST)


def test_divergence_is_a_failure_named_with_its_time(paper_cfg):
    paper_cfg.update({"scenario.duration": 2.0, "scenario.t_ss": 0.0, "nominal.m33": 1e12,
                      "controller.tau_q_max": math.inf, "controller.tau_u_max": math.inf})
    from auv_campaign.runner import trial_record

    metrics, t_end, ending = run_metrics(paper_cfg, "fsmc")
    rec = trial_record(0, "fsmc", {}, metrics, t_end, ending)
    assert rec["diverged"] and not rec["success"] and t_end < 2.0
    assert rec["spec_failures"][0] == f"diverged at t = {t_end:.2f} s"


# --- scale-out: identical whatever the split --------------------------------------------


@pytest.fixture(scope="module")
def small_campaign():
    return load_campaign(EXAMPLE, trials=6, duration=12.0, t_ss=8.0)


@pytest.fixture(scope="module")
def reference_records(small_campaign):
    return execute(plan_chunks(small_campaign, chunk_size=6), workers=1, progress=False)


@pytest.mark.processes
def test_results_identical_for_chunking_and_workers(small_campaign, reference_records):
    assert len(reference_records) == 18  # 6 trials x 3 laws
    assert execute(plan_chunks(small_campaign, chunk_size=4), progress=False) \
        == reference_records
    assert execute(plan_chunks(small_campaign, chunk_size=2), workers=2, progress=False) \
        == reference_records


@pytest.mark.processes
def test_results_identical_on_dask_local_cluster(small_campaign, reference_records):
    from dask import distributed  # a test dependency: fail, never skip, when missing
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        records = execute(plan_chunks(small_campaign, chunk_size=3),
                          scheduler=cluster.scheduler_address, progress=False)
    assert records == reference_records


def test_scheduler_without_dask_is_a_clear_error(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails
    rc = campaign_main([str(EXAMPLE), "--trials", "2", "--duration", "2", "--t-ss", "1",
                        "--scheduler", "tcp://127.0.0.1:1", "--no-progress"])
    assert rc == 2
    assert "--scheduler needs dask.distributed" in capsys.readouterr().err


# --- CLI and report ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign")
    rc = campaign_main([str(EXAMPLE), "--trials", "6", "--duration", "70", "--out", str(out)])
    assert rc == 0
    return out


def test_report_files(report_dir):
    doc = json.loads((report_dir / "campaign.json").read_text())
    assert len(doc["trials"]) == 18 and doc["campaign"]["seed"] == 20240601
    assert {r["law"] for r in doc["trials"]} == {"smc", "fsmc", "robust"}
    rec = doc["trials"][0]
    assert set(METRIC_KEYS) <= set(rec) and "plant.m22" in rec["draw"]
    assert set(doc["summary"]) == {"smc", "fsmc", "robust"}
    md = (report_dir / "campaign.md").read_text()
    for text in ("## Success rate against the paper's bounds", "| SMC | 6 |", "| FSMC | 6 |",
                 "| ROBUST | 6 |",
                 "p50", "## Worst trials", "--trial", "## Sensitivity"):
        assert text in md
    for png in ("hist_s_e_max_ss.png", "hist_chattering.png", "scatter_s_e_max_ss.png"):
        assert (report_dir / png).stat().st_size > 10_000
        assert f"]({png})" in md


def test_printed_command_reproduces_a_trial(report_dir, capsys):
    doc = json.loads((report_dir / "campaign.json").read_text())
    rec = next(r for r in doc["trials"] if r["trial"] == 4 and r["law"] == "fsmc")
    capsys.readouterr()
    assert campaign_main([str(EXAMPLE), "--trial", "4", "--law", "fsmc",
                          "--duration", "70"]) == 0
    (rerun,) = json.loads(capsys.readouterr().out)
    assert rerun["draw"] == rec["draw"]
    for key in METRIC_ARRAYS:
        assert _rel(rerun["metrics"][key], rec[key]) < 0.01, key
    # the equivalent auv-offline command line gives the same scalar run
    argv = shlex.split(rerun["auv_offline"])[1:]
    assert offline_main(argv) == 0
    offline = json.loads(capsys.readouterr().out)
    assert offline["s_e_max_ss"] == rerun["metrics"]["s_e_max_ss"]
