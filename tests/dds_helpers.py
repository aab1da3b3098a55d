"""Helpers for the DDS integration tests: isolated domains, a process manager, bag readers.

Every process is started in its own session (``start_new_session=True``) so a signal reaches
the whole group, with stdout / stderr in files under the test's tmp folder, and a tag in its
environment so leftovers can be found even after they were re-parented.
:meth:`DdsRunner.close` ALWAYS stops what the runner started: SIGINT to each group, SIGKILL
after 5 s, then ``fastdds shm clean`` when anything had to be killed (SPEC §7).
"""

from __future__ import annotations

import fcntl
import math
import os
import re
import signal
import subprocess
import tempfile
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import psutil

ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"
PYTHON = VENV_BIN / "python"
CONFIG = ROOT / "src" / "auv_bringup" / "config" / "paper_scenario.yaml"
RUN_NODES = ROOT / "scripts" / "run_nodes.sh"
TAG_VAR = "AUV_DDS_TEST_TAG"
KILL_GRACE = 5.0  # s between SIGINT and SIGKILL in teardown

STATE_TOPIC = "/auv/state"
WRENCH_TOPIC = "/cmd/wrench"
CLOCK_TOPIC = "/clock"
GAINS_TOPIC = "/controller/gains"
GUIDANCE_TOPICS = ("/guidance/los", "/guidance/reference", "/guidance/feedforward",
                   "/guidance/frenet_error", "/guidance/virtual_target")
STATE_COLUMNS = ("x", "z", "theta", "u", "w", "q")

# ------------------------------------------------------------------ ROS domains

_DOMAIN_LO, _DOMAIN_HI = 10, 100  # inclusive; <= 101 is safe here (SPEC §7)
_DOMAIN_SKIP = {42}  # run_nodes.sh's default: somebody's manual run may be on it
_used_domains: set[int] = set()
_domain_locks: list[int] = []  # fds held for the whole session: no other session takes them


