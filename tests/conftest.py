"""Shared fixtures: the paper's scenario config (docs/paper_notes.md) loaded through the real
loader, and a DdsRunner per test."""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_common.config import default_config_path, load_params_file


@pytest.fixture(scope="session")
def config_path() -> Path:
    return default_config_path()


@pytest.fixture(scope="session")
def _paper_cfg_master(config_path: Path) -> dict:
    return load_params_file(config_path)


@pytest.fixture()
def paper_cfg(_paper_cfg_master: dict) -> dict:
    """A fresh copy of the validated paper config (tests may modify it)."""
    return dict(_paper_cfg_master)


@pytest.fixture()
def runner(tmp_path: Path):
    """A DdsRunner on its own ROS_DOMAIN_ID; everything it started is stopped afterwards."""
    from dds_helpers import DdsRunner

    r = DdsRunner(tmp_path / "dds")
    try:
        yield r
    finally:
        left = r.close()
    assert not left, f"teardown had to kill leftovers: {left}"
