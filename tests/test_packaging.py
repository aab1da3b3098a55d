"""Packaging: package.xml manifests vs. the imports, LICENSE/NOTICE, CITATION.cff, `colcon test`.

The manifest check parses every ``src/*/package.xml`` with catkin_pkg and the package's
modules (``src/<pkg>/<pkg>/**/*.py``, and its ``test/``) with :mod:`ast`. A package fails when
it imports a third-party module, a ROS package or a suite package its manifest does not
declare, imports a third-party module missing from :data:`IMPORT_KEYS`, or declares a suite
package or a non-ROS third-party key that none of its modules uses. ROS packages (rclpy, the
message packages) may be declared without a direct import: nodes get their message types
through ``auv_common.ros_io``.
"""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from catkin_pkg.package import parse_package

ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"
SUITE = frozenset(p.parent.name for p in (ROOT / "src").glob("*/package.xml"))

# Import name -> rosdep key: rosdistro's rosdep/python.yaml, or the suite's rosdep/auv_suite.yaml
# where rosdistro has none ("-pip" keys install with pip; docs/packaging.md).
IMPORT_KEYS: dict[str, str] = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "scipy": "python3-scipy",
    "pytest": "python3-pytest",
    "hypothesis": "python3-hypothesis",
    "numba": "python3-numba",
    "skfuzzy": "python3-scikit-fuzzy-pip",
    "rosbags": "python3-rosbags-pip",
    "mcap_ros2": "mcap-ros2-support",
    "mcap": "python3-mcap-pip",
    "dask": "python3-dask-distributed-pip",
    "foxglove": "python3-foxglove-sdk-pip",
}
# ROS packages: import name == package name == rosdep key.
ROS_PACKAGES = frozenset({
    "rclpy", "ament_index_python", "builtin_interfaces", "diagnostic_msgs", "geometry_msgs",
    "nav_msgs", "rcl_interfaces", "rosgraph_msgs", "sensor_msgs", "std_msgs",
    "visualization_msgs",
})
# Calls whose string argument names a package used at run time without an import.
SHARE_LOOKUPS = frozenset({"get_package_share_directory", "get_package_prefix"})
ROS_CONDITIONS = {"ROS_VERSION": "2", "ROS_DISTRO": "jazzy", "ROS_PYTHON_VERSION": "3"}


def requirement_names(*files: Path) -> set[str]:
    """Normalised distribution names listed in pip requirements files."""
    names = set()
    for f in files:
        for line in f.read_text().splitlines():
            spec = line.split("#", 1)[0].strip()
            if spec:
                names.add(re.split(r"[\s\[<>=!~;]", spec, maxsplit=1)[0].lower().replace("_", "-"))
    return names


def module_uses(files: list[Path]) -> dict[str, str]:
    """Top-level non-stdlib modules imported by ``files`` (and packages looked up by name in
    ``get_package_share_directory("...")``) -> the first file that does so."""
    uses: dict[str, str] = {}
    for f in sorted(files):
        for node in ast.walk(ast.parse(f.read_text(), filename=str(f))):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            elif isinstance(node, ast.Call):
                func = node.func
                called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
                if called in SHARE_LOOKUPS and node.args and isinstance(node.args[0], ast.Constant):
                    names = [str(node.args[0].value)]
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names:
                    uses.setdefault(top, f.name)
    return uses


def manifest_key(module: str, suite: frozenset[str]) -> tuple[str | None, str | None]:
    """(manifest key, problem) for a top-level module name; key None with a problem."""
    if module in suite or module in ROS_PACKAGES:
        return module, None
    if module in IMPORT_KEYS:
        return IMPORT_KEYS[module], None
    return None, (f"imports '{module}', which tests/test_packaging.py IMPORT_KEYS does not "
                  "map to a rosdep key: add it there and to package.xml")


