"""Integration tests over real DDS: the node processes, the recorder, run_nodes.sh, colcon.

Each test runs on its own ROS_DOMAIN_ID with ROS_LOG_DIR under its tmp folder; every
process started here is stopped again (SIGINT, SIGKILL after 5 s, ``fastdds shm clean``
after a kill) by :class:`dds_helpers.DdsRunner`. Lockstep runs shared by several tests are
made once per session (``lockstep_bags``).
"""

from __future__ import annotations

import os
import re
import signal
import time

import numpy as np
import pytest

from auv_common.config import default_config_path, load_params_file
from auv_evaluation.bag import read_bag, stamp_gaps, trajectory
from auv_evaluation.closed_loop import run_closed_loop
from auv_evaluation.metrics import compute_metrics
from dds_helpers import (
    CLOCK_TOPIC,
    GAINS_TOPIC,
    GUIDANCE_TOPICS,
    PYTHON,
    RUN_NODES,
    STATE_COLUMNS,
    STATE_TOPIC,
    WRENCH_TOPIC,
    DdsRunner,
    logged_resends,
    missing_steps,
    odom_state,
    read_mcap,
    recorder_args,
    run_lockstep,
    stamp_ns,
)

pytestmark = pytest.mark.processes  # every test here starts nodes or scripts

DT = 0.01  # sim.dt of the paper config (checked below)
COUNTED_TOPICS = (STATE_TOPIC, WRENCH_TOPIC, *GUIDANCE_TOPICS, CLOCK_TOPIC, GAINS_TOPIC)


def figure(text: str) -> None:
    """Measured figures, visible with ``pytest -s``."""
    print(f"\nDDS-FIGURE: {text}")


def paper_cfg(**overrides) -> dict:
    return load_params_file(default_config_path(), overrides)


def expected_messages(duration: float) -> int:
    return int(round(duration / DT)) + 1


def assert_no_leftovers(runner: DdsRunner, procs=None) -> None:
    left = runner.leftovers()
    alive = runner.children_alive(procs)
    assert not left and not alive, (
        f"processes left behind: {left} children alive: {alive}\n{runner.logs()}")


def assert_no_tracebacks(runner: DdsRunner) -> None:
    bad = [p.name for p in runner.procs if "Traceback" in p.stderr()]
    assert not bad, f"tracebacks in the stderr of {bad}\n{runner.logs(tail=60)}"


# ------------------------------------------------------------------ fixtures


class LockstepBags:
    """Lockstep DDS runs with the recorder, made once per (law, duration, label)."""

    def __init__(self, factory) -> None:
        self.factory = factory
        self.runs: dict[tuple, object] = {}

    def get(self, law: str, duration: float, label: str = "", env: dict | None = None):
        key = (law, duration, label)
        if key not in self.runs:
            wd = self.factory.mktemp(f"lockstep_{law}_{duration:g}{label}")
            runner = DdsRunner(wd)
            runner.env.update(env or {})
            try:
                params = {"controller.law": law, "scenario.duration": float(duration)}
                run = run_lockstep(runner, wd / "bag", params)
                left = runner.close()
                assert not left, f"processes left behind: {left}\n{runner.logs()}"
                self.runs[key] = run
                figure(f"lockstep {law} {duration:g} s ({label or 'main'}): sim process "
                       f"{run.sim_wall:.2f} s wall, domain {runner.domain}")
            except BaseException as exc:  # remember: a second test must not redo a bad run
                self.runs[key] = exc
                raise
            finally:
                runner.close()
        run = self.runs[key]
        if isinstance(run, BaseException):
            pytest.fail(f"lockstep run {key} failed earlier: {run}")
        return run


@pytest.fixture(scope="session")
def lockstep_bags(tmp_path_factory):
    return LockstepBags(tmp_path_factory)


def test_paper_config_dt():
    assert paper_cfg()["sim.dt"] == DT


# ------------------------------------------------------------------ lockstep vs in-process


def _metrics_agree(a: float, b: float, rel: float = 0.05, floor: float = 1e-6) -> bool:
    return abs(a - b) <= max(rel * max(abs(a), abs(b)), floor)


