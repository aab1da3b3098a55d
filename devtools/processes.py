"""Start, watch and stop suite processes: the one process runner of the tests, the benchmarks
and the stress scripts.

Lessons kept here so that no caller has to learn them again:

- Every process starts in its own session (``start_new_session=True``): a signal to its group
  reaches ``ros2 run`` wrappers and shells with their children.
- stdout / stderr go to files, never to pipes: a full pipe blocks a node mid-run.
- Children are reaped with ``os.wait4``: the exit time is when the runner saw it (polled every
  10 ms) and the peak RSS / CPU of the child are known afterwards.
- A tag in each child's environment finds leftovers even after they were re-parented.
- :meth:`ProcessRunner.close` ALWAYS stops what the runner started: SIGINT to each group,
  SIGKILL after a grace period, then ``fastdds shm clean`` when anything had to be killed
  (SIGKILL leaves Fast DDS segments in /dev/shm, docs/ros2_wheels.md).
- Each runner holds its own ROS_DOMAIN_ID, locked with a per-domain ``flock`` file so
  concurrent sessions (tests, benchmarks, other engineers) never share one.
- With ``AUV_EXIT_LOG=FILE`` set, :meth:`ProcessRunner.close` appends how each process ended
  (rc, killed, seconds from its signal or last log line to its reap): the flake finder's
  worst exit time.
- Every child runs under the suite's Fast DDS profile (unless the caller's environment names
  another), as the nodes do: a probe or injector on Fast DDS's defaults announces itself every
  3 s, so a sim that lost its first reply (docs/reliability.md #37) and lived under 3 s never
  met it (fresh clone s14-5: the injector waited for the sim's final status for ever).
- Windows come from what was observed: :meth:`Proc.log_time` reads the wall stamps a node
  wrote in its own log lines, :data:`PROBE_SRC` reports the sim time a subscriber saw, and a
  hung process is asked for its stacks (:meth:`ProcessRunner.dump_stacks`) before it is killed.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping, Sequence

from auv_common.fastdds import use_suite_profile

ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"
PYTHON = VENV_BIN / "python"
CONFIG = ROOT / "src" / "auv_bringup" / "config" / "paper_scenario.yaml"
TAG_VAR = "AUV_PROC_TAG"
EXIT_LOG_VAR = "AUV_EXIT_LOG"  # a file: each runner appends one JSON line per process it ran
KILL_GRACE = 5.0  # s between SIGINT and SIGKILL in teardown
DOMAIN_LOCK_DIR = Path(tempfile.gettempdir()) / "auv_dds_test_domains"
DOMAIN_RANGE = (10, 100)  # inclusive; <= 101 is safe here (docs/ros2_wheels.md)
DOMAIN_SKIP = frozenset({42})  # run_nodes.sh's default: somebody's manual run may be on it

# ------------------------------------------------------------------ ROS domains


class DomainPool:
    """ROS_DOMAIN_IDs unique within this process and ``flock``-ed against other processes."""

    def __init__(self, lo: int = DOMAIN_RANGE[0], hi: int = DOMAIN_RANGE[1],
                 lock_dir: Path = DOMAIN_LOCK_DIR) -> None:
        self.lo, self.hi, self.lock_dir = lo, hi, lock_dir
        self.held: dict[int, int] = {}  # domain -> fd of its lock
        self.next = os.getpid() % (hi - lo + 1)

    def acquire(self) -> int:
        self.lock_dir.mkdir(exist_ok=True)
        span = self.hi - self.lo + 1
        for i in range(span):
            domain = self.lo + (self.next + i) % span
            if domain in self.held or domain in DOMAIN_SKIP:
                continue
            fd = os.open(self.lock_dir / f"{domain}.lock", os.O_CREAT | os.O_RDWR, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            self.held[domain] = fd
            self.next = (domain - self.lo + 1) % span  # rotate: a released domain rests
            return domain
        raise RuntimeError(f"no free ROS domain left in {self.lo}..{self.hi}")

    def release(self, domain: int) -> None:
        fd = self.held.pop(domain, None)
        if fd is not None:
            os.close(fd)


# ------------------------------------------------------------------ processes

_LOG_LINE = re.compile(r"\[(?P<sev>[A-Z]+)\] \[(?P<t>\d+\.\d+)\] \[(?P<node>[^\]]+)\]: (?P<msg>.*)")


def log_lines(text: str, node: str | None = None) -> list[tuple[float, str]]:
    """(wall time [s since the epoch], message) of each ROS console log line (of ``node``)."""
    out = []
    for line in text.splitlines():
        m = _LOG_LINE.search(line)
        if m and (node is None or m.group("node") == node):
            out.append((float(m.group("t")), m.group("msg")))
    return out


def first_time(lines: list[tuple[float, str]], *needles: str) -> float | None:
    """Wall time of the first line containing any of ``needles``."""
    for t, msg in lines:
        if any(n in msg for n in needles):
            return t
    return None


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
    """One started process; ``poll`` reaps it with ``wait4`` (exit time, peak RSS, CPU)."""

    name: str
    argv: list[str]
    popen: subprocess.Popen
    out_path: Path
    err_path: Path
    t_start: float  # time.monotonic()
    t_start_wall: float  # time.time(), to compare with ROS log stamps
    t_end: float | None = None
    t_end_wall: float | None = None
    returncode: int | None = None
    maxrss_kb: int | None = None
    cpu_s: float | None = None
    signalled_at: float | None = None  # time.monotonic() of the first signal
    signalled_at_wall: float | None = None
    killed: bool = False
    rss_samples: list[tuple[float, int]] = field(default_factory=list)

    @property
    def pid(self) -> int:
        return self.popen.pid

    def poll(self) -> int | None:
        """Reap without blocking; the exit code (negative: killed by that signal) or None."""
        if self.returncode is not None:
            return self.returncode
        try:
            pid, status, ru = os.wait4(self.pid, os.WNOHANG)
        except ChildProcessError:  # reaped elsewhere (Popen.wait): take its answer
            pid, status, ru = self.pid, None, None
        if pid == 0:
            return None
        self.t_end, self.t_end_wall = time.monotonic(), time.time()
        if status is None:
            self.returncode = self.popen.returncode if self.popen.returncode is not None else -1
        else:
            self.returncode = os.waitstatus_to_exitcode(status)
            self.maxrss_kb, self.cpu_s = ru.ru_maxrss, ru.ru_utime + ru.ru_stime
        self.popen.returncode = self.returncode
        return self.returncode

    @property
    def rc(self) -> int | None:
        return self.poll()

    @property
    def running(self) -> bool:
        return self.poll() is None

    @property
    def wall(self) -> float:
        """Seconds from start to exit (or to now while running)."""
        return (self.t_end if self.t_end is not None else time.monotonic()) - self.t_start

    @property
    def exit_after_signal(self) -> float | None:
        if self.signalled_at is None or self.t_end is None:
            return None
        return self.t_end - self.signalled_at

    def exit_record(self) -> dict:
        """How this process ended: rc, killed, and its exit time: from the first signal when it
        was signalled, else from its last ROS log line (its final status) to the reap."""
        lines = log_lines(self.stderr())
        after_log = (self.t_end_wall - lines[-1][0]) if lines and self.t_end_wall else None
        took = self.exit_after_signal if self.signalled_at is not None else after_log
        return {"name": self.name, "rc": self.returncode, "killed": self.killed,
                "signalled": self.signalled_at is not None, "exit_s": took,
                "last_log": lines[-1][1][:120] if lines else None}

    def exit_after_log(self, text: str) -> float | None:
        """Seconds from the node's own log line containing ``text`` to its exit."""
        t = self.log_time(text)
        return None if t is None or self.t_end_wall is None else self.t_end_wall - t

    def sample_rss(self) -> None:
        if self.returncode is None:
            kb = _status_kb(self.pid, "VmRSS")
            if kb is not None:
                self.rss_samples.append((time.monotonic() - self.t_start, kb))

    @property
    def peak_rss_mb(self) -> float:
        if self.maxrss_kb is not None:
            return self.maxrss_kb / 1024.0
        kb = max((k for _, k in self.rss_samples), default=None)
        return float("nan") if kb is None else kb / 1024.0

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

    def log_time(self, text: str) -> float | None:
        """Wall time (s since the epoch) of the first ROS log line containing ``text``."""
        return first_time(log_lines(self.stderr()), text)

    def tail(self, n: int = 40) -> str:
        state = f"rc={self.returncode}" if self.returncode is not None else "running"
        head = f"--- {self.name} (pid {self.pid}, {state}, {self.wall:.2f} s): " \
               f"{' '.join(self.argv[:2])}"
        chunks = [head]
        for label, text in (("stderr", self.stderr()), ("stdout", self.stdout())):
            lines = text.splitlines()[-n:]
            if lines:
                chunks.append(f"  [{label}]\n    " + "\n    ".join(lines))
        return "\n".join(chunks)