def manifest_problems(pkg_dir: Path, suite: frozenset[str], requirements: set[str]) -> list[str]:
    """Everything wrong between ``pkg_dir/package.xml`` and the package's Python imports."""
    pkg = parse_package(str(pkg_dir / "package.xml"))
    pkg.evaluate_conditions(ROS_CONDITIONS)
    name = pkg.name
    declared = {d.name for d in pkg.exec_depends if d.evaluated_condition is not False}
    tests = {d.name for d in pkg.test_depends if d.evaluated_condition is not False}
    problems: list[str] = []
    module_dir = pkg_dir / name
    runtime = module_uses(list(module_dir.rglob("*.py")) if module_dir.is_dir() else [])
    test_uses = module_uses(list((pkg_dir / "test").rglob("*.py")))
    used_keys = set()
    for uses, allowed, kind in ((runtime, declared, "exec_depend"),
                                (test_uses, declared | tests, "test_depend")):
        for module, where in sorted(uses.items()):
            if module == name:
                continue
            key, problem = manifest_key(module, suite)
            if problem:
                problems.append(f"{name}: {where} {problem}")
            else:
                if uses is runtime:
                    used_keys.add(key)
                if key not in allowed:
                    problems.append(f"{name}: {where} imports '{module}' but package.xml "
                                    f"does not declare <{kind}>{key}</{kind}>")
    third_party = set(IMPORT_KEYS.values())
    for key in sorted(declared - used_keys):
        if key in suite or key in third_party:
            problems.append(f"{name}: package.xml declares <exec_depend>{key}</exec_depend> "
                            f"but no module of {name} uses it")
    return problems


@pytest.fixture(scope="module")
def requirements() -> set[str]:
    return requirement_names(ROOT / "requirements.txt", ROOT / "requirements-test.txt")


@pytest.mark.parametrize("pkg", sorted(SUITE))
def test_manifest_declares_what_the_package_imports(pkg: str, requirements: set[str]) -> None:
    assert manifest_problems(ROOT / "src" / pkg, SUITE, requirements) == []


def test_manifests_are_licensed_and_versioned_like_the_repository() -> None:
    assert {"auv_common", "auv_bringup", "auv_sim_node"} <= SUITE
    license_text = (ROOT / "LICENSE").read_text()
    assert "Apache License" in license_text and "Version 2.0, January 2004" in license_text
    assert "Copyright 2026 The auv-path-following contributors" in (ROOT / "NOTICE").read_text()
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["license"] == "Apache-2.0"
    for pkg in sorted(SUITE):
        manifest = parse_package(str(ROOT / "src" / pkg / "package.xml"))
        assert manifest.name == pkg
        assert [str(lic) for lic in manifest.licenses] == ["Apache-2.0"], pkg
        assert manifest.version == cff["version"], pkg


def write_package(root: Path, name: str, deps: list[str], code: str) -> Path:
    """A minimal ament_python package ``root/name`` with ``deps`` as exec_depends."""
    pkg = root / name
    (pkg / name).mkdir(parents=True)
    (pkg / "test").mkdir()
    (pkg / name / "__init__.py").write_text(code)
    lines = "\n".join(f"  <exec_depend>{d}</exec_depend>" for d in deps)
    (pkg / "package.xml").write_text(f"""<?xml version="1.0"?>
<package format="3">
  <name>{name}</name>
  <version>0.1.0</version>
  <description>synthetic</description>
  <maintainer email="m@example.com">m</maintainer>
  <license>Apache-2.0</license>
{lines}
  <export><build_type>ament_python</build_type></export>
</package>
""")
    return pkg


def test_checker_reports_each_kind_of_manifest_error(tmp_path: Path) -> None:
    suite = frozenset({"auv_common", "auv_bringup", "auv_fake"})
    reqs = {"mcap"}
    ok = write_package(tmp_path, "auv_fake", ["python3-yaml", "auv_common", "auv_bringup",
                                              "python3-mcap-pip"],
                       "import os\nimport yaml.constructor\nfrom auv_common import ros_io\n"
                       "from auv_fake import x\nimport mcap\n"
                       "def f(a):\n    return a.get_package_share_directory('auv_bringup')\n")
    assert manifest_problems(ok, suite, reqs) == []

    (ok / "auv_fake" / "__init__.py").write_text("import numpy\nimport nav_msgs.msg\n")
    problems = manifest_problems(ok, suite, reqs)
    assert any("'numpy'" in p and "<exec_depend>python3-numpy</exec_depend>" in p
               for p in problems), problems
    assert any("<exec_depend>nav_msgs</exec_depend>" in p for p in problems), problems
    assert any("declares <exec_depend>auv_common</exec_depend>" in p for p in problems), problems
    assert any("declares <exec_depend>python3-yaml</exec_depend>" in p for p in problems)
    assert len(problems) == 6, problems  # + auv_bringup and python3-mcap-pip unused

    (ok / "auv_fake" / "__init__.py").write_text("import dask\nimport requests_oauthlib\n")
    (ok / "test" / "test_x.py").write_text("import scipy.linalg\n")
    problems = manifest_problems(ok, suite, set())
    assert any("'dask'" in p and "<exec_depend>python3-dask-distributed-pip</exec_depend>" in p
               for p in problems), problems
    assert any("'requests_oauthlib'" in p and "IMPORT_KEYS" in p for p in problems), problems
    assert any("<test_depend>python3-scipy</test_depend>" in p for p in problems), problems


