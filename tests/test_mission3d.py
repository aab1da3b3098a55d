"""The 3-D mission: compiled loop = interpreted, per-leg metrics, the lawnmower's targets,
the 3-D config's errors, auv-mission3d."""

import json
import math

import numpy as np
import pytest

from auv_common.config import OWNED_ELSEWHERE, SCHEMA, ConfigError, default_config_path
from auv_common.params3d import NAMESPACES3, SCHEMA3, load_config3
from auv_common.paths3d import WaypointPath3
from auv_evaluation.closed_loop3d import leg_line_errors, run_mission3, setup3
from auv_evaluation.mission3d import main, run
from auv_fsmc_controller.laws3d import LAW3_NAMES
from dds_helpers import ROOT

LAWNMOWER = ROOT / "examples" / "remus" / "lawnmower.yaml"


@pytest.fixture(scope="module")
def cfg():
    return load_config3(LAWNMOWER)


@pytest.mark.parametrize("law", LAW3_NAMES)
def test_compiled_3d_loop_equals_the_interpreted_source_bit_for_bit(cfg, law):
    a, ea = run_mission3(cfg, law, 30.0, "compiled")
    b, eb = run_mission3(cfg, law, 30.0, "python")
    assert ea == eb == "ran" and a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_every_3d_path_gives_the_loop_one_argument_type():
    """numba compiles once per argument type: the helix's writable table against a waypoint
    path's read-only one compiled the 3-D loop again (two laws, about 50 s, in the suite)."""
    numba = pytest.importorskip("numba")
    types = {}
    for name in ("lawnmower.yaml", "helix.yaml"):
        su = setup3(load_config3(ROOT / "examples" / "remus" / name), "robust", duration=1.0)
        types[name] = numba.typeof((su.sim, su.alloc, su.path_params, su.guide, su.law_params,
                                    su.s0, su.v0, su.n, su.draws))
    assert len(set(types.values())) == 1, types


def test_leg_errors_are_distances_to_the_legs_line():
    path = WaypointPath3((0.0, 100.0, 100.0), (0.0, 100.0, 200.0), (10.0, 20.0, 20.0), 10.0)
    rng = np.random.default_rng(3)
    pts = rng.uniform((-20, -20, 0), (120, 120, 30), (50, 3))
    traj = {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2]}
    lo, hi = path.leg_interval(0)
    cross, depth = leg_line_errors(traj, path, lo, hi)
    a, b = np.array([0.0, 0.0]), np.array([100.0, 100.0])
    d = (b - a) / np.linalg.norm(b - a)
    rel = pts[:, :2] - a
    assert np.allclose(np.abs(cross), np.abs(np.cross(np.broadcast_to(d, rel.shape), rel)))
    side = leg_line_errors({"x": np.array([40.0, 50.0]), "y": np.array([50.0, 40.0]),
                            "z": np.array([15.0, 15.0])}, path, lo, hi)[0]
    assert side[0] > 0.0 > side[1]  # 40 N 50 E lies right of the north-east leg, 50 N 40 E left
    pa, pb = path.point(lo), path.point(hi)  # the leg's straight part: 10 m -> 20 m deep
    A, B = np.array([pa.x_F, pa.y_F, pa.z_F]), np.array([pb.x_F, pb.y_F, pb.z_F])
    frac = np.clip((pts[:, :2] - A[:2]) @ (B - A)[:2] / np.sum((B - A)[:2] ** 2), 0.0, 1.0)
    assert np.allclose(depth, pts[:, 2] - (A[2] + frac * (B[2] - A[2])))


def test_robust_meets_the_lawnmower_targets_and_beats_pid_los_fivefold(cfg):
    _, robust = run(cfg, "robust")
    _, pid = run(cfg, "pid_los")
    assert robust["ending"] == pid["ending"] == "mission complete"
    legs = [m for m in robust["legs"] if m["scored"] > 0.0]
    assert len(legs) == 6
    for r, p in zip(robust["legs"], pid["legs"]):
        assert r["max_cross_track"] <= 0.10 and r["max_depth_error"] <= 0.10, r
        assert r["rudder_at_limit"] == r["stern_at_limit"] == 0.0, r
        assert p["max_cross_track"] >= 5.0 * r["max_cross_track"], (r, p)
        assert p["max_depth_error"] >= 5.0 * r["max_depth_error"], (r, p)


