"""The closed loop written once: compiled it computes the bits the interpreted source does,
for every law and path type; auv-offline, the campaign and the nodes all run that source."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from auv_common.config import paper_config
from auv_common.paths import path_from_config
from auv_evaluation.closed_loop import (
    COLUMNS,
    COMPLETE,
    DIVERGED,
    RAN,
    bindings,
    closed_loop,
    run_closed_loop,
    run_metrics,
    setup,
    simulate,
)
from auv_evaluation.compiled import CompileError, bind, cache_dir, engine_mode, source_files
from auv_evaluation.metrics import METRIC_ARRAYS, compute_metrics
from auv_fsmc_controller.laws import LAW_NAMES, law_module

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "examples" / "missions" / "ridge_crossing.yaml"


def _cfg(path_type: str) -> dict:
    if path_type == "waypoints":
        from auv_common.config import load_params_file

        return load_params_file(MISSION)
    cfg = paper_config()
    cfg["path.type"] = path_type
    return cfg


def test_every_path_type_gives_the_loop_one_argument_type():
    """numba compiles once per argument type: a path whose table differed (a writable
    array against a waypoint path's read-only one) compiled the whole loop again."""
    numba = pytest.importorskip("numba")
    types = {path_type: numba.typeof(path_from_config(_cfg(path_type)).params())
             for path_type in ("tanh", "line", "sine", "waypoints")}
    assert len(set(types.values())) == 1, types


@pytest.mark.parametrize("path_type", ["tanh", "line", "sine", "waypoints"])
@pytest.mark.parametrize("law", LAW_NAMES)
def test_compiled_equals_the_interpreted_source_bit_for_bit(law, path_type):
    """3 s of every law on every path type: the same floats, row for row, column for column.

    Guidance, law, metrics and plant run as Python and as numba-compiled code; any
    difference (an FMA contraction, another libm, a reordered sum) shows as a non-zero."""
    cfg = _cfg(path_type)
    cfg["guidance.command_filter"] = "on" if law == "smc_bl" else "auto"  # both filter paths
    py = run_closed_loop(cfg, law, duration=3.0, mode="python")
    nb = run_closed_loop(cfg, law, duration=3.0, mode="compiled")
    assert len(py["t"]) == len(nb["t"]) == 301
    for c in COLUMNS:
        assert np.array_equal(py[c], nb[c]), (c, np.max(np.abs(py[c] - nb[c])))
    m_py, _, end_py = run_metrics(cfg, law, duration=3.0, mode="python")
    m_nb, _, end_nb = run_metrics(cfg, law, duration=3.0, mode="compiled")
    assert m_py == m_nb and end_py == end_nb == "ran"


@pytest.mark.parametrize("law", ["smc", "robust"])
def test_online_metrics_equal_the_metrics_of_the_trajectory(law):
    """What the campaign keeps (metrics accumulated in the loop) is what auv-evaluate and
    auv-offline compute from the full trajectory table: the same accumulator, same rows."""
    cfg = paper_config()
    online, t_end, ending = run_metrics(cfg, law)
    traj = run_closed_loop(cfg, law)
    table = compute_metrics(traj, law, cfg["scenario.t_ss"], cfg["guidance.U_d"])
    assert online == table and t_end == traj["t"][-1] == 100.0 and ending == "ran"
    # and against an independent numpy evaluation of the definitions
    ss = traj["t"] >= 60.0
    s_e = np.hypot(traj["x_e"], traj["z_e"])
    ref = {"s_e_max_ss": np.max(s_e[ss]), "nu_e_max_ss": np.max(np.abs(traj["nu_e"][ss])),
           "tv_tau_q_ss": np.sum(np.abs(np.diff(traj["tau_q"][ss]))) / 40.0,
           "energy_tau_u": np.sum(traj["tau_u"][:-1] ** 2 * np.diff(traj["t"])),
           "iae_s_e": np.sum(s_e[:-1] * np.diff(traj["t"])),
           "saturated_fraction": np.mean((traj["sat_u"] + traj["sat_q"]) > 0)}
    for key, want in ref.items():
        assert online[key] == pytest.approx(float(want), rel=1e-12, abs=1e-15), key


def test_a_mission_ends_at_its_last_waypoint_and_a_nan_state_ends_the_run():
    cfg = _cfg("waypoints")
    su = setup(cfg, "fsmc")
    log = np.empty((su.n, len(COLUMNS)))
    k, ending, _ = simulate(su, log)
    s = log[:k + 1, COLUMNS.index("s")]
    assert ending == COMPLETE and s[-1] >= su.path.s_end > s[-2] and k < su.n - 1
    bad = dict(paper_config(), **{"nominal.m33": 1e12, "controller.tau_q_max": math.inf,
                                  "controller.tau_u_max": math.inf, "scenario.duration": 2.0,
                                  "scenario.t_ss": 0.0})
    traj = run_closed_loop(bad, "fsmc")
    metrics, t_end, ending = run_metrics(bad, "fsmc")
    assert ending == "diverged" and t_end == traj["t"][-1] and len(traj["t"]) < 201
    assert all(np.isfinite(traj[c]).all() for c in ("x", "z", "theta", "u", "w", "q"))
    assert metrics == compute_metrics(traj, "fsmc", 0.0, 2.0)
    assert (RAN, COMPLETE, DIVERGED) == (0, 1, 2)


def test_every_law_is_a_unit_the_loop_runs_by_name():
    for law in LAW_NAMES:
        mod = law_module(law)
        for name in ("Params", "State", "params_from_config", "start", "step"):
            assert hasattr(mod, name), (law, name)
        p = mod.params_from_config(paper_config())
        assert isinstance(p, mod.Params) and isinstance(mod.start(p), mod.State)
    assert len({law_module(law).Params for law in LAW_NAMES}) == len(LAW_NAMES)  # cache keys


def test_the_unbound_loop_refuses_to_run():
    su = setup(paper_config(), "smc")
    with pytest.raises(NotImplementedError, match="engine"):
        closed_loop(su.plant, su.path, su.guide, su.law_params, None, su.s0, su.v0, 2, su.U_d,
                    su.t_ss, np.empty((0, len(COLUMNS))), su.draws)
    bound = bind(closed_loop, bindings("smc"))
    assert bound.__code__ is closed_loop.__code__  # the same source, another binding


def test_engine_mode_and_cache_folder(tmp_path, monkeypatch):
    assert engine_mode({}) == "compiled" and engine_mode({"AUV_ENGINE": "python"}) == "python"
    with pytest.raises(CompileError, match="AUV_ENGINE='fast'"):
        engine_mode({"AUV_ENGINE": "fast"})
    files = source_files(closed_loop, bindings("fsmc"))
    names = {Path(f).name for f in files}
    assert {"closed_loop.py", "plant.py", "guidance.py", "paths.py", "fsmc.py", "fuzzy.py",
            "nominal.py", "metrics.py", "numerics.py"} <= names
    assert "smc.py" not in names  # only what the bound law reaches
    a = cache_dir(files, "1", {"AUV_CACHE_DIR": str(tmp_path)})
    assert a.parent == tmp_path and a.is_dir()
    assert cache_dir(files, "1", {"AUV_CACHE_DIR": str(tmp_path)}) == a
    assert cache_dir(files, "2", {"AUV_CACHE_DIR": str(tmp_path)}) != a  # another numba
    edited = tmp_path / "core.py"
    edited.write_text("x = 1\n")
    b = cache_dir([*files, str(edited)], "1", {"AUV_CACHE_DIR": str(tmp_path)})
    edited.write_text("x = 2\n")
    assert cache_dir([*files, str(edited)], "1", {"AUV_CACHE_DIR": str(tmp_path)}) != b
    blocked = tmp_path / "a-file"  # a cache root that cannot be created (even as root)
    blocked.write_text("")
    c = cache_dir(files, "1", {"AUV_CACHE_DIR": str(blocked / "x")})
    assert c.is_dir() and not str(c).startswith(str(blocked))  # a per-user temporary folder


# Source text of equations that must exist in exactly one place under src/.
ONE_IMPLEMENTATION = {
    "RK4 stage sum": r"2\.0 \* \(k2\w* \+ k3\w*\)",
    "fuzzy centres": r"\(-1\.0, -0\.5, 0\.0, 0\.5, 1\.0\)",
    "eq. (11) LOS angle": r"atan\(z_e / ",
    "eq. (17) s_dot": r"U_F / [\w.]*r_norm",
    "eq. (9) x_e": r"dx \* p\.c_F - dz \* p\.s_F",
    "eq. (29) Euler step": r"kappa \+ h \* delta",
    "angle wrap": r"% TWO_PI|np\.mod\(np\.pi",
    "sinc series": r"1\.0 \+ a2 \* \(_S3",
}


@pytest.mark.parametrize("what", sorted(ONE_IMPLEMENTATION))
def test_an_equation_has_one_implementation(what):
    pattern = re.compile(ONE_IMPLEMENTATION[what])
    hits = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "src").rglob("*.py")
                  if "/test/" not in str(p) and pattern.search(p.read_text()))
    assert len(hits) == 1, (what, hits)


def test_metric_names_are_the_accumulators():
    assert len(METRIC_ARRAYS) == 12