@pytest.mark.parametrize("law", ["fsmc", "smc"])
def test_lockstep_matches_in_process(lockstep_bags, law):
    duration = 20.0
    run = lockstep_bags.get(law, duration)
    contents = read_bag(run.bag)
    traj = trajectory(contents)
    cfg = paper_cfg(**{"controller.law": law, "scenario.duration": duration})
    ref = run_closed_loop(cfg, law, duration)
    n = expected_messages(duration)
    assert len(ref["t"]) == n
    assert len(traj["t"]) == n, (f"bag has {len(traj['t'])} complete steps of {n}: "
                                 f"{missing_steps(contents, n, COUNTED_TOPICS)}\n{run.logs}")
    np.testing.assert_allclose(traj["t"], ref["t"], rtol=0, atol=1e-9)
    dpos = max(float(np.max(np.abs(traj["x"] - ref["x"]))),
               float(np.max(np.abs(traj["z"] - ref["z"]))))
    dstate = {c: float(np.max(np.abs(traj[c] - ref[c]))) for c in STATE_COLUMNS}
    figure(f"{law} {duration:g} s: max |DDS - in-process| position {dpos:.3g} m; "
           f"state {dstate}")
    assert dpos < 1e-3, f"position differs by {dpos} m (state diffs {dstate})"

    t_ss, U_d = 10.0, cfg["guidance.U_d"]
    m_dds = compute_metrics(traj, law, t_ss, U_d)
    m_ref = compute_metrics(ref, law, t_ss, U_d)
    bad, deltas = [], {}
    for key, value in m_ref.items():
        if isinstance(value, str):
            assert m_dds[key] == value
            continue
        a, b = float(m_dds[key]), float(value)
        deltas[key] = abs(a - b) / max(abs(b), 1e-12)
        if not _metrics_agree(a, b):
            bad.append(f"{key}: DDS {a:.6g} vs in-process {b:.6g}")
    figure(f"{law} metric relative deltas: "
           + ", ".join(f"{k}={v:.2g}" for k, v in deltas.items()))
    assert not bad, "metrics differ by more than 5 %: " + "; ".join(bad)


# ------------------------------------------------------------------ determinism


def _state_arrays(run, n: int) -> dict[str, np.ndarray]:
    contents = read_bag(run.bag)
    traj = trajectory(contents)
    assert len(traj["t"]) >= n, (f"{run.bag}: {len(traj['t'])} complete steps, expected {n}: "
                                 f"{missing_steps(contents, n, COUNTED_TOPICS)}\n{run.logs}")
    return {c: traj[c] for c in ("t", *STATE_COLUMNS)}


def test_lockstep_is_deterministic(lockstep_bags):
    n = expected_messages(10.0)
    a = _state_arrays(lockstep_bags.get("fsmc", 10.0, "a"), n)
    b = _state_arrays(lockstep_bags.get("fsmc", 10.0, "b"), n)
    for c, col in a.items():
        assert len(col) == n and len(b[c]) == n
        assert np.array_equal(col, b[c]), (
            f"{c} differs between two runs of one config: first at index "
            f"{int(np.argmax(col != b[c]))}, max diff {np.max(np.abs(col - b[c]))}")
    # the duration changes nothing before it ends: the 20 s run starts bit for bit alike
    long = _state_arrays(lockstep_bags.get("fsmc", 20.0), expected_messages(20.0))
    for c, col in a.items():
        assert np.array_equal(col, long[c][:n]), f"{c}: 10 s and 20 s runs differ"


def test_lockstep_states_do_not_depend_on_the_executor(lockstep_bags):
    n = expected_messages(10.0)
    events = _state_arrays(lockstep_bags.get("fsmc", 10.0, "a"), n)
    single = _state_arrays(lockstep_bags.get("fsmc", 10.0, "single",
                                             env={"AUV_EXECUTOR": "single"}), n)
    for c, col in events.items():
        assert np.array_equal(col, single[c]), f"{c}: EventsExecutor and single runs differ"