def param_text(value: object) -> str:
    """A parameter value as ``-p name:=value`` wants it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def ros_args(params: Mapping[str, object] | None = None, params_file: Path | None = CONFIG
             ) -> list[str]:
    """``--ros-args --params-file FILE -p name:=value ...``."""
    argv = ["--ros-args"]
    if params_file is not None:
        argv += ["--params-file", str(params_file)]
    for name, value in (params or {}).items():
        argv += ["-p", f"{name}:={param_text(value)}"]
    return argv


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


def _environ_tag(pid: int) -> str | None:
    try:
        raw = Path(f"/proc/{pid}/environ").read_bytes()
    except OSError:
        return None
    key = TAG_VAR.encode() + b"="
    for item in raw.split(b"\0"):
        if item.startswith(key):
            return item[len(key):].decode(errors="replace")
    return None


def _is_zombie(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except (OSError, IndexError):
        return True


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode().strip()
    except OSError:
        return "?"


def _unignore_sigint() -> None:
    """A caller started in the background by a shell (``cmd &``, nohup) has SIGINT ignored, and
    its children inherit that: a bash script cannot even trap a signal ignored at its start,
    so the SIGINT tests of run_nodes.sh / run_study.sh failed only when the suite ran in the
    background. Handled signals are reset to their default on exec, so handle it here."""
    try:
        if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:
        pass  # not the main thread: the caller's own disposition stays


class ProcessRunner:
    """Processes on one private ROS domain; stops everything it started (see module doc).

    Use it as a context manager, or call :meth:`close` in a ``finally``.
    """

    def __init__(self, workdir: Path, domain: int | None = None,
                 pool: DomainPool | None = None) -> None:
        self.workdir = Path(workdir)
        self.workdir.mkdir(parents=True, exist_ok=True)
        _unignore_sigint()
        self.pool = pool if pool is not None else DEFAULT_POOL
        self.owns_domain = domain is None
        self.domain = self.pool.acquire() if domain is None else domain
        self.tag = uuid.uuid4().hex
        self.log_dir = self.workdir / "ros_log"
        self.log_dir.mkdir(exist_ok=True)
        env = dict(os.environ)  # one venv for the caller and the nodes: keep bootstrap vars
        use_suite_profile(env)  # for the scripts a test starts too, not only the nodes
        env.update({"ROS_DOMAIN_ID": str(self.domain), "ROS_LOG_DIR": str(self.log_dir),
                    TAG_VAR: self.tag, "PYTHONUNBUFFERED": "1",
                    "RCUTILS_COLORIZED_OUTPUT": "0"})
        self.env = env
        self.procs: list[Proc] = []
        self.shm_cleaned = False
        self.closed = False

    def __enter__(self) -> ProcessRunner:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- starting --------------------------------------------------------------
    def start(self, name: str, argv: Sequence[str | os.PathLike], cwd: Path | None = None,
              env: Mapping[str, str] | None = None) -> Proc:
        stem = f"{len(self.procs) + 1:02d}_{name}"
        out_path, err_path = self.workdir / f"{stem}.out", self.workdir / f"{stem}.err"
        full_env = dict(self.env)
        full_env.update(env or {})
        argv = [str(a) for a in argv]
        # the children inherit the domain's lock: a child that outlives this runner (its caller
        # was killed) keeps the domain locked, so no later run is handed a domain with live nodes
        lock = self.pool.held.get(self.domain)
        with open(out_path, "wb") as out, open(err_path, "wb") as err:
            popen = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                                     cwd=cwd, env=full_env, start_new_session=True,
                                     pass_fds=() if lock is None else (lock,))
        proc = Proc(name, argv, popen, out_path, err_path, time.monotonic(), time.time())
        self.procs.append(proc)
        return proc

    def node(self, exe: str, params: Mapping[str, object] | None = None,
             pre_args: Sequence[str] = (), name: str | None = None,
             params_file: Path | None = CONFIG, env: Mapping[str, str] | None = None) -> Proc:
        """A suite console script with a params file and ``-p`` overrides."""
        return self.start(name or exe, [VENV_BIN / exe, *pre_args,
                                        *ros_args(params, params_file)], env=env)

    def probe_clock(self, target: float, timeout: float) -> Proc:
        """A tiny rclpy subscriber that exits 0 once /clock reaches ``target`` s (1 on timeout)
        and prints the sim time it saw last."""
        return self.start("probe", [PYTHON, "-c", PROBE_SRC, repr(target), repr(timeout)])

    # -- waiting and signalling ------------------------------------------------
    def wait(self, procs: Proc | Iterable[Proc], timeout: float,
             sample_every: float = float("inf")) -> bool:
        """Poll until every proc has exited (True) or the timeout passes (False)."""
        procs = [procs] if isinstance(procs, Proc) else list(procs)
        deadline = time.monotonic() + timeout
        next_sample = 0.0
        while True:
            exited = [p.poll() is not None for p in procs]  # poll each: the exit time is
            if all(exited):                                 # when the runner saw it
                return True
            now = time.monotonic()
            if now >= next_sample:
                for p in self.procs:
                    p.sample_rss()
                next_sample = now + sample_every
            if now >= deadline:
                return False
            time.sleep(0.01)

    def wait_for_text(self, proc: Proc, text: str, timeout: float) -> bool:
        """Poll the proc's stderr + stdout until ``text`` shows (False on timeout or exit)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in proc.stderr() or text in proc.stdout():
                return True
            if not proc.running:
                return text in proc.stderr() or text in proc.stdout()
            time.sleep(0.02)
        return False

    def signal(self, proc: Proc, sig: int = signal.SIGINT, group: bool = True) -> None:
        if proc.signalled_at is None:
            proc.signalled_at, proc.signalled_at_wall = time.monotonic(), time.time()
        try:
            if group:
                os.killpg(proc.pid, sig)  # session leader: pgid == pid
            else:
                os.kill(proc.pid, sig)
        except ProcessLookupError:
            pass

    def dump_stacks(self, proc: Proc, wait: float = 1.0) -> str:
        """Ask a hung process for its stacks: SIGUSR1 (the suite's nodes register faulthandler
        on it: Python stacks of every thread to stderr), plus ``gdb`` native stacks when gdb
        exists. Returns what was collected."""
        before = len(proc.stderr())
        self.signal(proc, signal.SIGUSR1, group=False)
        time.sleep(wait)
        text = "[python stacks (SIGUSR1)]\n" + proc.stderr()[before:]
        gdb = shutil.which("gdb")
        if gdb and proc.running:
            try:
                r = subprocess.run([gdb, "-p", str(proc.pid), "-batch", "-ex",
                                    "thread apply all bt"], capture_output=True, text=True,
                                   timeout=60)
                text += "\n[native stacks (gdb)]\n" + r.stdout[-20000:]
            except (OSError, subprocess.SubprocessError) as exc:
                text += f"\n[gdb failed: {exc}]"
        return text

    def stop(self, procs: Iterable[Proc] | None = None, grace: float = KILL_GRACE) -> None:
        """SIGINT every group still alive, SIGKILL after ``grace`` s, shm clean after a kill."""
        procs = list(self.procs if procs is None else procs)
        for p in procs:
            if p.running or self._group_alive(p):
                self.signal(p, signal.SIGINT)
        self.wait(procs, grace)
        deadline = time.monotonic() + 1.0  # a leader may exit before its children
        while any(self._group_alive(p) for p in procs) and time.monotonic() < deadline:
            time.sleep(0.02)
        killed = False
        for p in procs:
            if p.running or self._group_alive(p):
                self.signal(p, signal.SIGKILL)
                p.killed = killed = True
        if killed:
            self.wait(procs, 5.0)
            self.shm_clean()

    @staticmethod
    def _group_alive(p: Proc) -> bool:
        try:
            os.killpg(p.pid, 0)
        except (ProcessLookupError, PermissionError):
            return False
        return True

    def leftovers(self) -> list[tuple[int, str]]:
        """(pid, command line) of live processes carrying this runner's tag."""
        me = os.getpid()
        found = []
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit() or int(entry.name) == me:
                continue
            pid = int(entry.name)
            if _environ_tag(pid) == self.tag and not _is_zombie(pid):
                found.append((pid, _cmdline(pid)))
        return found

    def shm_clean(self) -> None:
        self.shm_cleaned = True
        shm_clean(self.env)

    def close(self) -> list[str]:
        """Stop everything, kill tagged leftovers, free the domain; what had to be killed."""
        try:
            self.stop()
            left = self.leftovers()
            for pid, _ in left:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            if left:
                deadline = time.monotonic() + 5.0
                while time.monotonic() < deadline and any(
                        not _is_zombie(pid) and Path(f"/proc/{pid}").exists() for pid, _ in left):
                    time.sleep(0.02)
                self.shm_clean()
            return [f"{pid} {cmd}" for pid, cmd in left]
        finally:
            log = os.environ.get(EXIT_LOG_VAR)
            if log and not self.closed:
                with open(log, "a") as f:
                    for p in self.procs:
                        f.write(json.dumps({**p.exit_record(), "workdir": str(self.workdir)})
                                + "\n")
            if self.owns_domain and not self.closed:
                self.pool.release(self.domain)
            self.closed = True

    # -- diagnostics -----------------------------------------------------------
    def logs(self, procs: Iterable[Proc] | None = None, tail: int = 40) -> str:
        """The end of every process's stderr (and stdout), for assertion messages."""
        chunks = [f"[ROS_DOMAIN_ID={self.domain}, workdir {self.workdir}]"]
        chunks += [p.tail(tail) for p in (self.procs if procs is None else procs)]
        return "\n".join(chunks)


DEFAULT_POOL = DomainPool()

PROBE_SRC = r'''
import sys, time
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from auv_common.ros_runtime import close_node

target, timeout = float(sys.argv[1]), float(sys.argv[2])
rclpy.init(args=sys.argv)
node = rclpy.create_node("dds_test_probe")
last = [-1.0]


def on_clock(m):
    last[0] = m.clock.sec + m.clock.nanosec * 1e-9


node.create_subscription(Clock, "/clock", on_clock,
                         QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
deadline = time.monotonic() + timeout
code = 1
try:
    while rclpy.ok() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
        if last[0] >= target:
            code = 0
            break
except (KeyboardInterrupt, ExternalShutdownException):
    pass
print(f"probe: clock {last[0]:.3f} s", flush=True)
close_node(node)  # docs/reliability.md #32
sys.exit(code)
'''
