"""Config schema and ROS 2 params-file loader: clear errors naming parameter and range."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from auv_common.config import (
    FILE_PARAMS,
    REMUS_SCALED,
    SCHEMA,
    ConfigError,
    default_config_path,
    load_params_file,
    paper_config,
    read_params_file,
    section,
    validate,
)


@pytest.fixture()
def paper_cfg() -> dict:
    return paper_config()


@pytest.fixture()
def config_path():
    return default_config_path()


def test_paper_config_loads_and_validates(paper_cfg, config_path):
    assert config_path.name == "paper_scenario.yaml" and config_path.is_file()
    assert set(paper_cfg) == {n for n, spec in SCHEMA.items() if spec.model in ("", "paper")}
    # the paper's numbers made it through (docs/paper_notes.md)
    plant = section(paper_cfg, "plant")
    assert (plant["m11"], plant["m22"], plant["m33"]) == (1116.0, 2133.0, 4061.0)
    assert (plant["d11"], plant["d22"], plant["d33"]) == (25.5, 138.0, 490.0)
    assert (plant["dw2"], plant["dw3"], plant["B"], plant["l_cb"]) == (920.1, 750.0, 10690.9,
                                                                      0.0065)
    assert all(plant[k] == 0.0 for k in ("du2", "du3", "dq2", "dq3"))
    nom = section(paper_cfg, "nominal")
    assert (nom["m11"], nom["m22"], nom["m33"], nom["d11"], nom["d33"], nom["l_cb"]) == (
        892.8, 1706.4, 3654.9, 22.95, 340.0, 0.00455)
    for k in ("d22", "dw2", "dw3", "B"):  # unlisted nominal terms = true values
        assert nom[k] == plant[k]
    assert all(nom[k] == 0.0 for k in ("du2", "du3", "dq2", "dq3"))
    d = section(paper_cfg, "disturbance")
    assert (d["tau_Ex"], d["tau_Ez"], d["tau_Eq"], d["amplitude"], d["omega"]) == (
        -223.2, 213.3, -406.1, 0.1, 2.0)
    init = section(paper_cfg, "initial")
    assert tuple(init[k] for k in ("x", "z", "theta", "u", "w", "q")) == (2, 11, 0, 1.5, 0, 0)
    assert paper_cfg["guidance.U_d"] == 2.0
    assert paper_cfg["path.type"] == "tanh"
    assert (paper_cfg["path.tanh.z0"], paper_cfg["path.tanh.a"], paper_cfg["path.tanh.s_c"],
            paper_cfg["path.tanh.width"]) == (10.0, 0.25, 75.0, 15.0)
    assert paper_cfg["scenario.duration"] == 100.0
    # types are coerced to the schema's kinds
    for name in paper_cfg:
        assert type(paper_cfg[name]) is SCHEMA[name].kind, name


@pytest.mark.parametrize("name, value, range_text", [
    ("plant.m11", -1.0, "(0, inf]"),
    ("plant.m11", 0.0, "(0, inf]"),
    ("nominal.d33", -5.0, "[0, inf]"),
    ("sim.dt", 2.0, "[0.0001, 1]"),
    ("initial.theta", 2.0, "[-1.5708, 1.5708]"),
    ("fuzzy.width", 3.0, "[0.05, 2]"),
    ("fuzzy.width", 0.04, "[0.05, 2]"),  # narrower sets would overflow the inference
    ("sim.substeps", 0, "[1, 1000]"),
])
def test_out_of_range_names_parameter_and_range(config_path, name, value, range_text):
    with pytest.raises(ConfigError) as err:
        load_params_file(config_path, {name: value})
    msg = str(err.value)
    assert f"'{name}'" in msg and range_text in msg and repr(value) in msg


@pytest.mark.parametrize("name", ["plant.m11", "guidance.k1", "disturbance.tau_Ex", "initial.x"])
def test_nan_rejected(config_path, name):
    with pytest.raises(ConfigError, match="finite") as err:
        load_params_file(config_path, {name: math.nan})
    assert f"'{name}'" in str(err.value)
    assert SCHEMA[name].range_text() in str(err.value)


def test_infinity_only_where_the_range_allows_it(config_path):
    cfg = load_params_file(config_path, {"controller.tau_u_max": math.inf})
    assert cfg["controller.tau_u_max"] == math.inf  # "generous" limit: no saturation
    with pytest.raises(ConfigError, match="'sim.dt'"):
        load_params_file(config_path, {"sim.dt": math.inf})
    with pytest.raises(ConfigError, match="'plant.m11'"):
        load_params_file(config_path, {"plant.m11": -math.inf})


@pytest.mark.parametrize("name, value", [
    ("plant.m11", "heavy"),
    ("guidance.k2", "6.0"),
    ("sim.dt", True),  # YAML booleans are not numbers
    ("initial.z", None),
    ("path.tanh.z0", [10.0]),
])
def test_wrong_type_names_parameter_and_range(config_path, name, value):
    with pytest.raises(ConfigError, match="must be a number") as err:
        load_params_file(config_path, {name: value})
    assert f"'{name}'" in str(err.value) and SCHEMA[name].range_text() in str(err.value)


def test_integer_parameter_rejects_fraction(config_path):
    with pytest.raises(ConfigError, match="integer") as err:
        load_params_file(config_path, {"sim.substeps": 2.5})
    assert "'sim.substeps'" in str(err.value) and "[1, 1000]" in str(err.value)
    assert load_params_file(config_path, {"sim.substeps": 4.0})["sim.substeps"] == 4


@pytest.mark.parametrize("name, value", [
    ("controller.law", "pid"),
    ("controller.law", "SMC"),
    ("controller.law", 1),
    ("path.type", "spiral"),
    ("sim.mode", "fast"),
])
def test_unknown_choice_names_parameter_and_choices(config_path, name, value):
    with pytest.raises(ConfigError) as err:
        load_params_file(config_path, {name: value})
    msg = str(err.value)
    assert f"'{name}'" in msg
    for choice in SCHEMA[name].choices:
        assert repr(choice) in msg


def test_known_laws_accepted(config_path):
    for law in ("smc", "fsmc", "smc_bl"):
        assert load_params_file(config_path, {"controller.law": law})["controller.law"] == law


def test_kappa_bounds_ordering(config_path):
    with pytest.raises(ConfigError, match="fuzzy.kappa_q_min.*fuzzy.kappa_q_max"):
        load_params_file(config_path, {"fuzzy.kappa_q_min": 3.0, "fuzzy.kappa_q_max": 2.0})


def _write_params(tmp_path: Path, params: dict, name="p.yaml") -> Path:
    tree: dict = {}
    for dotted, v in params.items():
        node = tree
        *heads, leaf = dotted.split(".")
        for h in heads:
            node = node.setdefault(h, {})
        node[leaf] = v
    p = tmp_path / name
    p.write_text(yaml.safe_dump({"/**": {"ros__parameters": tree}}))
    return p


def test_roundtrip_written_file_loads(tmp_path, paper_cfg):
    p = _write_params(tmp_path, paper_cfg)
    assert load_params_file(p) == paper_cfg


def test_missing_parameter_named(tmp_path, paper_cfg):
    del paper_cfg["guidance.delta_z"]
    p = _write_params(tmp_path, paper_cfg)
    with pytest.raises(ConfigError, match=r"'guidance\.delta_z' is missing"):
        load_params_file(p)
    with pytest.raises(ConfigError, match=r"'guidance\.delta_z' is missing"):
        validate(paper_cfg)
    # validating only a subset does not need it
    assert validate(paper_cfg, ["guidance.k1"]) == {"guidance.k1": paper_cfg["guidance.k1"]}


def test_unknown_parameter_named(tmp_path, paper_cfg, config_path):
    paper_cfg["guidance.k5"] = 1.0
    p = _write_params(tmp_path, paper_cfg)
    with pytest.raises(ConfigError, match=r"unknown parameter 'guidance\.k5'"):
        load_params_file(p)
    with pytest.raises(ConfigError, match=r"unknown parameter 'plant\.m44'"):
        load_params_file(config_path, {"plant.m44": 1.0})


def test_per_node_sections_merge_in_order(tmp_path, paper_cfg):
    p = tmp_path / "nodes.yaml"
    tree = {"/**": {"ros__parameters": {k: v for k, v in paper_cfg.items()}},
            "sim_node": {"ros__parameters": {"sim": {"dt": 0.02}}},
            "/los_guidance_node": {"ros__parameters": {"sim": {"dt": 0.03}}},
            "other_node": {"ros__parameters": {"sim": {"dt": 0.05}}}}
    p.write_text(yaml.safe_dump(tree, sort_keys=False))
    assert read_params_file(p, "sim_node")["sim.dt"] == 0.02
    assert read_params_file(p, "los_guidance_node")["sim.dt"] == 0.03  # '/name' section
    assert read_params_file(p, "third_node")["sim.dt"] == paper_cfg["sim.dt"]
    assert load_params_file(p)["sim.dt"] == 0.05  # all sections merged in file order


def test_missing_file_clear_error(tmp_path):
    p = tmp_path / "nope" / "missing.yaml"
    with pytest.raises(ConfigError) as err:
        load_params_file(p)
    assert str(p) in str(err.value) and "No such file" in str(err.value)


def test_directory_as_file_clear_error(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_params_file(tmp_path)
    assert str(tmp_path) in str(err.value)


def test_invalid_yaml_clear_error(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("/**:\n  ros__parameters:\n    sim: {dt: [0.01\n")
    with pytest.raises(ConfigError, match="not valid YAML") as err:
        load_params_file(p)
    assert str(p) in str(err.value)


@pytest.mark.parametrize("text, match", [
    ("- 1\n- 2\n", "expected a ROS 2 params file mapping"),
    ("", "expected a ROS 2 params file mapping"),
    ("/**:\n  sim: {dt: 0.01}\n", "section '/\\*\\*' has no ros__parameters"),
])
def test_not_a_params_file_clear_error(tmp_path, text, match):
    p = tmp_path / "wrong.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_params_file(p)


def test_config_error_is_a_value_error():
    assert issubclass(ConfigError, ValueError)


def test_schema_holds_no_scenario_numbers_only_ranges():
    """Every parameter has a description and a sensible range description."""
    for name, spec in SCHEMA.items():
        assert spec.name == name and spec.description
        assert spec.kind in (float, int, str, bool, list)
        if spec.kind is str:
            assert spec.choices or name in FILE_PARAMS
        else:
            assert spec.lo <= spec.hi


def test_file_error_still_names_the_file(tmp_path, config_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(config_path.read_text().replace("k1:", "k1: -1.0 #", 1))
    with pytest.raises(ConfigError, match=rf"config file '{bad}': parameter 'guidance.k1'"):
        load_params_file(bad, {"guidance.k2": 1.0}, "--set")


def test_a_vehicles_parameters_are_required_only_for_it(paper_cfg):
    """The REMUS parameters may be absent from a paper-vehicle file, never from a REMUS one."""
    remus = {n for n, spec in SCHEMA.items() if spec.model == "remus100"}
    assert remus and not remus & set(paper_cfg)
    with pytest.raises(ConfigError, match="parameter 'remus.coefficients' is missing"):
        validate({**paper_cfg, "plant.model": "remus100"})
    given = validate({**paper_cfg, "current.speed": 0.3})  # given anyway: still checked
    assert given["current.speed"] == 0.3
    with pytest.raises(ConfigError, match="'current.speed' = -0.3"):
        validate({**paper_cfg, "current.speed": -0.3})


def test_true_plant_scales_default_to_one_and_are_checked(paper_cfg):
    """plant.scale.* (REMUS only): 1 where a file leaves them out, absent for the paper's
    vehicle, a bad factor named; a default is only ever that identity (or a /diagnostics
    threshold, which changes no run)."""
    assert {spec.default for n, spec in SCHEMA.items()
            if not n.startswith("diagnostics.")} == {None, 1.0}
    assert not any(n.startswith("plant.scale.") for n in paper_cfg)
    remus = {**paper_cfg, "plant.model": "remus100", "remus.coefficients": "",
             "current.speed": 0.0, "current.direction": 0.0, "current.vertical": 0.0,
             "current.gm_mu": 0.0, "current.gm_sigma": 0.0, "current.seed": 1,
             "noise.seed": 1, "allocation.k_psi": 1.0, "allocation.k_r": 1.0,
             "allocation.u_min": 0.3,
             **{f"noise.{w}_{k}": 0.0 for w in ("position", "depth", "attitude", "rate",
                                                "speed", "water_speed") for k in ("std", "bias")}}
    got = validate(remus)
    assert {n: v for n, v in got.items() if n.startswith("plant.scale.")} == {
        f"plant.scale.{n}": 1.0 for n in REMUS_SCALED}
    assert validate({**remus, "plant.scale.CL_delta_s": 0.8})["plant.scale.CL_delta_s"] == 0.8
    with pytest.raises(ConfigError, match=r"'plant.scale.M_qdot' = 0.0: out of range"):
        validate({**remus, "plant.scale.M_qdot": 0.0})