# ------------------------------------------------------------------ message counts, mcap


def test_bag_message_counts_and_mcap_readback(lockstep_bags):
    duration = 20.0
    run = lockstep_bags.get("fsmc", duration)
    n = expected_messages(duration)
    contents = read_bag(run.bag)
    _check_counts(contents, n, run.logs)
    assert contents.status == ["running", "done"], contents.status
    assert contents.events == [], contents.events
    for topic in (STATE_TOPIC, WRENCH_TOPIC, *GUIDANCE_TOPICS):
        stamps = np.array(sorted(contents.rows[topic])) * 1e-9
        assert len(stamps) == n, f"{topic}: {len(stamps)} distinct stamps, expected {n}"
        assert stamp_gaps(stamps, DT) == [], topic
        assert stamps[0] == 0.0 and abs(stamps[-1] - duration) < 1e-9, topic

    decoded = read_mcap(run.bag)
    mcap_counts = {t: len(v) for t, v in decoded.items()}
    for topic in COUNTED_TOPICS:
        assert mcap_counts.get(topic) == contents.counts[topic], (topic, mcap_counts)
    assert [m.data for _, m in decoded["/sim/status"]] == contents.status

    states = decoded[STATE_TOPIC]
    assert states[0][1].header.frame_id == "world_ned"
    assert states[0][1].child_frame_id == "base_link_frd"
    for i in (0, 1, n // 2, n - 1):
        m = states[i][1]
        assert odom_state(m) == contents.rows[STATE_TOPIC][stamp_ns(m)], i
    wrenches = {stamp_ns(m): m for _, m in decoded[WRENCH_TOPIC]}
    for k in (0, 1, n // 2, n - 1):
        t_ns = k * 10_000_000
        w = wrenches[t_ns]
        assert w.header.frame_id == "base_link_frd"
        assert (w.wrench.force.x, w.wrench.torque.y) == contents.rows[WRENCH_TOPIC][t_ns]
        assert w.wrench.force.y == w.wrench.force.z == 0.0
    errors = {stamp_ns(m): m for _, m in decoded["/guidance/frenet_error"]}
    for k in (0, n // 2, n - 1):
        t_ns = k * 10_000_000
        p = errors[t_ns].point
        assert (p.x, p.y, p.z) == contents.rows["/guidance/frenet_error"][t_ns]


# ------------------------------------------------------------------ realtime


def test_realtime_sim_catches_up_the_steps_a_stall_of_its_process_cost(runner):
    """A stopped sim process owes the steps of its stall when it resumes (rcl's timer skips
    the periods it missed): it takes them on its next ticks, so sim time keeps up with the
    wall clock (docs/reliability.md #26). The stall is ours (SIGSTOP), its length measured.
    No closed loop: the sim holds a zero wrench (the vehicle drifts, pitching to 0.54 rad in
    the 4 s), since a realtime loop's stability depends on this machine's speed (#30)."""
    duration, dt = 4.0, 0.01
    params = {"sim.mode": "realtime", "sim.real_time_factor": 1.0,
              "scenario.duration": duration}
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 0})
    probe = runner.probe_clock(1.0, 60.0)
    assert runner.wait(probe, 60.0) and probe.rc == 0, runner.logs()
    t0 = time.monotonic()
    os.kill(sim.pid, signal.SIGSTOP)
    time.sleep(0.4)  # the stall we inject, not a window we wait for
    os.kill(sim.pid, signal.SIGCONT)
    stalled = time.monotonic() - t0
    assert runner.wait(sim, 60.0) and sim.rc == 0, runner.logs()
    done = [line for line in sim.stderr().splitlines() if "scenario done" in line]
    assert done and f"t = {duration:.2f} s" in done[0], runner.logs([sim])
    caught = re.search(r"(\d+) late steps caught up", done[0])
    assert caught, done[0]
    assert int(caught.group(1)) >= int(stalled / dt) - 1, (done[0], stalled)
    assert re.search(r"caught up, \d+\.\d{3} s behind the wall clock", done[0]), done[0]


def test_realtime_mode_tracks_wall_clock(runner):
    """Pacing, seen by the sim's own log and by a recorder. No closed loop (the sim holds a
    zero wrench; the vehicle drifts within its envelope): a realtime loop's stability
    depends on this machine's speed (docs/reliability.md #30), its pacing must not."""
    duration = 5.0
    params = {"sim.mode": "realtime", "sim.real_time_factor": 1.0,
              "scenario.duration": duration}
    bag = runner.workdir / "bag"
    rec = runner.node("recorder", params, pre_args=["--out", str(bag)])
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 1})  # the recorder
    assert runner.wait(sim, 60.0), f"realtime sim did not end\n{runner.logs()}"
    assert sim.rc == 0, runner.logs()
    assert runner.wait(rec, 10.0) and rec.rc == 0, runner.logs()

    # phases of the sim process from its own log stamps (wall clock)
    t_up, t_go, t_done = (sim.log_time(k) for k in ("steps of", "starting", "scenario done"))
    assert None not in (t_up, t_go, t_done), runner.logs([sim])
    run_wall = t_done - t_go
    discovery = t_go - t_up
    exit_wall = sim.t_start_wall + sim.wall - t_done

    states = read_mcap(bag)[STATE_TOPIC]
    stamps = np.array([stamp_ns(m) for _, m in states]) * 1e-9
    log_t = np.array([lt for lt, _ in states]) * 1e-9
    sim_span = float(stamps[-1] - stamps[0])
    wall_span = float(log_t[-1] - log_t[0])
    figure(f"realtime rtf 1, {duration:g} s: sim process wall {sim.wall:.3f} s = start-up "
           f"{t_up - sim.t_start_wall:.3f} + waiting for subscribers {discovery:.3f} + run "
           f"{run_wall:.3f} + exit {exit_wall:.3f}; last state stamp {stamps[-1]:.3f} s; "
           f"recorded {len(states)} states spanning sim {sim_span:.3f} s over wall "
           f"{wall_span:.3f} s")
    assert abs(stamps[-1] - duration) <= 0.5, stamps[-1]
    assert abs(run_wall - duration) <= 0.5, f"{duration} s of sim time took {run_wall} s wall"
    assert sim_span >= duration - 0.5, f"recorder saw only {sim_span} s of the run"
    # A receipt is late, never early: the pacing a subscriber sees is the lower envelope of
    # receipt - stamp, here its 10th percentile over the first and over the last 40 % of the
    # states (a backlog while the recorder starts under load is late receipts, not pacing:
    # fresh clone c13-4, the first states 0.77 s late). Between the windows' centres sim and
    # wall time advance alike within 10 % (the 0.5 s over 5 s this test always allowed).
    offset, w = log_t - stamps, int(0.4 * len(stamps))
    separation = float(np.median(stamps[-w:]) - np.median(stamps[:w]))
    drift = float(np.percentile(offset[-w:], 10) - np.percentile(offset[:w], 10))
    assert separation >= 0.5 * duration and abs(drift) <= 0.1 * separation, (
        f"receipts drifted {drift:+.3f} s from sim time over {separation:.3f} s at rtf 1 "
        f"(first to last receipt: sim {sim_span:.3f} s over wall {wall_span:.3f} s)")
    assert np.all(np.diff(stamps) > 0)
    # The pacing is checked above on the sim's own log stamps (run_wall) and on the bag's
    # receive times; start-up and discovery depend on this machine's load, not on pacing,
    # so they are only reported. What the process owes after its run is a prompt exit.
    assert exit_wall <= 1.0, f"sim exited {exit_wall:.3f} s after its final status"


