"""The paper's scenario end to end, in-process: the reproduction criteria of
docs/paper_notes.md."""

from __future__ import annotations

import json

import numpy as np
import pytest

from auv_common.config import default_config_path, load_params_file
from auv_evaluation.closed_loop import COLUMNS, run_closed_loop
from auv_evaluation.metrics import (
    METRIC_KEYS,
    PAPER_BOUNDS,
    compute_metrics,
    spec_failures,
)
from auv_evaluation.offline import main as offline_main

LAWS = ("smc", "fsmc")


def total_variation_rate(t: np.ndarray, y: np.ndarray) -> float:
    """Total variation of y per second over the span of t (numpy, independent of the tools)."""
    return float(np.sum(np.abs(np.diff(y))) / (t[-1] - t[0]))


@pytest.fixture(scope="module")
def cfg():
    return load_params_file(default_config_path())


@pytest.fixture(scope="module")
def runs(cfg):
    """The two 100 s runs of the paper's scenario, computed once."""
    out = {}
    for law in LAWS:
        traj = run_closed_loop(cfg, law)
        out[law] = (traj, compute_metrics(traj, law, cfg["scenario.t_ss"], cfg["guidance.U_d"]))
    return out


def test_trajectory_table(runs, cfg):
    traj, _ = runs["smc"]
    assert tuple(traj) == COLUMNS
    n = int(round(cfg["scenario.duration"] / cfg["sim.dt"])) + 1
    assert all(len(v) == n for v in traj.values())  # ran to the end, nothing blew up
    np.testing.assert_allclose(traj["t"], np.arange(n) * cfg["sim.dt"], atol=1e-9)
    assert traj["x"][0] == 2.0 and traj["z"][0] == 11.0 and traj["u"][0] == 1.5


@pytest.mark.parametrize("law", LAWS)
def test_spec5_steady_state(runs, law):
    _, m = runs[law]
    assert m["law"] == law and m["t_ss"] == 60.0
    assert m["s_e_max_ss"] < 0.05
    assert m["nu_e_max_ss"] < 0.01
    assert m["U_e_max_ss"] < 0.05
    assert m["final_depth_error"] < 0.05
    assert spec_failures(m) == []


@pytest.mark.parametrize("law", LAWS)
def test_spec5_depth_profile(runs, law):
    """Surfaces to about 7.5 m, then dives to 12.5 m."""
    traj, m = runs[law]
    assert abs(m["min_depth"] - 7.5) < 0.35
    assert abs(m["max_depth"] - 12.5) < 0.1
    z = traj["z"]
    assert np.argmin(z) < np.argmax(z)  # surfacing comes first
    assert traj["z"][-1] == pytest.approx(12.5, abs=0.05)


def test_fsmc_chatters_far_less_than_smc(runs):
    _, smc = runs["smc"]
    _, fsmc = runs["fsmc"]
    assert fsmc["tv_tau_u_ss"] * 10.0 <= smc["tv_tau_u_ss"]
    assert fsmc["tv_tau_q_ss"] * 10.0 <= smc["tv_tau_q_ss"]
    assert fsmc["energy_tau_q"] < smc["energy_tau_q"]


def test_fsmc_kappa_within_bounds(runs, cfg):
    traj, _ = runs["fsmc"]
    for ax in ("u", "q"):
        k = traj[f"kappa_{ax}"]
        assert np.all(k >= cfg[f"fuzzy.kappa_{ax}_min"])
        assert np.all(k <= cfg[f"fuzzy.kappa_{ax}_max"])
        assert np.ptp(k) > 0.0  # the fuzzy layer actually tuned it
    smc_traj, _ = runs["smc"]
    assert np.all(smc_traj["kappa_u"] == cfg["controller.kappa_u"])


def test_derivative_method_is_not_the_source_of_chattering(runs, cfg):
    """docs/paper_notes.md: the feed-forward derivatives vary far less than the SMC wrench does.

    Over t >= 60 s, total variation per second of nominal.m33 * q_d_dot (resp.
    nominal.m11 * u_d_dot) is < 10 % of that of tau_q (resp. tau_u) under SMC, so the
    chattering comes from the sgn switching, not from the differentiators.
    """
    traj, m = runs["smc"]
    ss = traj["t"] >= cfg["scenario.t_ss"]
    t = traj["t"][ss]
    ff_q = total_variation_rate(t, cfg["nominal.m33"] * traj["q_d_dot"][ss])
    ff_u = total_variation_rate(t, cfg["nominal.m11"] * traj["u_d_dot"][ss])
    assert ff_q < 0.1 * m["tv_tau_q_ss"]
    assert ff_u < 0.1 * m["tv_tau_u_ss"]
    assert ff_q > 0.0 and ff_u > 0.0  # the columns are live, the comparison not vacuous


def test_lockstep_run_is_deterministic(cfg):
    a = run_closed_loop(cfg, "fsmc", duration=5.0)
    b = run_closed_loop(cfg, "fsmc", duration=5.0)
    for name in COLUMNS:
        np.testing.assert_array_equal(a[name], b[name])


