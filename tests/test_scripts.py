"""The run scripts as a ROS 2 user runs them (issue 14): failed runs say why, two modes.

A user's shell has ROS 2 sourced: ``ros2`` on PATH, PYTHONPATH / AMENT_PREFIX_PATH /
LD_LIBRARY_PATH of that ROS. The real ros2 CLI is not installable here (neither PyPI nor
Debian, docs/ros2_wheels.md), so these tests put a **test double** of it on PATH
(``STANDIN_ROS2`` below,
labelled as such in its own text): it implements only ``ros2 run PKG EXE ARGS...`` and resolves
what ros2run resolves, ``<prefix>/lib/PKG/EXE`` of the first AMENT_PREFIX_PATH prefix whose
ament index lists PKG, running it as a child and returning its exit code as ros2run does
(with ros2run's signal behaviour: SIGINT kills the child 0.25 s later, SIGTERM orphans it); it
logs every resolution so a test can tell it was used. Every process goes through the
``runner`` fixture (own ROS_DOMAIN_ID, everything stopped afterwards).
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

from auv_evaluation.bag import read_bag
from dds_helpers import CONFIG, PYTHON, ROOT, RUN_NODES, VENV_BIN, DdsRunner

pytestmark = pytest.mark.processes  # every test here starts nodes or scripts

RUN_STUDY = ROOT / "scripts" / "run_study.sh"
SETUP_VENV = ROOT / "scripts" / "setup_venv.sh"
BUILD_WS = ROOT / "scripts" / "build_ws.sh"

STANDIN_ROS2 = r"""#!/usr/bin/env bash
# TEST DOUBLE of the ros2 CLI, written by tests/test_scripts.py. NOT ros2cli (which is not
# installable on these machines). Implements only `ros2 run PKG EXE ARGS...`: EXE is
# <prefix>/lib/PKG/EXE of the first AMENT_PREFIX_PATH prefix whose ament index
# (share/ament_index/resource_index/packages/PKG) lists PKG, as ros2run resolves it; it runs as a
# child and its exit code is returned, as ros2run's subprocess.run does, signals included:
# SIGINT waits 0.25 s for the child, then SIGKILLs it; SIGTERM ends this process only.
# Each call is logged.
log=@LOG@
if [ "${1:-}" != run ] || [ $# -lt 3 ]; then
  echo "ros2 test double: only 'ros2 run PKG EXE' exists" >&2; exit 2
fi
pkg="$2"; exe="$3"; shift 3
IFS=: read -ra prefixes <<< "${AMENT_PREFIX_PATH:-}"
for prefix in "${prefixes[@]}"; do
  [ -n "$prefix" ] && [ -e "$prefix/share/ament_index/resource_index/packages/$pkg" ] || continue
  if [ ! -x "$prefix/lib/$pkg/$exe" ]; then
    echo "ros2 run $pkg $exe -> no executable" >> "$log"; echo "No executable found" >&2; exit 1
  fi
  echo "ros2 run $pkg $exe -> $prefix/lib/$pkg/$exe" >> "$log"
  "$prefix/lib/$pkg/$exe" "$@" &
  child=$!
  trap 'for _ in 1 2 3 4 5; do kill -0 $child 2>/dev/null && sleep 0.05; done
        kill -KILL $child 2>/dev/null; exit 130' INT
  trap 'exit 143' TERM
  wait $child
  exit $?
done
echo "ros2 run $pkg $exe -> not found" >> "$log"
echo "Package '$pkg' not found" >&2
exit 1
"""


def write_standin_ros2(bin_dir: Path) -> Path:
    """The labelled ros2 test double in ``bin_dir``; returns the file it logs resolutions to."""
    bin_dir.mkdir(parents=True, exist_ok=True)
    log = bin_dir / "ros2_standin.log"
    log.write_text("")
    ros2 = bin_dir / "ros2"
    ros2.write_text(STANDIN_ROS2.replace("@LOG@", f"'{log}'"))
    ros2.chmod(0o755)
    return log


def fake_ros_prefix(root: Path, packages: tuple[str, ...] = ("rclpy", "rcl")) -> Path:
    """A prefix laid out like /opt/ros/jazzy: an ament index listing ``packages`` and a lib/."""
    index = root / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True, exist_ok=True)
    for pkg in packages:
        (index / pkg).write_text("")
    (root / "lib").mkdir(exist_ok=True)
    return root


def sourced_ros_env(tmp_path: Path) -> tuple[dict[str, str], Path]:
    """What `source /opt/ros/jazzy/setup.bash` leaves: ros2 (the double) on PATH, a ROS prefix."""
    log = write_standin_ros2(tmp_path / "bin")
    prefix = fake_ros_prefix(tmp_path / "opt_ros_jazzy")
    env = {"PATH": f"{tmp_path / 'bin'}{os.pathsep}{os.environ['PATH']}",
           "AMENT_PREFIX_PATH": str(prefix), "ROS_DISTRO": "jazzy", "ROS_VERSION": "2"}
    return env, log


def first_line(text: str) -> str:
    return text.splitlines()[0] if text else ""


def run(runner: DdsRunner, name: str, argv: list, timeout: float, env: dict | None = None,
        cwd: Path | None = None):
    proc = runner.start(name, argv, env=env, cwd=cwd)
    assert runner.wait(proc, timeout), f"{name} did not return in {timeout} s\n{runner.logs()}"
    return proc


# ------------------------------------------------------------------ the test double itself


def test_standin_ros2_resolves_like_ros2_run(runner, tmp_path):
    """First prefix listing the package wins; unlisted package / missing executable fail."""
    log = write_standin_ros2(tmp_path / "bin")
    first, second = fake_ros_prefix(tmp_path / "a", ("demo",)), fake_ros_prefix(tmp_path / "b",
                                                                                  ("demo", "other"))
    unlisted = tmp_path / "c"  # has the executable but no ament index entry: must be skipped
    for prefix in (unlisted, first, second):
        exe = prefix / "lib" / "demo" / "hello"
        exe.parent.mkdir(parents=True, exist_ok=True)
        exe.write_text(f"#!/usr/bin/env bash\necho \"{prefix.name} $*\"\nexit 7\n")
        exe.chmod(0o755)
    env = {"AMENT_PREFIX_PATH": os.pathsep.join(map(str, (unlisted, first, second)))}
    ros2 = tmp_path / "bin" / "ros2"
    hello = run(runner, "hello", [ros2, "run", "demo", "hello", "x", "y"], 30, env)
    assert (hello.rc, hello.stdout().strip()) == (7, "a x y")
    missing = run(runner, "missing", [ros2, "run", "nothere", "hello"], 30, env)
    assert missing.rc == 1 and "Package 'nothere' not found" in missing.stderr()
    no_exe = run(runner, "no_exe", [ros2, "run", "other", "hello"], 30, env)
    assert no_exe.rc == 1 and "No executable found" in no_exe.stderr()
    assert log.read_text().splitlines() == [
        f"ros2 run demo hello -> {first}/lib/demo/hello", "ros2 run nothere hello -> not found",
        "ros2 run other hello -> no executable"]


# ------------------------------------------------------------------ shell options, failures


@pytest.mark.parametrize("opts", ["set +e +u +o pipefail", "set -e -u -o pipefail"])
def test_sourcing_setup_venv_keeps_the_callers_shell_options(runner, opts):
    script = (f"{opts}; before=\"$- $(shopt -po pipefail || true)\"; source {SETUP_VENV}; "
              "echo \"$before\"; echo \"$- $(shopt -po pipefail || true)\"; echo \"$PATH\"")
    p = run(runner, "source_setup", ["bash", "-c", script], 300)
    assert p.rc == 0, runner.logs()
    before, after, path = p.stdout().splitlines()[-3:]
    assert before == after, (before, after)
    assert path.startswith(f"{VENV_BIN}:")


def envelope_config(tmp_path: Path) -> Path:
    """The paper config with sim.max_depth 11.5 m and the vehicle starting at 11.6 m: the sim's
    first step breaches the envelope (with the paper's start, 11 m, it would take ~42 s)."""
    text = CONFIG.read_text()
    bad = text.replace("max_depth: 1000.0", "max_depth: 11.5").replace(
        "      z: 11.0", "      z: 11.6", 1)
    assert bad.count("max_depth: 11.5") == 1 and bad.count("z: 11.6") == 1, "config layout changed"
    path = tmp_path / "envelope.yaml"
    path.write_text(bad)
    return path


def test_failed_study_prints_the_reason_and_exit_code(runner, tmp_path):
    """Under `bash -e` too (errexit in force): the envelope reason and exit code are shown."""
    out = tmp_path / "study"
    p = run(runner, "study", ["bash", "-e", RUN_STUDY, "--config", envelope_config(tmp_path),
                              "--duration", "2", "--out", out], 240)
    err = p.stderr()
    assert p.rc == 1, runner.logs()
    assert first_line(err).startswith("study: venv mode:"), err
    assert "study: smc finished (exit 3)" in err, err
    assert "study: smc run failed (exit 3)" in err, err
    assert "depth 11.600 m beyond sim.max_depth 11.5 m" in err, err
    assert "run_nodes.sh: sim_node exited with code 3" in err, err
    assert first_line((out / "smc.log").read_text()).startswith("run_nodes.sh: venv mode:")
    assert not (out / "fsmc").exists(), "the study went on after a failed run"


def test_a_study_shorter_than_t_ss_evaluates_its_second_half(runner, tmp_path):
    """run_study.sh --duration 4 (t_ss 60 s): every law evaluated on t >= 2 s, and the report
    says the window was clamped."""
    import json

    out = tmp_path / "study"
    p = run(runner, "study", [RUN_STUDY, "--duration", "4", "--out", out], 300)
    assert p.rc == 0, runner.logs()
    metrics = json.loads((out / "metrics.json").read_text())
    assert [m["law"] for m in metrics] == ["smc", "fsmc", "robust"]
    for m in metrics:
        assert m["t_ss"] == 2.0 and "t >= 2 s" in m["t_ss_clamped"], m
    report = (out / "report.md").read_text()
    assert report.count("the steady-state window is clamped to the run's second half") == 3


def test_a_3d_missions_study_compares_its_3d_laws(runner, tmp_path):
    """run_study.sh --config examples/remus/lawnmower.yaml --duration 25: robust and pid_los
    over DDS, their bags evaluated leg by leg (leg 0 scored from 20 s), the 3-D figures."""
    import json

    out = tmp_path / "study"
    config = ROOT / "examples" / "remus" / "lawnmower.yaml"
    p = run(runner, "study", [RUN_STUDY, "--config", config, "--duration", "25", "--out", out],
            300)
    assert p.rc == 0, runner.logs()
    metrics = json.loads((out / "metrics.json").read_text())
    assert [m["law"] for m in metrics] == ["robust", "pid_los"]
    for m in metrics:
        assert m["legs"][0]["t_start"] == 20.0 and m["worst_leg"]["legs_scored"] == 1.0, m
    robust, pid = (m["worst_leg"] for m in metrics)
    assert robust["max_cross_track"] < pid["max_cross_track"]
    for png in ("track3d.png", "mission3d.png", "actuators3d.png"):
        assert f"]({png})" in (out / "report.md").read_text(), png


# ------------------------------------------------------------------ venv mode in a ROS shell


def test_ros2_on_path_with_unbuilt_workspace_runs_in_venv_mode(runner, tmp_path):
    env, log = sourced_ros_env(tmp_path)
    p = run(runner, "run_nodes", [RUN_NODES, "--duration", "1"], 180, env)
    err = p.stderr()
    assert p.rc == 0, runner.logs()
    assert first_line(err).startswith("run_nodes.sh: venv mode:"), err
    assert "package auv_sim_node is not in the sourced ament index" in first_line(err)
    for var in ("AMENT_PREFIX_PATH", "ROS_DISTRO", "ROS_VERSION"):
        assert var in first_line(err), err
    assert "scenario done at t = 1.00 s" in err, err
    assert log.read_text() == "", "venv mode went through ros2"


def test_forced_workspace_mode_without_a_build_stops_with_the_build_command(runner, tmp_path):
    env, log = sourced_ros_env(tmp_path)
    p = run(runner, "run_nodes", [RUN_NODES, "--workspace", "--duration", "1"], 60, env)
    err = p.stderr()
    assert p.rc == 2, runner.logs()
    assert "workspace mode requested (--workspace), but package auv_sim_node is not in the " \
           "sourced ament index" in err, err
    assert f"{BUILD_WS} && source {ROOT}/ros2_ws/install/setup.bash" in err, err
    assert "[sim_node]" not in err and log.read_text() == "", "nodes were started"


def test_foreign_pythonpath_does_not_change_what_venv_mode_imports(runner, tmp_path):
    foreign = tmp_path / "opt_ros_site_packages"
    (foreign / "rclpy").mkdir(parents=True)
    (foreign / "rclpy" / "__init__.py").write_text(
        "raise ImportError('foreign rclpy: a stand-in for another ROS installation')\n")
    prefix = fake_ros_prefix(tmp_path / "opt_ros_jazzy")
    ld_path = os.pathsep.join([str(prefix / "lib"), os.environ.get("LD_LIBRARY_PATH", "")])
    env = {"PYTHONPATH": str(foreign), "AMENT_PREFIX_PATH": str(prefix), "ROS_DISTRO": "jazzy",
           "LD_LIBRARY_PATH": ld_path}
    # control: with that PYTHONPATH the venv's own python picks the foreign rclpy
    control = run(runner, "control", [PYTHON, "-c", "import rclpy"], 60, env)
    assert control.rc != 0 and "foreign rclpy" in control.stderr(), control.stderr()

    p = run(runner, "run_nodes", [RUN_NODES, "--duration", "1"], 180, env)
    err = p.stderr()
    assert p.rc == 0, runner.logs()
    head = first_line(err)
    assert head.startswith("run_nodes.sh: venv mode:") and "no ros2 command on PATH" in head, err
    for removed in ("PYTHONPATH", "LD_LIBRARY_PATH(ROS entries)", "ROS_DISTRO"):
        assert removed in head, err
    assert "foreign rclpy" not in err + p.stdout()
    assert "scenario done at t = 1.00 s" in err, err


# ------------------------------------------------------------------ workspace mode


def workspace_run(runner: DdsRunner, tmp_path: Path, ws: Path, args: list[str]):
    log = write_standin_ros2(tmp_path / "bin")
    env = {"PATH": f"{tmp_path / 'bin'}{os.pathsep}{os.environ['PATH']}"}
    cmd = f"source {ws}/install/setup.bash && exec {RUN_NODES} " + " ".join(args)
    return runner.start("run_nodes_ws", ["bash", "-c", cmd], env=env), log


def test_built_and_sourced_workspace_runs_through_ros2_run(runner, tmp_path, built_ws):
    """built_ws (tests/conftest.py) ran scripts/build_ws.sh; its `source` line is checked there."""
    assert "colcon build in" in built_ws.stderr and "venv's colcon" in built_ws.stderr, \
        built_ws.stderr
    ws = built_ws.ws
    bag = tmp_path / "bag"
    p, log = workspace_run(runner, tmp_path, ws, ["--duration", "1", "--record", str(bag)])
    assert runner.wait(p, 180), runner.logs()
    err = p.stderr()
    assert p.rc == 0, runner.logs()
    assert first_line(err) == (f"run_nodes.sh: workspace mode: ros2 run ({tmp_path}/bin/ros2), "
                               f"packages from {ws}/install/auv_sim_node"), err
    assert "scenario done at t = 1.00 s" in err, err
    used = log.read_text().splitlines()
    expected = {f"ros2 run {pkg} {exe} -> {ws}/install/{pkg}/lib/{pkg}/{exe}"
                for pkg, exe in (("auv_sim_node", "sim_node"), ("auv_bag_tools", "recorder"),
                                 ("auv_los_guidance", "los_guidance_node"),
                                 ("auv_fsmc_controller", "fsmc_controller_node"),
                                 ("auv_live", "scene_node"))}
    assert set(used) == expected and len(used) == len(expected), used
    assert read_bag(bag).status[-1].startswith("done"), read_bag(bag).status


def test_ctrl_c_in_workspace_mode_stops_every_node(runner, tmp_path, built_ws):
    """SIGINT to the script's group (a terminal's Ctrl-C) stops the nodes behind ros2 run."""
    bag = tmp_path / "bag"
    p, log = workspace_run(runner, tmp_path, built_ws.ws,
                           ["--duration", "1000", "--record", str(bag)])
    assert runner.wait_for_text(p, "subscribers matched; starting", 180), runner.logs()
    assert runner.wait_for_text(p, "receiving", 60), runner.logs()
    runner.signal(p, signal.SIGINT, group=True)
    assert runner.wait(p, 5.0), runner.logs()
    assert p.rc == 130, runner.logs()
    assert len(log.read_text().splitlines()) == 5
    assert runner.leftovers() == [], runner.leftovers()
    assert read_bag(bag).recovered is None  # the recorder closed its bag


BROKEN_PACKAGE_XML = (
    '<?xml version="1.0"?><package format="3"><name>broken</name><version>0.0.0</version>'
    '<description>d</description><maintainer email="a@b.c">m</maintainer><license>MIT</license>'
    '<export><build_type>ament_python</build_type></export></package>')


@pytest.mark.parametrize("when", ["build", "discovery"])
def test_build_ws_failure_names_the_step_and_the_reason(runner, tmp_path, when):
    """A package whose setup.py fails when colcon builds it (colcon exits 1), or already when
    colcon identifies it (colcon skips it with an ERROR line and exits 0: nothing is built)."""
    pkg = tmp_path / "ws" / "src" / "broken"
    pkg.mkdir(parents=True)
    (pkg / "package.xml").write_text(BROKEN_PACKAGE_XML)
    guard = "if '--dry-run' not in sys.argv: " if when == "build" else ""
    (pkg / "setup.py").write_text(
        "import sys\nfrom setuptools import setup\n"
        f"{guard}raise SystemExit('broken on purpose: setup.py fails')\n"
        "setup(name='broken', version='0.0.0', packages=[])\n")
    p = run(runner, "build_broken", [BUILD_WS, pkg.parent.parent], 600)
    err = p.stderr()
    assert p.rc not in (0, None), runner.logs()
    if when == "build":
        assert f"build_ws: colcon build failed (exit {p.rc})" in err, err
    else:
        assert "build_ws: colcon build returned 0 but built no sim_node" in err, err
    why = err.split("says:", 1)[1]
    assert "broken" in why and ("Failed" in why or "ERROR" in why), err
    assert p.stdout() == "", "printed a source line after a failed build"


def test_run_script_help_lists_the_mode_flags(runner):
    for script in (RUN_NODES, RUN_STUDY):
        p = run(runner, script.name, [script, "--help"], 30)
        assert p.rc == 0 and "--venv | --workspace" in p.stdout(), p.stdout()
    p = run(runner, "build_ws_help", [BUILD_WS, "--help"], 30)
    assert p.rc == 0 and "--venv" in p.stdout(), p.stdout()