# ------------------------------------------------------------------ long run + SIGINT


def test_long_run_converges_and_sigint_stops_all(runner):
    params = {"scenario.duration": 1000.0}
    bag = runner.workdir / "bag"
    rec = runner.node("recorder", params, pre_args=recorder_args(bag))
    gui = runner.node("los_guidance_node", params)
    ctl = runner.node("fsmc_controller_node", params)
    sim = runner.node("sim_node", {**params, "sim.wait_subscribers": 3})
    probe = runner.probe_clock(20.5, 150.0)
    assert runner.wait(probe, 180.0) and probe.rc == 0, runner.logs()
    procs = [rec, gui, ctl, sim]
    assert all(p.running for p in procs), runner.logs()
    runner.snapshot_children(procs)
    for p in procs:
        runner.signal(p, signal.SIGINT)
    runner.wait(procs, 3.0)
    times = {p.name: p.exit_after_signal for p in procs}
    figure("SIGINT -> exit [s]: " + ", ".join(
        f"{k}={v:.3f}" if v is not None else f"{k}=still running" for k, v in times.items()))
    slow = [p.name for p in procs if p.exit_after_signal is None or p.exit_after_signal > 3.0]
    assert not slow, f"not stopped within 3 s of SIGINT: {slow}\n{runner.logs()}"
    assert all(p.rc == 0 for p in procs), ({p.name: p.rc for p in procs}, runner.logs())
    assert_no_tracebacks(runner)
    assert_no_leftovers(runner, procs)

    traj = trajectory(read_bag(bag))
    t = traj["t"]
    assert t[0] == 0.0 and t[-1] >= 20.5, t[-1]
    assert stamp_gaps(t, DT) == [], "lockstep lost steps"
    s_e = np.hypot(traj["x_e"], traj["z_e"])
    i2, i20 = int(np.argmin(np.abs(t - 2.0))), int(np.argmin(np.abs(t - 20.0)))
    figure(f"long run: s_e(2 s) = {s_e[i2]:.4f} m, s_e(20 s) = {s_e[i20]:.4f} m, "
           f"bag ends at {t[-1]:.2f} s")
    assert s_e[i20] < 0.5 and s_e[i20] < s_e[i2], (s_e[i2], s_e[i20])