def test_the_namespaces_the_core_hands_off_are_the_3d_schemas():
    assert set(NAMESPACES3) == {ns for ns, owner in OWNED_ELSEWHERE.items()
                                if owner == "auv_common.params3d"}
    assert not set(SCHEMA3) & set(SCHEMA)


def test_3d_config_errors_name_the_parameter(tmp_path):
    with pytest.raises(ConfigError, match="control3d.law"):
        load_config3(LAWNMOWER, {"control3d.law": "pid"})
    with pytest.raises(ConfigError, match="unknown parameter 'guidance3d.k9'"):
        load_config3(LAWNMOWER, {"guidance3d.k9": 1.0})
    with pytest.raises(ConfigError, match="path3d.lawnmower.spacing"):
        load_config3(LAWNMOWER, {"path3d.lawnmower.spacing": -1.0})
    text = LAWNMOWER.read_text().replace("      leg_settle: 20.0", "      leg_settlex: 20.0")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(ConfigError, match="mission3d.leg_settlex"):
        load_config3(bad)
    with pytest.raises(ConfigError, match="'plant.model' = 'paper': a 3-D mission needs"):
        load_config3(default_config_path())
    helix = load_config3(LAWNMOWER, {"path3d.type": "helix", "path3d.helix.radius": 30.0,
                                     "path3d.helix.gamma": -0.05, "path3d.helix.z0": 10.0,
                                     "path3d.helix.x_c": 0.0, "path3d.helix.y_c": 30.0,
                                     "path3d.helix.theta0": math.pi,
                                     "path3d.helix.clockwise": True})
    assert helix["path3d.type"] == "helix"


def test_auv_mission3d_prints_the_tables_and_writes_its_files(tmp_path, capsys):
    assert main([str(LAWNMOWER), "--law", "robust,pid_los", "--duration", "60",
                 "--out", str(tmp_path), "--no-figures"]) == 0
    out = capsys.readouterr().out
    assert "law robust: ran at t = 60.00 s" in out and "law pid_los" in out
    results = json.loads((tmp_path / "mission3d.json").read_text())
    assert [r["law"] for r in results] == ["robust", "pid_los"]
    assert results[0]["legs"][0]["scored"] == pytest.approx(40.0)
    header = (tmp_path / "trajectory_robust.csv").read_text().splitlines()[0]
    assert header.startswith("t,x,y,z,phi,theta,psi")
    assert main([str(LAWNMOWER), "--law", "pidd"]) == 2
    assert "--law: unknown 3-D law 'pidd'" in capsys.readouterr().err


def test_the_helix_is_scored_as_one_leg_on_the_targets_errors():
    hcfg = load_config3(ROOT / "examples" / "remus" / "helix.yaml")
    traj, robust = run(hcfg, "robust")
    _, pid = run(hcfg, "pid_los")
    assert robust["ending"] == pid["ending"] == "ran" and robust["t_end"] == 400.0
    (leg,) = robust["legs"]
    window = traj["t"] >= 40.0
    assert leg["t_start"] == 40.0 and leg["scored"] == pytest.approx(360.0)
    assert leg["max_cross_track"] == np.max(np.abs(traj["y_e"][window]))
    assert leg["max_depth_error"] == np.max(np.abs(traj["z_e"][window]))
    assert traj["z"][-1] > 35.0  # it descends: 10 m + 400 s x 1.5 m/s x sin 3 deg
    assert leg["max_cross_track"] <= 0.10 and leg["max_depth_error"] <= 0.10
    assert leg["rudder_at_limit"] == leg["stern_at_limit"] == 0.0
    (p,) = pid["legs"]
    assert p["max_cross_track"] >= 5.0 * leg["max_cross_track"]
    assert p["max_depth_error"] >= 5.0 * leg["max_depth_error"]
