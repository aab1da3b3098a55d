"""Shared pieces of the benchmarks: statistics, figures with targets, machine facts, and a
process manager for DDS runs that always stops what it started.

Every DDS run gets its own ROS_DOMAIN_ID (70..89, locked with the same per-domain ``flock``
files the DDS tests use, so concurrent test sessions stay off it) and its own ROS_LOG_DIR
in a temporary folder. Processes start in their own session; :meth:`DdsSession.close`
sends SIGINT, SIGKILL after a grace period, and runs ``fastdds shm clean`` if anything had
to be killed (SPEC §7). Child processes are reaped with ``os.wait4`` so their peak RSS
(``ru_maxrss``) is known even after they exit.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import platform
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Iterable, Mapping, Sequence

ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"
PYTHON = VENV_BIN / "python"
CONFIG = ROOT / "src" / "auv_bringup" / "config" / "paper_scenario.yaml"
DOMAIN_RANGE = (70, 89)  # inclusive, see module doc
DOMAIN_LOCK_DIR = Path(tempfile.gettempdir()) / "auv_dds_test_domains"  # shared with tests
KILL_GRACE = 5.0  # s between SIGINT and SIGKILL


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


# ------------------------------------------------------------------ ROS domains

_domain_fds: dict[int, int] = {}


def allocate_domain() -> int:
    """A free ROS_DOMAIN_ID in DOMAIN_RANGE, locked until :func:`release_domain`."""
    DOMAIN_LOCK_DIR.mkdir(exist_ok=True)
    lo, hi = DOMAIN_RANGE
    span = hi - lo + 1
    base = os.getpid() % span
    for i in range(span):
        domain = lo + (base + i) % span
        if domain in _domain_fds:
            continue
        fd = os.open(DOMAIN_LOCK_DIR / f"{domain}.lock", os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        _domain_fds[domain] = fd
        return domain
    raise RuntimeError(f"no free ROS domain in {lo}..{hi}")


def release_domain(domain: int) -> None:
    fd = _domain_fds.pop(domain, None)
    if fd is not None:
        os.close(fd)


# ------------------------------------------------------------------ processes


def _status_kb(pid: int, key: str) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1])
    except (OSError, ValueError):
        return None
    return None


@dataclass
class Proc:
    name: str
    argv: list[str]
    popen: subprocess.Popen
    out_path: Path
    err_path: Path
    t_start: float
    t_end: float | None = None
    rc: int | None = None
    maxrss_kb: int | None = None  # ru_maxrss of the reaped process
    cpu_s: float | None = None  # user + system CPU of the reaped process
    rss_samples: list[tuple[float, int]] = field(default_factory=list)  # (s since start, kB)
    killed: bool = False

    @property
    def pid(self) -> int:
        return self.popen.pid

    def poll(self) -> int | None:
        """Reap without blocking (wait4 keeps the child's rusage); rc or None."""
        if self.rc is not None:
            return self.rc
        try:
            pid, status, ru = os.wait4(self.pid, os.WNOHANG)
        except ChildProcessError:
            self.rc = self.popen.returncode if self.popen.returncode is not None else -1
            self.t_end = time.monotonic()
            return self.rc
        if pid == 0:
            return None
        self.t_end = time.monotonic()
        self.rc = os.waitstatus_to_exitcode(status)
        self.popen.returncode = self.rc
        self.maxrss_kb = ru.ru_maxrss
        self.cpu_s = ru.ru_utime + ru.ru_stime
        return self.rc

    @property
    def running(self) -> bool:
        return self.poll() is None

    @property
    def wall(self) -> float:
        return (self.t_end if self.t_end is not None else time.monotonic()) - self.t_start

    def sample_rss(self) -> None:
        if self.rc is None:
            kb = _status_kb(self.pid, "VmRSS")
            if kb is not None:
                self.rss_samples.append((time.monotonic() - self.t_start, kb))

    @property
    def peak_rss_mb(self) -> float:
        if self.maxrss_kb is not None:
            return self.maxrss_kb / 1024.0
        kb = max((k for _, k in self.rss_samples), default=None)
        return math.nan if kb is None else kb / 1024.0

    def stderr(self) -> str:
        try:
            return self.err_path.read_text(errors="replace")
        except OSError:
            return ""

    def stdout(self) -> str:
        try:
            return self.out_path.read_text(errors="replace")
        except OSError:
            return ""

    def tail(self, n: int = 15) -> str:
        lines = (self.stderr() + self.stdout()).splitlines()[-n:]
        return f"--- {self.name} (rc={self.rc}):\n    " + "\n    ".join(lines)


class DdsSession:
    """Processes on one private ROS domain; use as a context manager (always stops all)."""

    def __init__(self, workdir: Path, name: str) -> None:
        self.workdir = Path(workdir) / name
        self.workdir.mkdir(parents=True, exist_ok=True)
        self.domain = allocate_domain()
        log_dir = self.workdir / "ros_log"
        log_dir.mkdir(exist_ok=True)
        self.env = dict(os.environ)
        self.env.update({"ROS_DOMAIN_ID": str(self.domain), "ROS_LOG_DIR": str(log_dir),
                         "PYTHONUNBUFFERED": "1", "RCUTILS_COLORIZED_OUTPUT": "0"})
        self.procs: list[Proc] = []

    def __enter__(self) -> DdsSession:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self, name: str, argv: Sequence[str | os.PathLike],
              env: Mapping[str, str] | None = None) -> Proc:
        stem = f"{len(self.procs):02d}_{name}"
        out_path, err_path = self.workdir / f"{stem}.out", self.workdir / f"{stem}.err"
        full_env = dict(self.env)
        full_env.update(env or {})
        argv = [str(a) for a in argv]
        with open(out_path, "wb") as out, open(err_path, "wb") as err:
            popen = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                                     env=full_env, start_new_session=True)
        proc = Proc(name, argv, popen, out_path, err_path, time.monotonic())
        self.procs.append(proc)
        return proc

    def node(self, exe: str, params: Mapping[str, object] | None = None,
             pre_args: Sequence[str] = (), name: str | None = None) -> Proc:
        """A suite console script with the paper config and ``-p name:=value`` overrides."""
        argv: list[str] = [str(VENV_BIN / exe), *pre_args, "--ros-args", "--params-file",
                           str(CONFIG)]
        for k, v in (params or {}).items():
            argv += ["-p", f"{k}:={_param_text(v)}"]
        return self.start(name or exe, argv)

    def wait(self, procs: Proc | Iterable[Proc], timeout: float,
             sample_every: float = 1.0) -> bool:
        """Until every proc exited (True) or timeout (False); samples RSS meanwhile."""
        procs = [procs] if isinstance(procs, Proc) else list(procs)
        deadline = time.monotonic() + timeout
        next_sample = 0.0
        while True:
            if all(p.poll() is not None for p in procs):
                return True
            now = time.monotonic()
            if now >= next_sample:
                for p in self.procs:
                    p.sample_rss()
                next_sample = now + sample_every
            if now >= deadline:
                return False
            time.sleep(0.02)

    def stop(self, procs: Iterable[Proc] | None = None, grace: float = KILL_GRACE) -> None:
        """SIGINT each live proc, SIGKILL after ``grace`` s, shm clean after any kill."""
        procs = list(self.procs if procs is None else procs)
        for p in procs:
            if p.poll() is None:
                _signal(p, signal.SIGINT)
        self.wait(procs, grace, sample_every=math.inf)
        killed = False
        for p in procs:
            if p.poll() is None:
                _signal(p, signal.SIGKILL)
                p.killed = killed = True
        if killed:
            self.wait(procs, 5.0, sample_every=math.inf)
            shm_clean(self.env)

    def close(self) -> None:
        try:
            self.stop()
        finally:
            release_domain(self.domain)

    def logs(self) -> str:
        return f"[ROS_DOMAIN_ID={self.domain}, {self.workdir}]\n" + "\n".join(
            p.tail() for p in self.procs)