# ------------------------------------------------------------------ run_nodes.sh


def _check_counts(contents, n: int, logs: str) -> None:
    """n steps on every loop topic, and no more messages than steps but the sim's logged
    re-sends of its first state (docs/reliability.md #21, #27)."""
    extra = logged_resends(logs)
    stamped = [t for t in COUNTED_TOPICS if t != CLOCK_TOPIC]  # /clock has no header
    missing = missing_steps(contents, n, stamped)
    wrong = {t: contents.counts.get(t) for t in COUNTED_TOPICS
             if not n <= (contents.counts.get(t) or 0) <= n + extra}
    assert not wrong and not missing, (
        f"expected {n} messages per topic (+ at most {extra} re-sends of the first state): "
        f"{wrong}: {missing}\n{logs}")


def _check_complete_bag(bag, duration: float, logs: str = "") -> None:
    """Every step on every loop topic, and no more messages than steps but the sim's logged
    re-sends of its first state: it re-sends it until the loop answers (docs/reliability.md
    #21), and guidance answers each re-send (#27)."""
    contents = read_bag(bag)
    n = expected_messages(duration)
    _check_counts(contents, n, logs)
    assert contents.status == ["running", "done"]
    traj = trajectory(contents)
    assert len(traj["t"]) == n and abs(traj["t"][-1] - duration) < 1e-9
    assert stamp_gaps(traj["t"], DT) == []


def test_run_nodes_script_records_complete_bag(runner):
    bag = runner.workdir / "bag"
    script = runner.start("run_nodes", ["bash", RUN_NODES, "--duration", "5", "--record",
                                        bag, "--log-dir", runner.log_dir])
    assert runner.wait(script, 120.0), f"run_nodes.sh did not return\n{runner.logs()}"
    figure(f"run_nodes.sh --duration 5 --record: {script.wall:.2f} s wall")
    assert script.rc == 0, runner.logs()
    assert_no_tracebacks(runner)
    assert_no_leftovers(runner)
    _check_complete_bag(bag, 5.0, runner.logs())
    assert list(runner.log_dir.rglob("*.log")), "no node log under --log-dir"