def test_offline_compare_writes_json(tmp_path, runs, cfg, capsys):
    out = tmp_path / "sub" / "metrics.json"
    assert offline_main(["--compare", "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    assert json.loads(capsys.readouterr().out) == data  # printed and written alike
    assert [m["law"] for m in data] == ["smc", "fsmc", "robust"]
    for m in data:
        assert set(METRIC_KEYS) <= set(m)
        assert m["spec_failures"] == []
        _, ref = runs[m["law"]] if m["law"] in runs else (None, compute_metrics(
            run_closed_loop(cfg, m["law"]), m["law"], cfg["scenario.t_ss"], cfg["guidance.U_d"]))
        for k in METRIC_KEYS:
            assert m[k] == ref[k], k  # same deterministic run as in-process


@pytest.mark.parametrize("path", ["line", "sine"])
def test_offline_other_paths_meet_spec5(tmp_path, path, capsys):
    out = tmp_path / f"{path}.json"
    assert offline_main(["--compare", "--path", path, "--out", str(out)]) == 0
    capsys.readouterr()
    data = json.loads(out.read_text())
    assert [m["law"] for m in data] == ["smc", "fsmc", "robust"]
    for m in data:
        assert m["spec_failures"] == []
        for key, bound in PAPER_BOUNDS.items():
            assert m[key] < bound, (path, m["law"], key)


def test_offline_single_law_and_bad_config(tmp_path, capsys):
    out = tmp_path / "one.json"
    assert offline_main(["--law", "smc_bl", "--duration", "61", "--out", str(out)]) == 0
    m = json.loads(out.read_text())
    assert m["law"] == "smc_bl" and set(METRIC_KEYS) <= set(m)
    assert m["t_ss"] == 60.0
    capsys.readouterr()
    assert offline_main(["--config", str(tmp_path / "missing.yaml")]) == 2
    err = capsys.readouterr().err
    assert "auv-offline" in err and "missing.yaml" in err


def test_offline_duration_shorter_than_t_ss_scores_the_second_half(capsys):
    """--duration below scenario.t_ss (60 s) leaves no steady-state window of its own: the CLI
    scores the run's second half and says so (issue 24; it exited 2 before), never with a
    traceback from compute_metrics."""
    try:
        rc = offline_main(["--duration", "2"])
    except Exception as exc:  # noqa: BLE001 - any uncaught exception is the failure here
        pytest.fail(f"auv-offline --duration 2 raised {type(exc).__name__}: {exc}")
    assert rc == 0
    assert "scenario.t_ss = 60 s is not before the run's end at 2 s" in capsys.readouterr().err


# ---------------------------------------------------------------- metrics on a synthetic table


def _synthetic():
    t = np.arange(0.0, 10.01, 0.5)  # 21 samples
    n = len(t)
    return {
        "t": t, "z": np.linspace(5.0, 9.0, n), "x_e": np.full(n, 0.3), "z_e": np.full(n, 0.4),
        "nu_e": np.where(t >= 5.0, -0.02, 0.5), "U": np.full(n, 2.1),
        "z_F": np.full(n, 9.25), "tau_u": np.where(np.arange(n) % 2 == 0, 10.0, -10.0),
        "tau_q": np.full(n, 3.0), "sat_u": np.zeros(n), "sat_q": (t >= 9.0).astype(float),
    }


def test_compute_metrics_hand_values():
    m = compute_metrics(_synthetic(), "smc", 5.0, 2.0)
    assert tuple(m) == METRIC_KEYS
    assert m["s_e_max_ss"] == pytest.approx(0.5)
    assert m["nu_e_max_ss"] == pytest.approx(0.02)
    assert m["U_e_max_ss"] == pytest.approx(0.1)
    assert m["final_depth_error"] == pytest.approx(0.25)
    assert (m["min_depth"], m["max_depth"]) == (5.0, 9.0)
    # t >= 5: 11 samples alternating +-10 -> 10 jumps of 20 over 5 s
    assert m["tv_tau_u_ss"] == pytest.approx(40.0)
    assert m["tv_tau_q_ss"] == 0.0
    assert m["energy_tau_u"] == pytest.approx(100.0 * 10.0)  # left rectangles, ZOH
    assert m["energy_tau_q"] == pytest.approx(9.0 * 10.0)
    assert m["iae_s_e"] == pytest.approx(0.5 * 10.0)
    assert m["saturated_fraction"] == pytest.approx(3 / 21)
    assert spec_failures(m) == [
        f"s_e_max_ss = {0.5:.4g} >= 0.05", f"nu_e_max_ss = {0.02:.4g} >= 0.01",
        f"U_e_max_ss = {0.1:.4g} >= 0.05", f"final_depth_error = {0.25:.4g} >= 0.05"]


def test_compute_metrics_errors():
    traj = _synthetic()
    with pytest.raises(ValueError, match="before t_ss"):
        compute_metrics(traj, "smc", 50.0, 2.0)
    del traj["tau_q"]
    with pytest.raises(KeyError, match="tau_q"):
        compute_metrics(traj, "smc", 5.0, 2.0)


def test_steady_window_clamps_only_a_run_that_ends_before_it():
    from auv_evaluation.metrics import steady_window

    assert steady_window(60.0, 100.0) == (60.0, "")
    start, why = steady_window(60.0, 10.0)
    assert start == 5.0 and "60 s is not before the run's end at 10 s" in why
    assert steady_window(10.0, 10.0)[0] == 5.0  # no sample after the end either