ROSDEP_DATA = ROOT / "tests" / "data" / "rosdistro"  # a subset of ros/rosdistro (its header)
SUITE_ROSDEP = ROOT / "rosdep" / "auv_suite.yaml"
ROS_PATHS = ("AMENT_PREFIX_PATH", "ROS_PACKAGE_PATH", "COLCON_PREFIX_PATH", "CMAKE_PREFIX_PATH")


def rosdep_env(tmp_path: Path, *yaml_files: Path) -> dict[str, str]:
    """An offline rosdep: its sources list (the files given), cache and rosdistro index (the
    test data's jazzy) under tmp_path; `rosdep update` run once."""
    sources = tmp_path / "sources.list.d"
    sources.mkdir(parents=True)
    (sources / "20-test.list").write_text("".join(f"yaml file://{f}\n" for f in yaml_files))
    # no ament / ROS package paths: with them `rosdep keys --ignore-src` leaves out the packages
    # they hold (rclpy of the venv's wheels, when a path names it), and the keys are the test's
    env = {k: v for k, v in os.environ.items() if k not in ROS_PATHS}
    env.update(ROS_HOME=str(tmp_path / "ros_home"), ROSDEP_SOURCE_PATH=str(sources),
               ROSDISTRO_INDEX_URL=f"file://{ROSDEP_DATA / 'index-v4.yaml'}", ROS_DISTRO="jazzy")
    run = subprocess.run([str(VENV_BIN / "rosdep"), "update", "--rosdistro", "jazzy"], env=env,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    return env


def rosdep_resolve(env: dict[str, str], keys: list[str]) -> dict[str, str]:
    """key -> what rosdep installs for it on Ubuntu 24.04 (noble) with Jazzy ('' if nothing):
    one `rosdep resolve` of all keys, read by its #ROSDEP[key] sections."""
    run = subprocess.run([str(VENV_BIN / "rosdep"), "resolve", *keys, "--os=ubuntu:noble",
                          "--rosdistro=jazzy"], env=env, capture_output=True, text=True,
                         timeout=120)
    out: dict[str, list[str]] = {}
    key = None
    for line in run.stdout.splitlines():
        m = re.fullmatch(r"#ROSDEP\[(.+)\]", line)
        if m:
            key = m[1]
            out[key] = []
        elif line and not line.startswith("#") and key is not None:
            out[key].append(line)
    assert set(out) == set(keys), run.stdout + run.stderr
    return {k: " ".join(v) for k, v in out.items()}


@pytest.mark.processes
def test_rosdep_resolves_every_declared_key_on_ubuntu_noble(tmp_path: Path) -> None:
    """rosdep itself, offline: every key the package.xml files declare resolves on Ubuntu 24.04
    with the suite's rosdep file and rosdistro's entries (tests/data/rosdistro); without the
    suite's file its own keys resolve to nothing."""
    env = rosdep_env(tmp_path / "full", SUITE_ROSDEP, ROSDEP_DATA / "rosdep" / "python.yaml")
    run = subprocess.run([str(VENV_BIN / "rosdep"), "keys", "--from-paths", str(ROOT / "src"),
                          "--ignore-src"], env=env, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    keys = sorted(run.stdout.split())
    assert {"rclpy", "python3-numpy", "python3-mcap-pip"} <= set(keys), keys
    resolved = rosdep_resolve(env, keys)
    missing = [k for k, v in resolved.items() if not v]
    assert not missing, (f"no rosdep rule on ubuntu:noble for {missing}: define it in "
                         f"{SUITE_ROSDEP} or add rosdistro's entry to {ROSDEP_DATA}")
    assert resolved["rclpy"] == "ros-jazzy-rclpy" and resolved["python3-mcap-pip"] == "mcap"
    suite_keys = sorted(yaml.safe_load(SUITE_ROSDEP.read_text()))
    assert set(suite_keys) <= set(keys)  # the file defines only what a manifest uses
    bare = rosdep_resolve(rosdep_env(tmp_path / "bare", ROSDEP_DATA / "rosdep" / "python.yaml"),
                          suite_keys)
    assert bare == dict.fromkeys(suite_keys, ""), bare


def test_ruff_knows_every_suite_package_as_first_party() -> None:
    """One import block per package wherever ruff runs (the repository, a colcon copy)."""
    import tomllib

    conf = tomllib.loads((ROOT / "ruff.toml").read_text())
    assert SUITE <= set(conf["lint"]["isort"]["known-first-party"])


def test_requirement_names_parses_specifiers_extras_and_comments(tmp_path: Path) -> None:
    f = tmp_path / "r.txt"
    f.write_text("# c\nros-jazzy-rclpy[fastrtps]>=7.1.6\nmcap_ros2_support>=0.5  # x\n"
                 "dask[distributed]>=2024.1\nPyYAML==6.0\n\n")
    assert requirement_names(f) == {"ros-jazzy-rclpy", "mcap-ros2-support", "dask", "pyyaml"}


def cffconvert_validate(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(VENV_BIN / "cffconvert"), "--validate", "-i", str(path)],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.processes
def test_citation_cff_is_valid_cff_1_2_and_names_the_paper(tmp_path: Path) -> None:
    run = cffconvert_validate(ROOT / "CITATION.cff")
    assert run.returncode == 0, run.stdout + run.stderr
    assert "valid according to schema version 1.2.0" in run.stdout
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    (paper,) = cff["references"]
    assert paper["title"].startswith("Robust variable-depth path following of an under-actuated")
    assert [a["family-names"] for a in paper["authors"]] == ["Yu", "Xiang", "Zuo", "Xu"]

    broken = dict(cff, references=[dict(paper, authors=[dict(paper["authors"][0],
                                                             email="not an email")])])
    bad = tmp_path / "CITATION.cff"
    bad.write_text(yaml.safe_dump(broken, sort_keys=False))
    run = cffconvert_validate(bad)
    assert run.returncode != 0 and "not an email" in run.stdout + run.stderr, run.stdout


RESULT_LINE = re.compile(r"build/(\w+)/pytest\.xml: (\d+) tests?, (\d+) errors?, "
                         r"(\d+) failures?, (\d+) skipped")


def colcon(ws: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PATH=f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}")
    return subprocess.run([str(VENV_BIN / "colcon"), *args], cwd=ws, env=env,
                          capture_output=True, text=True, timeout=600)


def colcon_results(ws: Path) -> tuple[dict[str, tuple[int, ...]], subprocess.CompletedProcess]:
    """package -> (tests, errors, failures, skipped) from `colcon test-result --all`."""
    res = colcon(ws, "test-result", "--all")
    return {m[1]: tuple(int(x) for x in m.groups()[1:]) for m in
            RESULT_LINE.finditer(res.stdout)}, res


@pytest.mark.processes
def test_colcon_test_runs_lint_in_every_package(built_ws) -> None:
    """`colcon test` in the built workspace (tests/conftest.py: built_ws) runs each package's
    test/ (its unit tests and the lint) and passes."""
    ws = built_ws.ws
    print(f"\nPACKAGING-FIGURE: colcon build: {built_ws.build_wall:.1f} s wall")
    t0 = time.monotonic()
    run = colcon(ws, "test")
    print(f"\nPACKAGING-FIGURE: colcon test: {time.monotonic() - t0:.1f} s wall")
    assert run.returncode == 0, f"colcon test:\n{run.stdout[-4000:]}{run.stderr[-4000:]}"
    results, res = colcon_results(ws)
    assert set(results) == SUITE, res.stdout
    for pkg, (tests, errors, failures, skipped) in sorted(results.items()):
        assert tests >= 1 and errors == failures == skipped == 0, (pkg, res.stdout)
    assert res.returncode == 0, res.stdout

    # the lint is the repository's ruff.toml: an unsorted import (rule I001, not in ruff's
    # defaults) in one package fails that package's `colcon test`
    probe = built_ws.repo / "src" / "auv_bringup" / "test" / "lint_probe.py"
    probe.write_text("import sys\nimport os\n\nprint(os.sep, sys.argv)\n")
    try:
        run = colcon(ws, "test", "--packages-select", "auv_bringup")
        assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-4000:]
        results, res = colcon_results(ws)
        assert results["auv_bringup"][2] >= 1, res.stdout
        assert res.returncode != 0, res.stdout
    finally:
        probe.unlink()