@pytest.mark.parametrize("target", ["script", "group"])
def test_run_nodes_script_sigint_mid_run(runner, target):
    """SIGINT to the script alone (its trap) or to its process group (Ctrl-C)."""
    bag = runner.workdir / "bag"
    script = runner.start("run_nodes", ["bash", RUN_NODES, "--duration", "1000", "--record",
                                        bag, "--log-dir", runner.log_dir])
    probe = runner.probe_clock(2.0, 120.0)
    assert runner.wait(probe, 150.0) and probe.rc == 0, runner.logs()
    assert script.running, runner.logs()
    time.sleep(1.0)  # "about 3 s" into the run
    runner.snapshot_children([script])
    kids = runner.children[script.pid]
    assert len(kids) >= 4, [c.pid for c in kids]
    runner.signal(script, signal.SIGINT, group=(target == "group"))
    runner.wait(script, 3.0)
    elapsed = script.exit_after_signal
    figure(f"run_nodes.sh SIGINT to {target}: exit after "
           + (f"{elapsed:.3f} s" if elapsed is not None else "> 3 s"))
    assert elapsed is not None and elapsed <= 3.0, f"still running 3 s after SIGINT\n" \
                                                   f"{runner.logs()}"
    assert script.rc == 130, f"rc {script.rc}\n{runner.logs()}"
    assert_no_tracebacks(runner)
    assert_no_leftovers(runner, [script])
    contents = read_bag(bag)  # raises BagError if the recorder did not close the bag
    traj = trajectory(contents)
    assert traj["t"][-1] >= 2.0 and stamp_gaps(traj["t"], DT) == []


# ------------------------------------------------------------------ colcon


EXECUTABLES = (("auv_sim_node", "sim_node"), ("auv_los_guidance", "los_guidance_node"),
               ("auv_fsmc_controller", "fsmc_controller_node"), ("auv_bag_tools", "recorder"))


def test_colcon_build_and_run_from_install(runner, built_ws):
    """built_ws (tests/conftest.py): `colcon build --base-paths src` through scripts/build_ws.sh."""
    ws = built_ws.ws
    figure(f"colcon build: {built_ws.build_wall:.1f} s wall")
    for pkg, exe in EXECUTABLES:
        path = ws / "install" / pkg / "lib" / pkg / exe
        assert path.is_file() and os.access(path, os.X_OK), f"missing {path}"
        assert (ws / "install" / pkg / "share" / "ament_index" / "resource_index" / "packages"
                / pkg).is_file(), f"no ament index entry for {pkg}"
    share_cfg = ws / "install/auv_bringup/share/auv_bringup/config/paper_scenario.yaml"
    assert share_cfg.is_file()

    # the sourced install tree shadows the venv's editable installs
    where = runner.start("install_imports", ["bash", "-c", (
        f"source install/setup.bash && {PYTHON} -c 'import auv_sim_node, auv_common; "
        "print(auv_sim_node.__file__); print(auv_common.__file__)'")], cwd=ws)
    assert runner.wait(where, 60.0) and where.rc == 0, runner.logs([where])
    for line in where.stdout().split():
        assert line.startswith(str(ws / "install")), where.stdout()

    exe = "install/auv_sim_node/lib/auv_sim_node/sim_node"
    bad = runner.start("installed_sim_bad_param", ["bash", "-c", (
        f"source install/setup.bash && {exe} --ros-args --params-file {share_cfg} "
        "-p sim.dt:=-1.0")], cwd=ws)
    assert runner.wait(bad, 60.0), f"bad-parameter start did not exit\n{runner.logs([bad])}"
    figure(f"installed sim_node with sim.dt:=-1: rc {bad.rc} after {bad.wall:.2f} s")
    assert bad.rc not in (0, None), runner.logs([bad])
    assert "sim.dt" in bad.stderr() + bad.stdout(), runner.logs([bad])
    assert bad.wall < 30.0


def test_domains_are_unique_within_session(runner, tmp_path):
    other = DdsRunner(tmp_path / "other")
    try:
        assert other.domain != runner.domain
        assert 10 <= runner.domain <= 100 and 10 <= other.domain <= 100
    finally:
        other.close()
