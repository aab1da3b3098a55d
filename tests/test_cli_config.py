"""Command-line tools name where a bad value came from: the command line, the file, the
campaign file (auv-offline, auv-campaign over the one config loader)."""

from __future__ import annotations

import pytest

from auv_common.config import ConfigError


@pytest.mark.parametrize(("argv", "origin", "name"), [
    (["--set", "guidance.k9=1"], "--set guidance.k9", "unknown parameter 'guidance.k9'"),
    (["--set", "guidance.k1=-1"], "--set guidance.k1", "parameter 'guidance.k1' = -1"),
    (["--duration", "-3"], "--duration", "parameter 'scenario.duration' = -3.0"),
])
def test_offline_error_names_where_the_bad_value_came_from(argv, origin, name, capsys):
    """A value given on the command line is blamed on the command line, not on the file."""
    from auv_evaluation.offline import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"auv-offline: {origin}: {name}"), err
    assert "config file" not in err


def test_campaign_override_error_names_the_campaign_file(tmp_path):
    from auv_campaign.sampling import CampaignError, load_campaign

    camp = tmp_path / "c.yaml"
    camp.write_text("name: c\noverrides: {guidance.k9: 1.0}\nparameters: {}\n")
    with pytest.raises((ConfigError, CampaignError),
                       match=rf"campaign file '{camp}': overrides: unknown parameter"):
        load_campaign(camp)


# --- a run shorter than scenario.t_ss: the window clamped, and said so ---------------------


def test_offline_run_shorter_than_t_ss_is_scored_on_its_second_half(capsys):
    import json

    from auv_common.config import paper_config
    from auv_evaluation.closed_loop import run_closed_loop
    from auv_evaluation.metrics import METRIC_ARRAYS, compute_metrics
    from auv_evaluation.offline import main as offline_main

    assert offline_main(["--duration", "10", "--law", "smc"]) == 0
    out = capsys.readouterr()
    m = json.loads(out.out)
    assert m["t_ss"] == 5.0 and "clamped to the run's second half, t >= 5 s" in m["t_ss_clamped"]
    assert "scenario.t_ss = 60 s is not before the run's end at 10 s" in out.err
    cfg = paper_config()
    ref = compute_metrics(run_closed_loop(cfg, "smc", duration=10.0), "smc", 5.0,
                          cfg["guidance.U_d"])
    for key in METRIC_ARRAYS:
        assert m[key] == pytest.approx(ref[key], rel=1e-12, abs=1e-15), key


def test_campaign_shorter_than_t_ss_reports_the_clamped_window(tmp_path, capsys):
    import json
    from pathlib import Path

    from auv_campaign.cli import main as campaign_main

    example = Path(__file__).resolve().parents[1] / "examples" / "robustness.yaml"
    out = tmp_path / "c"
    assert campaign_main([str(example), "--trials", "2", "--law", "smc", "--duration", "10",
                          "--no-plots", "--no-progress", "--out", str(out)]) == 0
    assert "t >= 5 s" in capsys.readouterr().err
    doc = json.loads((out / "campaign.json").read_text())
    assert {r["t_ss"] for r in doc["trials"]} == {5.0}
    assert "clamped to the run's second half" in doc["campaign"]["notes"][0]
    assert "**Note:** scenario.t_ss = 60 s is not before" in (out / "campaign.md").read_text()
