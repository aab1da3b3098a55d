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