def allocate_domain() -> int:
    """A ROS_DOMAIN_ID in 10..100 unique within this session and locked against other ones.

    The sequence starts at an offset seeded by the pid; a per-domain ``flock`` in the temp
    folder keeps concurrent pytest sessions (other engineers' runs) off each other's domains.
    """
    lock_dir = Path(tempfile.gettempdir()) / "auv_dds_test_domains"
    lock_dir.mkdir(exist_ok=True)
    span = _DOMAIN_HI - _DOMAIN_LO + 1
    base = os.getpid() % span
    for i in range(span):
        domain = _DOMAIN_LO + (base + len(_used_domains) + i) % span
        if domain in _used_domains or domain in _DOMAIN_SKIP:
            continue
        fd = os.open(lock_dir / f"{domain}.lock", os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        _used_domains.add(domain)
        _domain_locks.append(fd)
        return domain
    raise RuntimeError("no free ROS domain left in 10..100 for this session")


# ------------------------------------------------------------------ processes


@dataclass
class Proc:
    name: str
    argv: list[str]
    popen: subprocess.Popen
    out_path: Path
    err_path: Path
    t_start: float
    t_start_wall: float = 0.0  # time.time() at start, to compare with ROS log stamps
    t_end: float | None = None
    signalled_at: float | None = None
    killed: bool = False
    children: list[psutil.Process] = field(default_factory=list)

    @property
    def pid(self) -> int:
        return self.popen.pid

    def poll(self) -> int | None:
        rc = self.popen.poll()
        if rc is not None and self.t_end is None:
            self.t_end = time.monotonic()
        return rc

    @property
    def rc(self) -> int | None:
        return self.poll()

    @property
    def running(self) -> bool:
        return self.poll() is None

    @property
    def wall(self) -> float:
        """Seconds from start to exit (or to now while running)."""
        end = self.t_end if self.t_end is not None else time.monotonic()
        return end - self.t_start

    @property
    def exit_after_signal(self) -> float | None:
        if self.signalled_at is None or self.t_end is None:
            return None
        return self.t_end - self.signalled_at

    def stderr(self) -> str:
        try:
            return self.err_path.read_text(errors="replace")
        except OSError:
            return ""

    def log_time(self, text: str) -> float | None:
        """Wall time (s since the epoch) of the first ROS log line containing ``text``."""
        for line in self.stderr().splitlines():
            if text in line:
                m = re.match(r"\[\w+\] \[(\d+\.\d+)\]", line)
                if m:
                    return float(m.group(1))
        return None

    def stdout(self) -> str:
        try:
            return self.out_path.read_text(errors="replace")
        except OSError:
            return ""


def ros_args(params: Mapping[str, object] | None = None, params_file: Path | None = CONFIG
             ) -> list[str]:
    """``--ros-args --params-file FILE -p name:=value ...``."""
    argv = ["--ros-args"]
    if params_file is not None:
        argv += ["--params-file", str(params_file)]
    for name, value in (params or {}).items():
        argv += ["-p", f"{name}:={_param_text(value)}"]
    return argv


def _param_text(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


class DdsRunner:
    """Starts processes on one ROS domain and always stops them again (see module doc)."""

    def __init__(self, workdir: Path, domain: int | None = None) -> None:
        self.workdir = Path(workdir)
        self.workdir.mkdir(parents=True, exist_ok=True)
        self.domain = allocate_domain() if domain is None else domain
        self.tag = uuid.uuid4().hex
        self.log_dir = self.workdir / "ros_log"
        self.log_dir.mkdir(exist_ok=True)
        env = dict(os.environ)  # one venv for pytest and nodes: pass the bootstrap vars through
        env.update({"ROS_DOMAIN_ID": str(self.domain), "ROS_LOG_DIR": str(self.log_dir),
                    TAG_VAR: self.tag, "PYTHONUNBUFFERED": "1",
                    "RCUTILS_COLORIZED_OUTPUT": "0"})
        self.env = env
        self.procs: list[Proc] = []
        self.shm_cleaned = False
        self._n = 0

    # -- starting --------------------------------------------------------------
    def start(self, name: str, argv: Sequence[str | os.PathLike], cwd: Path | None = None,
              env: Mapping[str, str] | None = None) -> Proc:
        self._n += 1
        stem = f"{self._n:02d}_{name}"
        out_path = self.workdir / f"{stem}.out"
        err_path = self.workdir / f"{stem}.err"
        full_env = dict(self.env)
        full_env.update(env or {})
        argv = [str(a) for a in argv]
        with open(out_path, "wb") as out, open(err_path, "wb") as err:
            popen = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                                     cwd=cwd, env=full_env, start_new_session=True)
        proc = Proc(name, argv, popen, out_path, err_path, time.monotonic(), time.time())
        self.procs.append(proc)
        return proc

    def node(self, exe: str, params: Mapping[str, object] | None = None,
             pre_args: Sequence[str] = (), name: str | None = None) -> Proc:
        """One of the suite's console scripts with the paper config and ``-p`` overrides."""
        return self.start(name or exe, [VENV_BIN / exe, *pre_args, *ros_args(params)])

    def probe_clock(self, target: float, timeout: float) -> Proc:
        """A tiny rclpy subscriber that exits 0 once /clock reaches ``target`` s (1 on timeout)."""
        return self.start("probe", [PYTHON, "-c", PROBE_SRC, repr(target), repr(timeout)])

    # -- waiting and signalling ------------------------------------------------
    def wait(self, procs: Proc | Iterable[Proc], timeout: float) -> bool:
        """Poll until every proc has exited (True) or the timeout passes (False)."""
        procs = [procs] if isinstance(procs, Proc) else list(procs)
        deadline = time.monotonic() + timeout
        while True:
            if all(p.poll() is not None for p in procs):
                return True
            if time.monotonic() >= deadline:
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
            time.sleep(0.05)
        return False

    def snapshot_children(self, procs: Iterable[Proc]) -> None:
        for p in procs:
            try:
                p.children = psutil.Process(p.pid).children(recursive=True)
            except psutil.Error:
                p.children = []

    def signal(self, proc: Proc, sig: int = signal.SIGINT, group: bool = True) -> None:
        if proc.signalled_at is None:
            proc.signalled_at = time.monotonic()
        try:
            if group:
                os.killpg(proc.pid, sig)  # session leader: pgid == pid
            else:
                os.kill(proc.pid, sig)
        except ProcessLookupError:
            pass

    def stop(self, procs: Iterable[Proc] | None = None, grace: float = KILL_GRACE) -> None:
        """SIGINT every group still alive, SIGKILL after ``grace`` s, shm clean after a kill."""
        procs = list(self.procs if procs is None else procs)
        for p in procs:
            if p.running or self._group_alive(p):
                self.signal(p, signal.SIGINT)
        self.wait(procs, grace)
        # wait for the rest of each group too (a leader may exit before its children)
        deadline = time.monotonic() + 1.0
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

    def leftovers(self) -> list[psutil.Process]:
        """Live processes carrying this runner's tag (any of its processes' descendants)."""
        found = []
        me = os.getpid()
        for p in psutil.process_iter(["pid"]):
            if p.pid == me:
                continue
            try:
                if p.environ().get(TAG_VAR) == self.tag and p.status() != psutil.STATUS_ZOMBIE:
                    found.append(p)
            except psutil.Error:
                continue
        return found

    def shm_clean(self) -> None:
        """``fastdds shm clean`` (removes segments SIGKILL left in /dev/shm); failures ignored."""
        self.shm_cleaned = True
        try:
            subprocess.run([str(VENV_BIN / "fastdds"), "shm", "clean"], env=self.env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=30,
                           check=False)
        except (OSError, subprocess.SubprocessError):
            pass

    def close(self) -> list[str]:
        """Stop everything; kill tagged leftovers. Returns descriptions of what was left."""
        self.stop()
        left = self.leftovers()
        text = [f"{p.pid} {' '.join(_cmdline(p))}" for p in left]
        if left:
            for p in left:
                try:
                    p.kill()
                except psutil.Error:
                    pass
            psutil.wait_procs(left, timeout=5)
            self.shm_clean()
        return text

    # -- diagnostics -----------------------------------------------------------
    def logs(self, procs: Iterable[Proc] | None = None, tail: int = 40) -> str:
        """The end of every process's stderr (and stdout), for assertion messages."""
        chunks = [f"[ROS_DOMAIN_ID={self.domain}, workdir {self.workdir}]"]
        for p in (self.procs if procs is None else procs):
            state = f"rc={p.rc}" if p.rc is not None else "running"
            chunks.append(f"--- {p.name} (pid {p.pid}, {state}, {p.wall:.2f} s): "
                          f"{' '.join(p.argv[:2])}")
            for label, text in (("stderr", p.stderr()), ("stdout", p.stdout())):
                lines = text.splitlines()[-tail:]
                if lines:
                    chunks.append(f"  [{label}]\n    " + "\n    ".join(lines))
        return "\n".join(chunks)


def _cmdline(p: psutil.Process) -> list[str]:
    try:
        return p.cmdline()
    except psutil.Error:
        return ["?"]


# ------------------------------------------------------------------ suite runs


@dataclass
class LockstepRun:
    bag: Path
    procs: dict[str, Proc]
    sim_wall: float  # s, sim process start to exit
    logs: str = ""


def run_lockstep(runner: DdsRunner, bag: Path, params: Mapping[str, object],
                 timeout: float = 180.0) -> LockstepRun:
    """Recorder + guidance + controller + sim (waiting for 3 subscribers) to the duration.

    Asserts that the sim and recorder exit 0 by themselves; stops guidance and controller.
    """
    params = dict(params)
    rec = runner.node("recorder", params, pre_args=["--out", str(bag)])
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    procs = {"recorder": rec, "guidance": gui, "controller": ctl, "sim": sim}
    try:
        assert runner.wait(sim, timeout), f"sim did not finish in {timeout} s\n{runner.logs()}"
        assert sim.rc == 0, f"sim exited {sim.rc}\n{runner.logs()}"
        assert runner.wait(rec, 10.0), f"recorder did not end after the sim\n{runner.logs()}"
        assert rec.rc == 0, f"recorder exited {rec.rc}\n{runner.logs()}"
        for p in (gui, ctl):
            assert p.running, f"{p.name} ended before SIGINT\n{runner.logs()}"
    finally:
        runner.stop([gui, ctl, rec, sim])
    for p in (gui, ctl):
        assert not p.killed and p.rc == 0, f"{p.name} did not stop on SIGINT\n{runner.logs()}"
    crashed = [p.name for p in procs.values() if "Traceback" in p.stderr()]
    assert not crashed, f"tracebacks in the stderr of {crashed}\n{runner.logs(tail=60)}"
    return LockstepRun(bag, procs, sim.wall, runner.logs())


# ------------------------------------------------------------------ bags


def mcap_file(bag: Path) -> Path:
    files = sorted(Path(bag).glob("*.mcap"))
    assert len(files) == 1, f"{bag}: expected one .mcap file, found {files}"
    return files[0]


def read_mcap(bag: Path) -> dict[str, list[tuple[int, object]]]:
    """topic -> [(log_time_ns, decoded message)] via the mcap package and mcap_ros2."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list[tuple[int, object]]] = {}
    with open(mcap_file(bag), "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


def missing_steps(contents, n: int, topics: Iterable[str], dt_ns: int = 10_000_000
                  ) -> dict[str, str]:
    """topic -> 'k missing: first indices' for each topic lacking one of the n steps."""
    out = {}
    for topic in topics:
        have = {k // dt_ns for k in contents.rows.get(topic, {})}
        miss = sorted(set(range(n)) - have)
        if miss:
            out[topic] = f"{len(miss)} missing, steps {miss[:12]}{' ...' if len(miss) > 12 else ''}"
    return out


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def odom_state(m) -> tuple[float, ...]:
    p, o, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    return (p.x, p.z, 2.0 * math.atan2(o.y, o.w), tw.linear.x, tw.linear.z, tw.angular.y)


PROBE_SRC = r'''
import sys, time
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

target, timeout = float(sys.argv[1]), float(sys.argv[2])
rclpy.init(args=sys.argv)
node = Node("dds_test_probe")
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
node.destroy_node()
rclpy.try_shutdown()
sys.exit(code)
'''
