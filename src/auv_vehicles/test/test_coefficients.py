"""The coefficient file and its loader; the rule that the model's code holds no coefficient."""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import pytest

from auv_common.config import REMUS_SCALED
from auv_vehicles import DEFAULT_COEFFICIENTS, load_coefficients
from auv_vehicles import remus100 as model
from auv_vehicles.coefficients import TIED, scaled_coefficients, true_coefficients_from_config


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "remus.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _lines() -> list[str]:
    return DEFAULT_COEFFICIENTS.read_text(encoding="utf-8").splitlines()


def test_packaged_file_loads_and_builds_the_model():
    c = load_coefficients()
    assert all(isinstance(v, float) and math.isfinite(v) for v in c.values())
    assert c["W"] / c["g"] == pytest.approx(30.48, abs=0.005)  # Prestero's vehicle
    model.remus_params(c)


def test_every_coefficient_has_its_source_on_its_line():
    tags = ("[P]", "[PVS]", "[A00]", "[here]")
    for line in _lines():
        if line.strip() and not line.lstrip().startswith("#"):
            assert "#" in line and any(t in line.split("#", 1)[1] for t in tags), line


def _without(key: str) -> str:
    return "\n".join(x for x in _lines() if not x.startswith(key + ":")) + "\n"


def test_missing_key_names_it_and_the_file(tmp_path):
    path = _write(tmp_path, _without("Z_wdot"))
    with pytest.raises(ValueError, match=r"remus\.yaml.*'Z_wdot' is missing"):
        load_coefficients(path)


@pytest.mark.parametrize("value, what", [(".nan", "not finite"), (".inf", "not finite"),
                                         ("fast", "not a number"), ("true", "not a number"),
                                         ("[1.0]", "not a number")])
def test_bad_value_names_the_key(tmp_path, value, what):
    path = _write(tmp_path, _without("K_pp") + f"K_pp: {value}\n")
    with pytest.raises(ValueError, match=rf"remus\.yaml.*'K_pp' is {what}"):
        load_coefficients(path)


def test_unknown_key_is_named(tmp_path):
    path = _write(tmp_path, "\n".join(_lines()) + "\nY_uudr: 9.64\nX_uu: -1.62\n")
    with pytest.raises(ValueError, match=r"remus\.yaml.*unknown coefficient\(s\) X_uu, Y_uudr"):
        load_coefficients(path)


def test_not_a_mapping_is_refused(tmp_path):
    with pytest.raises(ValueError, match="not a mapping"):
        load_coefficients(_write(tmp_path, "- 1.0\n"))


def test_a_complete_file_is_read_as_floats(tmp_path):
    text = re.sub(r"^strips: 20\.0", "strips: 20", "\n".join(_lines()), flags=re.M)
    c = load_coefficients(_write(tmp_path, text))
    assert c["strips"] == 20.0 and isinstance(c["strips"], float)


def test_model_code_has_no_coefficients():
    """Numbers in the model's code are 0, 1, 2 and 0.5, besides RK4's 6, tuple indices and the
    matrix sizes 3 and 6 of mass_matrices; every coefficient is data."""
    allowed = {0, 1, 2, 0.5}
    tree = ast.parse(Path(model.__file__).read_text(encoding="utf-8"))
    for fn in ast.walk(tree):
        if not isinstance(fn, ast.FunctionDef):
            continue
        skip = {id(d) for d in fn.args.defaults}  # remus_params(dt=0.01): an argument
        skip |= {id(n.slice) for n in ast.walk(fn) if isinstance(n, ast.Subscript)}  # s[11]
        for node in ast.walk(fn):
            if id(node) in skip:
                continue
            if isinstance(node, ast.Constant) and type(node.value) in (int, float):
                ok = (node.value in allowed or (fn.name == "rk4_step" and node.value == 6)
                      or (fn.name == "mass_matrices" and node.value in (3, 6)))
                assert ok, f"{fn.name}: {node.value}"


def test_scaled_coefficients_scale_the_named_ones_and_keep_added_mass_symmetric():
    c = load_coefficients()
    assert set(REMUS_SCALED) <= set(c) and not set(TIED) & set(REMUS_SCALED)
    assert scaled_coefficients(c, {}) == c
    s = scaled_coefficients(c, {"Y_rdot": 1.2, "Z_qdot": 0.8, "CL_delta_s": 0.9})
    assert s["Y_rdot"] == s["N_vdot"] == c["Y_rdot"] * 1.2
    assert s["Z_qdot"] == s["M_wdot"] == c["Z_qdot"] * 0.8
    assert s["CL_delta_s"] == c["CL_delta_s"] * 0.9
    assert {k for k in c if s[k] != c[k]} == {"Y_rdot", "N_vdot", "Z_qdot", "M_wdot",
                                              "CL_delta_s"}
    model.remus_params(s)  # M_A symmetric: the model builds
    with pytest.raises(ValueError, match="W cannot be scaled"):
        scaled_coefficients(c, {"W": 1.1})


def test_true_coefficients_follow_the_configs_scales():
    c = load_coefficients()
    cfg = {"remus.coefficients": "", **{f"plant.scale.{n}": 1.0 for n in REMUS_SCALED}}
    assert true_coefficients_from_config(cfg) == c
    cfg["plant.scale.KT_0"] = 1.15
    assert true_coefficients_from_config(cfg)["KT_0"] == c["KT_0"] * 1.15
