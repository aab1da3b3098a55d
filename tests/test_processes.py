"""The shared process runner (devtools.processes): domain locks outlive a killed caller."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from devtools.processes import DomainPool, ProcessRunner

pytestmark = pytest.mark.processes  # every test here starts nodes or scripts


def test_a_child_outliving_its_runner_keeps_the_domain_locked(tmp_path: Path) -> None:
    lock_dir = tmp_path / "locks"
    pool = DomainPool(10, 11, lock_dir)
    runner = ProcessRunner(tmp_path / "run", pool=pool)
    orphan = runner.start("sleeper", ["sleep", "60"])
    pool2 = DomainPool(10, 11, lock_dir)
    try:
        os.close(pool.held.pop(runner.domain))  # the caller dies: its own lock fd is gone
        other = pool2.acquire()
        assert other != runner.domain, "a domain with a live process was handed out again"
    finally:
        orphan.popen.kill()
        orphan.popen.wait()
    pool2.release(other)
    pool3 = DomainPool(10, 11, lock_dir)
    assert {pool3.acquire(), pool3.acquire()} == {10, 11}  # both free once it is gone
