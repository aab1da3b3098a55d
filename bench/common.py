"""Shared pieces of the benchmarks: statistics, figures with targets, machine facts.

DDS runs use :class:`DdsSession`, the suite's one process runner
(:mod:`devtools.processes`) on the benchmarks' own domain range: every process in its own
session, reaped with ``wait4`` (peak RSS, CPU), always stopped, ``fastdds shm clean`` after
a kill.
"""

from __future__ import annotations

import json
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Iterable, Mapping, Sequence

from devtools.processes import (  # noqa: F401  (re-exported for the bench modules)
    CONFIG,
    PYTHON,
    ROOT,
    VENV_BIN,
    DomainPool,
    Proc,
    ProcessRunner,
    first_time,
    log_lines,
    shm_clean,
)

# ------------------------------------------------------------------ statistics


def median(xs: Iterable[float]) -> float:
    xs = list(xs)
    return statistics.median(xs) if xs else math.nan


def percentile(xs: Sequence[float], p: float) -> float:
    """Nearest-rank percentile (p in 0..100) of a sample."""
    if not xs:
        return math.nan
    s = sorted(xs)
    return s[min(len(s) - 1, max(0, math.ceil(p / 100.0 * len(s)) - 1))]


def spread(xs: Sequence[float]) -> str:
    """'min..max (n)' of repeated measurements, for the noise column."""
    if not xs:
        return "-"
    return f"{fmt(min(xs))}..{fmt(max(xs))} (n={len(xs)})"


def fmt(v: float | int | None, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    if isinstance(v, int):
        return str(v)
    a = abs(v)
    if a >= 1e5:
        return f"{v:,.0f}".replace(",", " ")
    if a >= 100:
        return f"{v:.0f}"
    return f"{v:#.{digits}g}".rstrip(".")  # '#': 1.996 -> '2.00', not '2'


# ------------------------------------------------------------------ figures


@dataclass
class Figure:
    section: str
    label: str
    value: float | None
    unit: str
    target: str = ""  # human text, e.g. "<= 12 us"
    passed: bool | None = None  # None: no target (reported only)
    noise: str = ""  # spread of the repeats
    note: str = ""

    @property
    def verdict(self) -> str:
        return "" if self.passed is None else ("PASS" if self.passed else "MISS")

    def line(self) -> str:
        value = f"{fmt(self.value)} {self.unit}".strip()
        target = f"target {self.target}" if self.target else "(no target)"
        extra = f"  [{self.noise}]" if self.noise else ""
        note = f"  - {self.note}" if self.note else ""
        return f"{self.label}: {value}   {target} {self.verdict}{extra}{note}".rstrip()


class Results:
    """Figures in order, plus raw data for the JSON dump."""

    def __init__(self) -> None:
        self.figures: list[Figure] = []
        self.raw: dict[str, object] = {}
        self.notes: dict[str, list[str]] = {}

    def add(self, section: str, label: str, value: float | None, unit: str = "", *,
            target: str = "", ok: bool | None = None, noise: str = "", note: str = "",
            echo: bool = True) -> Figure:
        if value is not None and isinstance(value, float) and math.isnan(value):
            ok = None if ok is None else False
        f = Figure(section, label, value, unit, target, ok, noise, note)
        self.figures.append(f)
        if echo:
            log(f"  {f.line()}")
        return f

    def note(self, section: str, text: str) -> None:
        self.notes.setdefault(section, []).append(text)

    def dump(self, path: Path) -> None:
        data = {"figures": [f.__dict__ for f in self.figures], "notes": self.notes,
                "raw": self.raw}
        path.write_text(json.dumps(data, indent=1, default=str) + "\n")


def log(text: str) -> None:
    print(text, flush=True)


# ------------------------------------------------------------------ machine


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_info() -> dict[str, str]:
    mem = ""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                mem = f"{int(line.split()[1]) / 1024 / 1024:.1f} GiB"
    except OSError:
        pass
    return {
        "nproc": str(os.cpu_count()),
        "cpu": cpu_model(),
        "memory": mem,
        "kernel": platform.release(),
        "python": platform.python_version(),
        "rclpy": _version("ros-jazzy-rclpy"),
        "fastdds": _version("ros-fastrtps"),
        "rmw": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp (default)"),
        "numpy": _version("numpy"),
    }


def load_average() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def git_revision() -> str:
    try:
        rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--",
                                "src", "bench", "scripts"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return f"{rev}{' + uncommitted changes' if dirty else ''}" if rev else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


# ------------------------------------------------------------------ processes

BENCH_DOMAINS = DomainPool(70, 89)  # a sub-range of the tests' pool, locked the same way


class DdsSession(ProcessRunner):
    """Processes on one private ROS domain (70..89); a context manager that stops them all.

    The runner itself is :class:`devtools.processes.ProcessRunner`, shared with the tests.
    """

    def __init__(self, workdir: Path, name: str) -> None:
        super().__init__(Path(workdir) / name, pool=BENCH_DOMAINS)

    def wait(self, procs: Proc | Iterable[Proc], timeout: float,
             sample_every: float = 1.0) -> bool:
        """Until every proc exited (True) or timeout (False); samples RSS meanwhile."""
        return super().wait(procs, timeout, sample_every)


# ------------------------------------------------------------------ misc


def write_section(path: Path, heading: str, section: str) -> None:
    """Replace the ``heading`` section (up to the next ``## ``) of a markdown file, or append."""
    old = path.read_text() if path.exists() else "# Benchmarks\n"
    pattern = re.compile(rf"^{re.escape(heading)}\n.*?(?=^## |\Z)", re.S | re.M)
    if pattern.search(old):
        new = pattern.sub(lambda _: section.rstrip("\n") + "\n\n", old, count=1)
    else:
        new = old.rstrip("\n") + "\n\n" + section
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(new.rstrip("\n") + "\n")


def temp_workdir(keep: Path | None = None) -> Path:
    if keep is not None:
        keep.mkdir(parents=True, exist_ok=True)
        return keep
    return Path(tempfile.mkdtemp(prefix="auv_bench_"))


def remove_tree(path: Path) -> None:
    shutil.rmtree(path, ignore_errors=True)


def python_argv(script: Path, *args: object) -> list[str]:
    return [str(PYTHON), str(script), *[str(a) for a in args]]


def run_python(code: str, *args: object, timeout: float = 600.0,
               env: Mapping[str, str] | None = None) -> tuple[dict, int]:
    """Run ``code`` in a fresh venv python; returns (JSON it printed last, its peak RSS kB)."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    popen = subprocess.Popen([str(PYTHON), "-c", code, *[str(a) for a in args]],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=full_env,
                             cwd=str(ROOT), text=True)
    try:
        out, err = popen.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        popen.kill()
        popen.communicate()
        raise
    # communicate() reaped it; rusage of the child via RUSAGE_CHILDREN is cumulative, so
    # the child reports its own peak with resource.getrusage(RUSAGE_SELF) in its JSON.
    if popen.returncode != 0:
        raise RuntimeError(f"child python failed (rc={popen.returncode}):\n{err[-2000:]}")
    line = [ln for ln in out.splitlines() if ln.startswith("{")][-1]
    data = json.loads(line)
    return data, int(data.get("maxrss_kb", 0))


def elapsed(t0: float) -> str:
    return f"{time.monotonic() - t0:.1f} s"


if __name__ == "__main__":  # pragma: no cover - quick manual check
    json.dump(machine_info(), sys.stdout, indent=1)
