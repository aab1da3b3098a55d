"""Test tiers: ``./scripts/test.sh --fast`` runs every test that starts no process.

A test that starts one (a node, a script, colcon, a worker pool) carries the marker
``processes``: tests using a fixture of PROCESS_FIXTURES get it here, the others say so
themselves (a module's ``pytestmark`` or the test's decorator).
In the fast tier a test without the marker that starts a process anyway fails, naming itself,
so the tier stays what it claims to be.
"""

from __future__ import annotations

import multiprocessing.process
import os
import subprocess

import pytest

FAST_ENV = "AUV_TEST_FAST"


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "processes: the test starts processes (not in --fast)")


# Fixtures that start processes: a test using one is in the process tier.
PROCESS_FIXTURES = frozenset({"runner", "good_bag", "lockstep_bags"})


# Fixtures built once per test session (tests/conftest.py): their users share one xdist worker.
SESSION_GROUPS = {"built_ws": "built_ws"}


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        used = set(getattr(item, "fixturenames", ()))
        if PROCESS_FIXTURES & used or "built_ws" in used:
            item.add_marker(pytest.mark.processes)
        for fixture, group in SESSION_GROUPS.items():
            if fixture in used:
                item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(autouse=True)
def _no_process_in_the_fast_tier(request: pytest.FixtureRequest, monkeypatch) -> None:
    if os.environ.get(FAST_ENV) != "1" or request.node.get_closest_marker("processes"):
        return
    where = request.node.nodeid

    def refuse(*args: object, **kwargs: object) -> None:
        raise RuntimeError(f"{where} starts a process: mark it pytest.mark.processes")

    monkeypatch.setattr(subprocess.Popen, "__init__", refuse)
    monkeypatch.setattr(multiprocessing.process.BaseProcess, "start", refuse)