def _signal(p: Proc, sig: int) -> None:
    try:
        os.killpg(p.pid, sig)  # session leader: pgid == pid
    except ProcessLookupError:
        pass


def _param_text(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def shm_clean(env: Mapping[str, str] | None = None) -> None:
    """``fastdds shm clean``: remove segments a SIGKILL left in /dev/shm (errors ignored)."""
    exe = VENV_BIN / "fastdds"
    if not exe.exists():
        return
    try:
        subprocess.run([str(exe), "shm", "clean"], env=dict(env or os.environ),
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=30,
                       check=False)
    except (OSError, subprocess.SubprocessError):
        pass


# ------------------------------------------------------------------ ROS log lines

_LOG_LINE = re.compile(r"\[(?P<sev>[A-Z]+)\] \[(?P<t>\d+\.\d+)\] \[(?P<node>[^\]]+)\]: (?P<msg>.*)")


def log_times(text: str, node: str) -> list[tuple[float, str]]:
    """(wall time [s], message) of each console log line of ``node`` in a process's stderr."""
    out = []
    for line in text.splitlines():
        m = _LOG_LINE.search(line)
        if m and m.group("node") == node:
            out.append((float(m.group("t")), m.group("msg")))
    return out


def first_time(lines: list[tuple[float, str]], *needles: str) -> float | None:
    for t, msg in lines:
        if any(n in msg for n in needles):
            return t
    return None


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
