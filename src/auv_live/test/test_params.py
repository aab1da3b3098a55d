"""auv_live owns the live.* and scene.* parameters: its schema, and the core loader's
hand-off of those namespaces."""

import pytest

from auv_common.config import (
    OWNED_ELSEWHERE,
    SCHEMA,
    ConfigError,
    default_config_path,
    load_params_file,
    node_config,
    validate,
)
from auv_live.params import LIVE_SCHEMA, SCHEMA_WITH_LIVE


def test_the_namespaces_the_core_hands_off_are_this_schemas():
    assert {n.split(".")[0] for n in LIVE_SCHEMA} == {
        ns for ns, owner in OWNED_ELSEWHERE.items() if owner == "auv_live"}
    assert not set(LIVE_SCHEMA) & set(SCHEMA)


def test_the_core_loader_leaves_them_out_and_the_nodes_validate_them(tmp_path):
    cfg = load_params_file(default_config_path())
    assert not any(k.startswith(("live.", "scene.")) for k in cfg)
    live = node_config(default_config_path(), "live_bridge", ("live",), SCHEMA_WITH_LIVE)
    assert live["live.port"] == 8765 and live["live.host"] == "127.0.0.1"
    with pytest.raises(ConfigError, match="'live.port' = 70000"):
        node_config(default_config_path(), "live_bridge", ("live",), SCHEMA_WITH_LIVE,
                    {"live.port": 70000})
    with pytest.raises(ConfigError, match="live.max_rate"):
        validate({"live.max_rate": -1.0}, ["live.max_rate"], SCHEMA_WITH_LIVE)
    bad = tmp_path / "typo.yaml"
    bad.write_text(default_config_path().read_text().replace("    live:", "    livee:", 1))
    with pytest.raises(ConfigError, match="unknown parameter 'livee.backlog'"):
        load_params_file(bad)  # a namespace nobody owns is still a typo
