"""Shared fixtures: the paper's scenario config (docs/paper_notes.md) loaded through the real
loader, a DdsRunner per test, and one colcon-built workspace for the tests that need one."""

from __future__ import annotations

import os
import shutil
import time
from dataclasses import dataclass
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


@dataclass(frozen=True)
class BuiltWorkspace:
    repo: Path  # a copy of the repository's src/ and ruff.toml
    ws: Path  # repo/ros2_ws, its src linking ../src as the repository's does
    build_wall: float  # s, scripts/build_ws.sh
    stderr: str


@pytest.fixture(scope="session")
def built_ws(tmp_path_factory: pytest.TempPathFactory) -> BuiltWorkspace:
    """scripts/build_ws.sh (colcon build --base-paths src) on a copy of the repository's layout.

    One build serves every test that needs an install tree (test_dds, test_scripts,
    test_packaging); a test that changes the copy undoes it."""
    from dds_helpers import ROOT, DdsRunner

    repo = tmp_path_factory.mktemp("repo")
    shutil.copytree(ROOT / "src", repo / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    shutil.copy(ROOT / "ruff.toml", repo / "ruff.toml")
    ws = repo / "ros2_ws"
    ws.mkdir()
    (ws / "src").symlink_to(os.readlink(ROOT / "ros2_ws" / "src"))
    with DdsRunner(repo / "runner") as r:
        t0 = time.monotonic()
        p = r.start("build_ws", [ROOT / "scripts" / "build_ws.sh", ws])
        assert r.wait(p, 900), f"build_ws.sh did not return\n{r.logs()}"
        wall = time.monotonic() - t0
        assert p.rc == 0, r.logs()
        assert p.stdout().strip() == f"source {ws}/install/setup.bash", p.stdout()
        return BuiltWorkspace(repo, ws, wall, p.stderr())
